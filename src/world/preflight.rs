//! Pre-flight warnings (`vcz check`): numbers that predict a failed run before it starts.
//!
//! The assumptions ([`super::assumptions`]) say whether the method applies at all. These say
//! whether its continuous-time guarantee survives what the run adds: a force limit, a sample
//! and hold at the physics step, and obstacles that move between samples (DESIGN §2.4,
//! theory notes §3). The testbed knows the true plant, so the check may read it; the
//! controller never does.
//!
//! Each warning names a rule and gives the numbers: what the world asks, what it has, and
//! what would fix it. A world may pass with warnings; `vcz check --strict` refuses them.

use super::assumptions::{self, TightPair};
use super::rigid::{RigidSpec, symmetric_part_min_eig};
use super::{OdeSpec, PlantSpec, World};
use nalgebra::{Matrix2, Vector2};

/// The rule "force budget": the actuator's weakest direction against the worst disturbance.
pub const FORCE_BUDGET: &str = "force budget";
/// The rule "gain window": each barrier's sampled loop gain near its funnel edge (§2.4).
pub const GAIN_WINDOW: &str = "gain window";
/// The rule "sampling margin": gaps that pass Assumption 2.2 only without the inflation.
pub const SAMPLING_MARGIN: &str = "sampling margin";
/// The rule "rate": the physics step at which the inner gain window closes.
pub const RATE: &str = "rate";

/// One pre-flight warning, with its numbers.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Warning {
    /// Which rule.
    pub rule: &'static str,
    /// What the world asks and has, and the remedy, in words.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "warning: {}: {}", self.rule, self.message)
    }
}

/// `ε(ξ) = ln((1+ξ)/(1-ξ))`, the log barrier's gain (eq. 10).
fn eps(xi: f64) -> f64 {
    ((1.0 + xi) / (1.0 - xi)).ln()
}

/// One barrier's sampled loop: step `h`, a command that arrives `delay` steps late, gain `k`,
/// funnel width `rho`, and the input gain's `reach` (see [`reach`]).
#[derive(Clone, Copy, Debug)]
pub struct SampledLoop {
    /// The physics step.
    pub h: f64,
    /// Steps of control delay.
    pub delay: usize,
    /// The barrier's gain.
    pub k: f64,
    /// The funnel's width.
    pub rho: f64,
    /// `min Re λ / |λ|²` over the input gain's eigenvalues (`1/g` for a scalar gain `g`).
    pub reach: f64,
}

/// `min Re λ / |λ|²` over the eigenvalues `λ` of `g`: near the funnel's centre one sample maps
/// `e` to `(I - h κ g) e`, which shrinks iff `h κ < 2 Re λ / |λ|²` for every `λ`. A rotated
/// (misaligned) actuator `g = |g| R(θ)` thus narrows the window by `cos θ`. Zero or less when
/// an eigenvalue has no positive real part.
pub fn reach(g: &Matrix2<f64>) -> f64 {
    let (tr, det) = (g.trace(), g.determinant());
    let disc = tr * tr / 4.0 - det;
    if disc < 0.0 {
        // A complex pair: Re λ = tr / 2 and |λ|² = det.
        (tr / 2.0) / det
    } else {
        let (a, b) = (tr / 2.0 - disc.sqrt(), tr / 2.0 + disc.sqrt());
        if a <= 0.0 {
            0.0
        } else {
            (1.0 / a).min(1.0 / b)
        }
    }
}

impl SampledLoop {
    /// The loop gain `h κ` past which the sampled loop oscillates out of the funnel:
    /// `2 sin(π / (2 (2d + 1)))` times [`reach`] (for a scalar gain: `2/g` without delay,
    /// `1/g` with one step of it, from `x_{n+1} = x_n - a x_{n-d}`).
    pub fn limit(&self) -> f64 {
        let d = self.delay.min(1_000) as f64;
        2.0 * (std::f64::consts::PI / (2.0 * (2.0 * d + 1.0))).sin() * self.reach.max(0.0)
    }

    /// The loop gain at the funnel's centre, `h κ(0) = 2 h k / rho`.
    pub fn centre_gain(&self) -> f64 {
        2.0 * self.h * self.k / self.rho
    }

    /// The largest `ξ` at which `h κ(ξ) = centre_gain / (1 - ξ²)` stays under [`Self::limit`]
    /// (theory notes §3: the practical rule is half of it); `None` when the window is closed
    /// even at `ξ = 0`.
    pub fn edge(&self) -> Option<f64> {
        let q = self.centre_gain() / self.limit();
        (q < 1.0).then(|| (1.0 - q).sqrt())
    }
}

/// The factor of the rate rule `h D <= RATE_FACTOR rho g_min / g_max`: the largest
/// `(1 - ξ²) ε(ξ)` (0.90, near `ξ = 0.65`), the hard limit 2 of [`window_edge`] times 0.45.
const RATE_FACTOR: f64 = 0.9;

/// The zone's speed bound `c̄`: the world's `zone_speed_limit`, or else the nominal speed plus
/// the fastest obstacle's (the zone may have to get out of its way).
fn zone_speed(world: &World, fastest: f64) -> f64 {
    let c = &world.controller;
    c.zone_speed_limit
        .map(|v| v.0)
        .unwrap_or_else(|| c.nominal.as_ref().map_or(0.0, |n| n.max_speed.0) + fastest)
}

/// Each obstacle's largest ball speed over `[0, t_f]`: the law's, plus spin times the ball's
/// offset from the law's point.
fn obstacle_speeds(world: &World) -> Vec<f64> {
    let tf = world.horizon.0;
    world
        .obstacles
        .iter()
        .map(|o| {
            let offset = o.shape.bounding_ball().0.norm();
            o.motion.max_speed_over(0.0, tf) + o.spin.0.abs() * offset
        })
        .collect()
}

/// The world's stated imperfections, as the check counts them: the change of the noise from
/// one sample to the next, three standard deviations of a difference of two draws (3 √2 σ),
/// and the delay in steps.
#[derive(Clone, Copy, Debug, Default)]
struct Sensing {
    position: f64,
    velocity: f64,
    delay: usize,
}

impl Sensing {
    fn of(world: &World) -> Sensing {
        world
            .imperfections
            .map_or_else(Sensing::default, |i| Sensing {
                position: 3.0 * std::f64::consts::SQRT_2 * i.position_noise.0,
                velocity: 3.0 * std::f64::consts::SQRT_2 * i.velocity_noise.0,
                delay: usize::try_from(i.control_delay).unwrap_or(usize::MAX),
            })
    }
}

/// Every pre-flight warning of `world`, in rule order.
pub fn warnings(world: &World) -> Vec<Warning> {
    let speeds = obstacle_speeds(world);
    let fastest = speeds.iter().copied().fold(0.0, f64::max);
    let cbar = zone_speed(world, fastest);
    let h = world.dt();
    let mut out = Vec::new();
    match &world.plant {
        PlantSpec::Rigid(r) => rigid(world, r, cbar, h, &mut out),
        PlantSpec::Ode(o) => ode(world, o, cbar, h, &mut out),
    }
    sampling_margin(world, &speeds, cbar, h, &mut out);
    out
}

/// The region the zone may cover: the reach ball's box at `t = 0`, grown by `r_c`.
fn region(world: &World) -> (Vector2<f64>, f64) {
    let s = world.schedule();
    let half = s
        .reach_start
        .max((world.start() - world.target_center()).norm())
        + s.zone_radius;
    (world.target_center(), half)
}

/// `max |field(t, x)|` over a grid on the region and `[0, t_f]`.
fn sup_over_region(world: &World, value: impl Fn(f64, f64, f64) -> f64) -> f64 {
    const N: usize = 32;
    const T: usize = 12;
    let (c, half) = region(world);
    let tf = world.horizon.0;
    let mut worst: f64 = 0.0;
    for a in 0..=T {
        let t = tf * a as f64 / T as f64;
        for i in 0..=N {
            for j in 0..=N {
                let x1 = c.x - half + 2.0 * half * i as f64 / N as f64;
                let x2 = c.y - half + 2.0 * half * j as f64 / N as f64;
                let v = value(t, x1, x2);
                if v.is_finite() {
                    worst = worst.max(v);
                }
            }
        }
    }
    worst
}

/// The worst disturbance force on a rigid body, with its parts named for the message.
fn disturbance_bound(world: &World, r: &RigidSpec, speed: f64) -> (f64, String) {
    let d = &r.disturbance;
    let constant = Vector2::new(d.constant[0].0, d.constant[1].0).norm();
    let sine = d.sine.as_ref().map_or(0.0, |s| {
        Vector2::new(s.amplitude[0].0, s.amplitude[1].0).norm()
    });
    let gusts = d.gusts.as_ref().map_or(0.0, |g| g.strength.0);
    let field = d.field.as_ref().map_or(0.0, |f| {
        sup_over_region(world, |t, x1, x2| {
            Vector2::new(f[0].eval(t, x1, x2), f[1].eval(t, x1, x2)).norm()
        })
    });
    let friction = r.ground_friction.coulomb.0 + r.ground_friction.viscous.0 * speed;
    let total = constant + sine + gusts + field + friction;
    let parts = [
        ("ground friction", friction),
        ("gusts", gusts),
        ("field", field),
        ("constant", constant),
        ("sine", sine),
    ]
    .iter()
    .filter(|(_, v)| *v > 0.0)
    .map(|(n, v)| format!("{n} {v:.2}"))
    .collect::<Vec<_>>()
    .join(", ");
    (total, parts)
}

/// Singular values `(min, max)` of a 2x2 matrix.
fn singular_values(m: &Matrix2<f64>) -> (f64, f64) {
    let s = m.singular_values();
    (s.min(), s.max())
}

/// The cascade's warnings (rigid plants): force budget, both gain windows and the rate.
fn rigid(world: &World, r: &RigidSpec, cbar: f64, h: f64, out: &mut Vec<Warning>) {
    let sense = Sensing::of(world);
    let Some(cas) = &world.controller.cascade else {
        return;
    };
    let (k1, k2, rho0, rho_inf, l) = (cas.k1.0, cas.k2.0, cas.rho0.0, cas.rho_inf.0, cas.decay.0);
    let rc = world.controller.zone_radius.0;
    let m = r.mass.0;
    let gain = r.actuator.gain.matrix();
    let (s_min, s_max) = singular_values(&gain);
    let b_min = symmetric_part_min_eig(&gain) / m;
    let g_max = s_max / m;
    // Outer barrier: rho = r_c, g = 1, D = rho0 + c̄ (theory §2).
    let xi1 = ((rho0 + cbar) / (2.0 * k1)).tanh();
    let speed = k1 * eps(xi1.min(0.999_999)) + rho0;
    let (delta, parts) = disturbance_bound(world, r, speed);
    // The zone starts at its nominal speed ū while the body is at rest: catching it within
    // half the zone takes an acceleration of ū² / r_c.
    let start_speed = world
        .controller
        .zone_speed_limit
        .map(|v| v.0)
        .or(world.controller.nominal.as_ref().map(|n| n.max_speed.0))
        .unwrap_or(0.0);
    let demand = m * start_speed * start_speed / rc;
    if let Some(fmax) = r.actuator.force_limit.map(|f| f.0) {
        let cap = fmax * s_min;
        if delta + demand > cap {
            out.push(Warning {
                rule: FORCE_BUDGET,
                message: format!(
                    "the worst disturbance is {delta:.2} N ({parts}; viscous at the zone's \
                     speed bound {speed:.2} m/s) and catching the zone as it starts at \
                     {start_speed:.2} m/s takes m ū² / r_c = {demand:.2} N, but the actuator \
                     delivers only {cap:.2} N in its weakest direction (force_limit {fmax} N x \
                     smallest singular value of B {s_min:.3}); raise force_limit to at least \
                     {:.1} N, widen the zone, slow the nominal or weaken the disturbance",
                    (delta + demand) / s_min
                ),
            });
        }
    }
    let outer = SampledLoop {
        h,
        delay: sense.delay,
        k: k1,
        rho: rc,
        reach: 1.0,
    };
    window(
        "outer (xi1, k1)",
        outer,
        (xi1 + sense.position / rc).min(1.0),
        out,
    );
    // Inner barrier, g = B/m, twice (theory §2 bounds v_d's rate through 1/(1 - xi1²), far
    // above what runs show, so the check splits it):
    // - at the start, in the wide funnel rho0: the disturbance, the funnel's shrinking rate
    //   and the rate 2 k1 ū / r_c at which v_d moves while the body catches the zone;
    // - steady, in the narrow funnel rho_inf: the disturbance and the shrinking rate.
    let zone_pull = 2.0 * k1 * start_speed / rc;
    let d2 = delta / m + l * (rho0 - rho_inf);
    let predict = |d: f64| {
        if b_min > 0.0 {
            (d / (2.0 * b_min * k2)).tanh()
        } else {
            1.0
        }
    };
    // Sensing noise moves e2 directly (velocity) and through v_d's slope 2 k1 / r_c (position).
    let noise = 2.0 * k1 / rc * sense.position + sense.velocity;
    let inner = |rho: f64| SampledLoop {
        h,
        delay: sense.delay,
        k: k2,
        rho,
        reach: reach(&(gain / m)),
    };
    let start = (predict(d2 + zone_pull) + noise / rho0).min(1.0);
    window(
        "inner at the start (xi2, k2, rho0)",
        inner(rho0),
        start,
        out,
    );
    let steady = (predict(d2) + noise / rho_inf).min(1.0);
    window("inner (xi2, k2, rho_inf)", inner(rho_inf), steady, out);
    // Rate: the inner window is empty when h D2 > 0.9 rho_inf b_min / g_max (theory §3).
    if b_min > 0.0 && d2 > 0.0 {
        let h_max = RATE_FACTOR * rho_inf * b_min / (g_max * d2);
        if h > h_max {
            out.push(Warning {
                rule: RATE,
                message: format!(
                    "at dt = {h:.3e} s no k2 keeps the velocity funnel: the worst velocity change \
                     in one step ({:.3} m/s) does not fit in 0.9 rho_inf b_min/g_max = {:.3} \
                     m/s (b_min = {b_min:.3}, g_max = {g_max:.3} per kg: a misaligned or uneven \
                     actuator narrows it); use dt <= {h_max:.3e} s, or a wider rho_inf",
                    h * d2,
                    RATE_FACTOR * rho_inf * b_min / g_max
                ),
            });
        }
    }
}

/// The first-order law's warnings (ode plants): its gain window and rate.
fn ode(world: &World, o: &OdeSpec, cbar: f64, h: f64, out: &mut Vec<Warning>) {
    let sense = Sensing::of(world);
    let Some(k) = world.controller.gain.map(|k| k.0.abs()) else {
        return;
    };
    let rc = world.controller.zone_radius.0;
    let at = |t: f64, x1: f64, x2: f64| {
        let e = |e: &super::expr::Expr| e.eval(t, x1, x2);
        Matrix2::new(e(&o.g[0][0]), e(&o.g[0][1]), e(&o.g[1][0]), e(&o.g[1][1]))
    };
    let f_bar = sup_over_region(world, |t, x1, x2| {
        let w = o.w.as_ref().map_or(Vector2::zeros(), |w| {
            Vector2::new(w[0].eval(t, x1, x2), w[1].eval(t, x1, x2))
        });
        (Vector2::new(o.f[0].eval(t, x1, x2), o.f[1].eval(t, x1, x2)) + w).norm()
    });
    let g_max = sup_over_region(world, |t, x1, x2| singular_values(&at(t, x1, x2)).1);
    // The narrowest reach over the region (its reciprocal's largest value).
    let sign = world.controller.gain.map_or(1.0, |k| k.0.signum());
    let g_reach = 1.0 / sup_over_region(world, |t, x1, x2| 1.0 / reach(&(at(t, x1, x2) * sign)));
    // The smallest |λ_min(g_s)| over the region, as the largest of its reciprocal.
    let g_min = 1.0
        / sup_over_region(world, |t, x1, x2| {
            1.0 / symmetric_part_min_eig(&at(t, x1, x2)).abs()
        });
    let d = f_bar + cbar;
    let xi = if g_min > 0.0 {
        (d / (2.0 * k * g_min)).tanh()
    } else {
        1.0
    };
    let zone = SampledLoop {
        h,
        delay: sense.delay,
        k,
        rho: rc,
        reach: g_reach,
    };
    window(
        "zone (xi, k)",
        zone,
        (xi + sense.position / rc).min(1.0),
        out,
    );
    if g_min > 0.0 && d > 0.0 {
        let h_max = RATE_FACTOR * rc * g_min / (g_max * d);
        if h > h_max {
            out.push(Warning {
                rule: RATE,
                message: format!(
                    "at dt = {h:.3e} s no gain keeps the zone: the worst change in one step \
                     ({:.3} m) does not fit in 0.9 r_c g_min/g_max = {:.3} m; use dt <= \
                     {h_max:.3e} s or a wider zone",
                    h * d,
                    RATE_FACTOR * rc * g_min / g_max
                ),
            });
        }
    }
}

/// Warns when a barrier's predicted peak `xi` lies past its sampled window's edge.
fn window(which: &str, l: SampledLoop, xi: f64, out: &mut Vec<Warning>) {
    let delay = if l.delay > 0 {
        format!(" with {} step(s) of delay", l.delay)
    } else {
        String::new()
    };
    let message = match l.edge() {
        None => format!(
            "{which}: at dt = {:.3e} s{delay} the loop gain 2 h k / rho = {:.2} exceeds {:.2} \
             even at the funnel's centre (the limit 2 Re λ / |λ|² of the input gain, less with \
             delay), so the sampled loop overshoots the funnel; lower the \
             gain below {:.3} or the step",
            l.h,
            l.centre_gain(),
            l.limit(),
            l.k * l.limit() / l.centre_gain()
        ),
        Some(edge) if xi > edge => format!(
            "{which}: the barrier is predicted to reach xi = {xi:.3} (tanh(D / (2 g_min k)) plus \
             sensing noise), but at dt = {:.3e} s{delay} its sampled loop gain stays under {:.2} \
             only up to xi = {edge:.3}; raise the gain (wider margin) while keeping the loop \
             gain at the centre ({:.2}) small, or shorten the step",
            l.h,
            l.limit(),
            l.centre_gain()
        ),
        Some(_) => return,
    };
    out.push(Warning {
        rule: GAIN_WINDOW,
        message,
    });
}

/// Gaps that meet Assumption 2.2 but not once each ball grows by `(c̄ + |b_j'|) h / 2`.
fn sampling_margin(world: &World, speeds: &[f64], cbar: f64, h: f64, out: &mut Vec<Warning>) {
    let extra: Vec<f64> = speeds.iter().map(|v| (cbar + v) * h / 2.0).collect();
    for TightPair {
        pair: (i, j),
        distance,
        time,
        need,
        need_sampled,
    } in assumptions::tight_pairs(world, &extra)
    {
        let (a, b) = (&world.obstacles[i], &world.obstacles[j]);
        out.push(Warning {
            rule: SAMPLING_MARGIN,
            message: format!(
                "obstacles {} and {} come within {distance:.4} at t = {time:.3}: enough for the \
                 zone ({need:.4}), but the controller grows each ball by (|u_c| + |b'|) h / 2 \
                 ({:.4} and {:.4} at c̄ = {cbar:.2} m/s), so it needs {need_sampled:.4}; widen \
                 the gap by {:.4} or shorten the step",
                a.label(i),
                b.label(j),
                extra[i],
                extra[j],
                need_sampled - distance
            ),
        });
    }
}
