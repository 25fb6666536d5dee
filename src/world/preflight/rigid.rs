//! The cascade's pre-flight warnings (rigid plants): force budget, gain windows, rate.

use super::super::World;
use super::super::rigid::{RigidSpec, symmetric_part_min_eig};
use super::{
    FORCE_BUDGET, RATE, SampledLoop, Sensing, Warning, eps, rate_bound, reach, singular_values,
    sup_over_region, window,
};
use nalgebra::Vector2;

/// The cascade's warnings (rigid plants): force budget, both gain windows and the rate.
pub(super) fn rigid(world: &World, r: &RigidSpec, cbar: f64, h: f64, out: &mut Vec<Warning>) {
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
    let start_speed = start_speed(world);
    let demand = m * start_speed * start_speed / rc;
    let need = Need {
        delta,
        parts: &parts,
        speed,
        start_speed,
        demand,
    };
    force_budget(r, s_min, &need, out);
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
    rate(h, rho_inf, b_min, g_max, d2, out);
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

/// The zone's speed ū as it starts: its speed limit, else the nominal's top speed.
fn start_speed(world: &World) -> f64 {
    world
        .controller
        .zone_speed_limit
        .map(|v| v.0)
        .or(world.controller.nominal.as_ref().map(|n| n.max_speed.0))
        .unwrap_or(0.0)
}

/// What the actuator must deliver: the worst disturbance (and what it is made of, at the
/// zone's speed bound) plus the force that catches the zone as it starts.
struct Need<'a> {
    delta: f64,
    parts: &'a str,
    speed: f64,
    start_speed: f64,
    demand: f64,
}

/// Force budget: the weakest direction of `B` times the force limit must cover the need.
fn force_budget(r: &RigidSpec, s_min: f64, need: &Need, out: &mut Vec<Warning>) {
    let Need {
        delta,
        parts,
        speed,
        start_speed,
        demand,
    } = *need;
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
}

/// Rate: the inner window is empty when h D2 > 0.9 rho_inf b_min / g_max (theory §3).
fn rate(h: f64, rho_inf: f64, b_min: f64, g_max: f64, d2: f64, out: &mut Vec<Warning>) {
    if let Some((h_max, room)) = rate_bound(rho_inf, b_min, g_max, d2)
        && h > h_max
    {
        out.push(Warning {
            rule: RATE,
            message: format!(
                "at dt = {h:.3e} s no k2 keeps the velocity funnel: the worst velocity change \
                     in one step ({:.3} m/s) does not fit in 0.9 rho_inf b_min/g_max = {:.3} \
                     m/s (b_min = {b_min:.3}, g_max = {g_max:.3} per kg: a misaligned or uneven \
                     actuator narrows it); use dt <= {h_max:.3e} s, or a wider rho_inf",
                h * d2,
                room
            ),
        });
    }
}
