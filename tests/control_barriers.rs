//! Avoid and reach barriers (`vcz::control::barrier`): values against their definitions,
//! gradients and time derivatives against central finite differences at random points.
//!
//! Finite-difference tolerance: the central difference of a smooth `f` with step `d` errs by
//! `d^2 |f'''| / 6` (truncation) plus about `eps |f| / d` (rounding, `eps = 2.2e-16`). The
//! barriers are quadratic in `c`, so in `c` only rounding remains. In `t` they are quadratic
//! in the obstacle's position, which moves on a circle here (so that `b'' != 0` and a wrong
//! `dh/dt` cannot hide behind linear motion); its third derivative is bounded by a few
//! `|c - b| R w^3`. With `d = 1e-5` and the magnitudes drawn below (|h| < 1e3, R w^3 < 30)
//! both terms stay below about 1e-7, so a relative tolerance of 1e-6 is safe yet far below
//! any real mistake (a dropped factor 2 or sign changes the result by O(1)).

use nalgebra::Vector2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vcz::control::barrier::{Barrier, ReachSchedule, avoid, reach};

const STEP: f64 = 1e-5;
const REL_TOL: f64 = 1e-6;

fn close(a: f64, b: f64, what: &str) {
    let tol = REL_TOL * (1.0 + a.abs().max(b.abs()));
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} vs {b} (diff {:.3e}, tol {tol:.3e})",
        (a - b).abs()
    );
}

fn point(rng: &mut ChaCha8Rng, span: f64) -> Vector2<f64> {
    Vector2::new(rng.random_range(-span..span), rng.random_range(-span..span))
}

/// Central differences of `h(c)` in each coordinate.
fn grad_fd(h: impl Fn(Vector2<f64>) -> f64, c: Vector2<f64>) -> Vector2<f64> {
    let ex = Vector2::new(STEP, 0.0);
    let ey = Vector2::new(0.0, STEP);
    Vector2::new(
        (h(c + ex) - h(c - ex)) / (2.0 * STEP),
        (h(c + ey) - h(c - ey)) / (2.0 * STEP),
    )
}

/// An obstacle center on a circle: position and exact velocity at `t`.
#[derive(Clone, Copy)]
struct Orbit {
    center: Vector2<f64>,
    radius: f64,
    rate: f64,
    phase: f64,
}

impl Orbit {
    fn at(&self, t: f64) -> (Vector2<f64>, Vector2<f64>) {
        let a = self.rate * t + self.phase;
        (
            self.center + self.radius * Vector2::new(a.cos(), a.sin()),
            self.radius * self.rate * Vector2::new(-a.sin(), a.cos()),
        )
    }
}

#[test]
fn avoid_value_gradient_and_time_derivative() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xba55_0001);
    for i in 0..500 {
        let c = point(&mut rng, 10.0);
        let orbit = Orbit {
            center: point(&mut rng, 10.0),
            radius: rng.random_range(0.0..3.0),
            rate: rng.random_range(-2.0..2.0),
            phase: rng.random_range(0.0..std::f64::consts::TAU),
        };
        let t = rng.random_range(0.0..20.0);
        let r_j = rng.random_range(0.01..3.0);
        let r_c = rng.random_range(0.01..1.0);
        let (b, b_dot) = orbit.at(t);
        let h: Barrier = avoid(c, b, b_dot, r_j, r_c);

        // The definition, eq. 6.
        let want = (c - b).norm_squared() - (r_j + r_c).powi(2);
        close(h.value, want, &format!("#{i} avoid value"));

        // dh/dc against differences in c at fixed t (the velocity argument must not matter).
        let fd = grad_fd(|cc| avoid(cc, b, b_dot, r_j, r_c).value, c);
        close(h.gradient.x, fd.x, &format!("#{i} avoid dh/dc1"));
        close(h.gradient.y, fd.y, &format!("#{i} avoid dh/dc2"));

        // dh/dt at fixed c, as the obstacle moves along its orbit.
        let at_t = |tt: f64| {
            let (bb, vv) = orbit.at(tt);
            avoid(c, bb, vv, r_j, r_c).value
        };
        let fd_t = (at_t(t + STEP) - at_t(t - STEP)) / (2.0 * STEP);
        close(h.time_derivative, fd_t, &format!("#{i} avoid dh/dt"));
    }
}

#[test]
fn avoid_is_zero_on_the_inflated_boundary_and_signs_are_right() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xba55_0002);
    for _ in 0..100 {
        let b = point(&mut rng, 5.0);
        let (r_j, r_c) = (rng.random_range(0.1..2.0), rng.random_range(0.1..1.0));
        let a = rng.random_range(0.0..std::f64::consts::TAU);
        let dir = Vector2::new(a.cos(), a.sin());
        let on = avoid(b + dir * (r_j + r_c), b, Vector2::zeros(), r_j, r_c);
        assert!(on.value.abs() < 1e-9, "boundary value {}", on.value);
        assert!(avoid(b + dir * (r_j + r_c) * 1.01, b, Vector2::zeros(), r_j, r_c).value > 0.0);
        assert!(avoid(b + dir * (r_j + r_c) * 0.99, b, Vector2::zeros(), r_j, r_c).value < 0.0);
        // The gradient points away from the obstacle; an obstacle approaching makes h fall.
        assert!(on.gradient.dot(&dir) > 0.0);
        let approaching = avoid(b + dir * (r_j + r_c), b, dir, r_j, r_c);
        assert!(approaching.time_derivative < 0.0);
    }
}

fn random_schedule(rng: &mut ChaCha8Rng) -> ReachSchedule {
    ReachSchedule {
        start: rng.random_range(0.5..20.0),
        end: rng.random_range(0.1..2.0),
        horizon: rng.random_range(1.0..20.0),
    }
}

#[test]
fn reach_schedule_radius_and_rate() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xba55_0003);
    for i in 0..300 {
        let s = random_schedule(&mut rng);
        close(s.radius(0.0), s.start, &format!("#{i} r_r(0)"));
        close(s.radius(s.horizon), s.end, &format!("#{i} r_r(t_f)"));
        // Linear in between: the midpoint is the mean of the ends.
        close(
            s.radius(s.horizon / 2.0),
            (s.start + s.end) / 2.0,
            &format!("#{i} r_r(t_f/2)"),
        );
        // The rate against a central difference strictly inside (0, t_f).
        let t = rng.random_range(STEP * 10.0..s.horizon - STEP * 10.0);
        let fd = (s.radius(t + STEP) - s.radius(t - STEP)) / (2.0 * STEP);
        close(s.rate(t), fd, &format!("#{i} r_r'({t})"));
        close(
            s.rate(t),
            (s.end - s.start) / s.horizon,
            &format!("#{i} r_r' formula"),
        );
        // Held after t_f: radius at r_rf, rate zero, and the difference agrees.
        for after in [
            s.horizon,
            s.horizon + 1e-3,
            s.horizon * 1.5,
            s.horizon + 100.0,
        ] {
            assert_eq!(
                s.radius(after),
                s.end,
                "#{i} r_r({after}) after t_f = {}",
                s.horizon
            );
            assert_eq!(s.rate(after), 0.0, "#{i} r_r'({after}) after t_f");
        }
        let late = s.horizon + 1.0;
        let fd_late = (s.radius(late + STEP) - s.radius(late - STEP)) / (2.0 * STEP);
        assert_eq!(fd_late, 0.0);
        // Continuous at t_f: no jump when the hold starts.
        assert!((s.radius(s.horizon - 1e-9) - s.end).abs() < 1e-6 * (1.0 + s.start));
    }
}

#[test]
fn reach_value_gradient_and_time_derivative() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xba55_0004);
    for i in 0..500 {
        let s = random_schedule(&mut rng);
        let target = point(&mut rng, 10.0);
        let c = target + point(&mut rng, 15.0);
        // Before t_f (away from the kink at t_f, where dh/dt is one-sided) and after it.
        let t = if i % 4 == 3 {
            s.horizon + rng.random_range(0.01..10.0)
        } else {
            rng.random_range(0.01..s.horizon - 0.01)
        };
        let h = reach(c, t, target, &s);

        // The definition, eq. 7.
        let r = s.radius(t);
        close(
            h.value,
            r * r - (c - target).norm_squared(),
            &format!("#{i} reach value"),
        );

        let fd = grad_fd(|cc| reach(cc, t, target, &s).value, c);
        close(h.gradient.x, fd.x, &format!("#{i} reach dh/dc1"));
        close(h.gradient.y, fd.y, &format!("#{i} reach dh/dc2"));

        let fd_t = (reach(c, t + STEP, target, &s).value - reach(c, t - STEP, target, &s).value)
            / (2.0 * STEP);
        close(
            h.time_derivative,
            fd_t,
            &format!("#{i} reach dh/dt at t = {t}"),
        );
        if t > s.horizon {
            assert_eq!(
                h.time_derivative, 0.0,
                "#{i}: the held radius does not move"
            );
        } else {
            // 2 r_r r_r' with a shrinking radius is negative.
            assert_eq!(h.time_derivative < 0.0, s.end < s.start, "#{i}");
        }
    }
}

#[test]
fn reach_gradient_vanishes_at_the_target_only() {
    // DESIGN §2.1: at the target dh_d/dc -> 0 while dh_d/dt < 0, the reason for the
    // alpha_reach floor. The gradient is -2 (c - b_R).
    let s = ReachSchedule {
        start: 15.0,
        end: 0.5,
        horizon: 10.0,
    };
    let target = Vector2::new(10.0, 10.0);
    let h = reach(target, 5.0, target, &s);
    assert_eq!(h.gradient, Vector2::zeros());
    assert!(h.time_derivative < 0.0);
    let off = reach(target + Vector2::new(0.3, -0.4), 5.0, target, &s);
    close(off.gradient.norm(), 1.0, "|dh/dc| = 2 |c - b_R|");
    assert!(
        off.gradient.dot(&Vector2::new(0.3, -0.4)) < 0.0,
        "points toward the target"
    );
}

/// Mutation survivor (issue #23, `peers.rs` `peer_row`): a peer row's coefficient is the
/// gradient of `h_ij = |c_i - c_j| - (r_i + r_j)` in `c_i` (a unit normal, not `c_i - c_j`
/// unscaled), against central differences at random zones, with both rules.
#[test]
fn peer_rows_have_the_gradient_of_the_zone_distance() {
    use vcz::control::peers::{PeerRule, PeerZone, peer_row};
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    for _ in 0..200 {
        let c = point(&mut rng, 10.0);
        let peer = PeerZone {
            center: point(&mut rng, 10.0),
            velocity: point(&mut rng, 2.0),
            radius: rng.random_range(0.1..1.0),
        };
        let (own, period, alpha) = (0.5, 0.01, 2.0);
        for (rule, share, other) in [
            (
                PeerRule::Reciprocal,
                0.5,
                peer.center + peer.velocity * period,
            ),
            (PeerRule::Static, 1.0, peer.center),
        ] {
            let h = |c: Vector2<f64>| (c - other).norm() - (own + peer.radius);
            let row = peer_row(c, own, &peer, period, alpha, rule);
            for (k, e) in [Vector2::x(), Vector2::y()].into_iter().enumerate() {
                let fd = (h(c + e * STEP) - h(c - e * STEP)) / (2.0 * STEP);
                close(row.coef[k], fd, "peer row coefficient");
            }
            close(row.offset, share * alpha * h(c), "peer row offset");
        }
    }
}
