//! Every term of the judge's between-samples bound, the target half of the certificate, a
//! pinned `inconclusive`, and collisions on the judge's own geometry for every shape pair
//! (issue #17). Scripted motions fed straight to `Judge::observe` (no engine, no controller:
//! the engine's contact flags are all `false`), so what is judged is the geometry alone.
//!
//! The bound over a step of length `h` is `(d_k + d_{k+1} - L h) / 2`, with
//! `L = max(|v_k|, |v_{k+1}|, chord) + |w| R_A + (obstacle speed from its law) + |spin| R_B`.
//! Each "between samples" case below has both samples clear, so the sampled distance alone
//! would miss it, and is built so that dropping the term it is named after leaves the whole
//! step's bound above `L' h` (with `L'` the bound's speed without that term): the judge would
//! then run neither the time of impact nor bisection and certify the hit. Every expected value
//! is a closed form written out in the comments, never a copied output.

use nalgebra::Vector2;
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use vcz::certify::{ContactKind, Verdict, Witness};
use vcz::world::motion::MotionLaw;
use vcz::world::shape::ShapeSpec;
use vcz::world::values::Num;
use vcz::world::{Kinematics, ReachMode};

use crate::support::oracle;
use crate::support::script::*;
use oracle::v;

/// Parry's time of impact bisects along the separating axis until the support gap is under
/// `10 eps = 2.2e-15` m (or the time bracket under `2.2e-15` s); every contact dated here
/// closes at 1 m/s or more, so the date is off by well under 1e-12 s. 1e-9 s leaves room for
/// the GJK closest points it starts from.
const TOI_TOL: f64 = 1e-9;

/// A touch strictly between two clear samples, dated by parry's time of impact at `t_c`.
fn assert_dated_touch(r: &Run, t_c: f64, what: &str) {
    let c = &r.cert;
    assert_eq!(c.verdict, Verdict::Violated, "{what}: {c:#?}");
    assert!(
        r.distances.iter().flatten().all(|&d| d > 0.0),
        "{what}: every sample must be clear, {:?}",
        r.distances
    );
    let v = c.first_violation.as_ref().expect("a touch");
    assert_eq!(
        (v.kind, v.witness),
        (ContactKind::Touch, Witness::TimeOfImpact),
        "{what}: {v:#?}"
    );
    assert_eq!((v.gap, v.depth), (0.0, 0.0), "{what}");
    close(v.time, t_c, TOI_TOL, what);
    assert!(
        c.reasons.iter().any(|s| s.contains("between samples")),
        "{what}: {:?}",
        c.reasons
    );
}

/// A near miss whose smallest true gap is `gap`: certified, every step proven, and the
/// proven lower bound positive and no larger than the true gap (a lower bound above the true
/// minimum would be a false proof).
fn assert_certified_near_miss(r: &Run, gap: f64, what: &str) {
    let c = &r.cert;
    assert_eq!(c.verdict, Verdict::Certified, "{what}: {c:#?}");
    assert_eq!(c.unproven_steps, 0, "{what}");
    assert!(c.first_violation.is_none(), "{what}");
    assert!(
        c.min_swept_bound > 0.0 && c.min_swept_bound <= gap + 1e-12,
        "{what}: swept bound {} vs true gap {gap}",
        c.min_swept_bound
    );
}

// ---------------------------------------------------------------------------------------------
// 1. Every term of the bound.

/// The body term is `max(|v_k|, |v_{k+1}|, chord)`, each of the three in turn the largest.
/// A point body goes from (0, 0) to (0.04, 0) in `h = 0.01` (chord 4 m/s) past a still disc of
/// radius 0.1 at (5, 0): `d_0 = 4.9`, `d_1 = 4.86`. The bound `(9.76 - L h) / 2` stays far above
/// `L h`, so neither time of impact nor bisection touches it: the judge's swept bound is the
/// formula itself.
#[test]
fn body_speed_term_is_the_largest_of_both_ends_and_the_chord() {
    let w = world(
        None,
        vec![obstacle(circle(0.1), still(5.0, 0.0), 0.0, 0.0)],
        0.01,
    );
    let h = 0.01;
    // (start velocity, end velocity, expected L)
    for (v0, v1, l) in [
        (3.0, 5.0, 5.0), // the end speed
        (6.0, 1.0, 6.0), // the start speed
        (0.0, 0.0, 4.0), // the chord (the samples report rest)
    ] {
        let samples = [
            (0.0, pose(0.0, 0.0, 0.0, (v0, 0.0), 0.0)),
            (h, pose(0.04, 0.0, 0.0, (v1, 0.0), 0.0)),
        ];
        let r = judge(&w, &samples);
        close(r.distances[0][0], 4.9, 1e-12, "d0");
        close(r.distances[1][0], 4.86, 1e-12, "d1");
        close(
            r.swept[0][0],
            (4.9 + 4.86 - l * h) / 2.0,
            1e-12,
            &format!("bound with v = {v0}, {v1}"),
        );
        assert_eq!(r.cert.verdict, Verdict::Certified);
        assert_eq!(
            r.cert.toi_checks, 0,
            "a comfortable bound needs no cross-check"
        );
    }
    // A point has no reach: its spin adds nothing (`|w| R_A` with `R_A = 0`).
    let spun = [
        (0.0, pose(0.0, 0.0, 0.0, (0.0, 0.0), 50.0)),
        (h, pose(0.04, 0.0, 0.5, (0.0, 0.0), 50.0)),
    ];
    close(
        judge(&w, &spun).swept[0][0],
        (4.9 + 4.86 - 4.0 * h) / 2.0,
        1e-12,
        "spinning point",
    );
}

/// A point body at 100 m/s from (-0.55, 0) to (0.45, 0) in one 10 ms step, through a still disc
/// of radius 0.1 at the origin. Samples clear by 0.45 and 0.35; the body reaches the disc at
/// `x = -0.1`, `t_c = 0.45 / 100 = 0.0045` s. With `L = 100` the step's bound is
/// `(0.45 + 0.35 - 1) / 2 = -0.1`. Without the body's speed, `L = 0` (the disc is still and
/// does not spin) and the bound would be `+0.4 > L h = 0`: certified, and this test fails.
///
/// The twin: the disc at (0, 0.15), so the body passes 0.05 clear at `t = 0.0055`; the whole
/// step's bound fails, bisection proves it.
#[test]
fn fast_body_is_caught_between_samples_and_its_near_miss_certified() {
    let h = 0.01;
    let samples = straight((-0.55, 0.0), (0.45, 0.0), h);
    let hit = world(
        None,
        vec![obstacle(circle(0.1), still(0.0, 0.0), 0.0, 0.0)],
        h,
    );
    let r = judge(&hit, &samples);
    close(r.distances[0][0], 0.45, 1e-12, "d0");
    close(r.distances[1][0], 0.35, 1e-12, "d1");
    close(r.swept[0][0], -0.1, 1e-12, "whole-step bound");
    assert_dated_touch(&r, 0.0045, "fast body");

    let miss = world(
        None,
        vec![obstacle(circle(0.1), still(0.0, 0.15), 0.0, 0.0)],
        h,
    );
    let r = judge(&miss, &samples);
    // d0 = hypot(0.55, 0.15) - 0.1, d1 = hypot(0.45, 0.15) - 0.1.
    close(
        r.distances[0][0],
        0.55f64.hypot(0.15) - 0.1,
        1e-12,
        "twin d0",
    );
    close(
        r.distances[1][0],
        0.45f64.hypot(0.15) - 0.1,
        1e-12,
        "twin d1",
    );
    assert_certified_near_miss(&r, 0.05, "fast body near miss");
}

/// The reach `R_A` the judge multiplies the turn rate by: a box's half-diagonal, a capsule's
/// half-length plus radius, a polygon's farthest vertex from its reference point (for a
/// polygon that is not its enclosing circle's radius). Checked on the shape code and on the
/// judge's own bound: a bar turning from 0.3 to 0.32 rad in `h = 0.01` (`w = 2`) about the
/// origin, far from a still disc of radius 0.1 at (5, 0), has the swept bound
/// `(d_0 + d_1 - 2 R_A h) / 2` with the distances in closed form:
/// capsule (half-length 1, radius 0.05): its end cap is nearest,
///   `d(th) = sqrt(1 + 25 - 10 cos th) - 0.05 - 0.1`;
/// box (1, 0.05): the disc's center in the box frame is `(5 cos th, -5 sin th)`, beyond the
///   corner `(1, -0.05)` in both coordinates, so `d(th) = |p - (1, -0.05)| - 0.1`.
#[test]
fn box_and_capsule_reach_is_half_diagonal_and_half_length_plus_radius() {
    let bar_box = cuboid(1.0, 0.05);
    let bar_capsule = capsule(1.0, 0.05);
    let box_reach = 1.0f64.hypot(0.05); // 1.00124922...
    let capsule_reach = 1.05;
    close(bar_box.reach_from_origin(), box_reach, 1e-15, "box reach");
    close(
        bar_capsule.reach_from_origin(),
        capsule_reach,
        1e-15,
        "capsule reach",
    );
    assert_eq!(bar_box.bounding_ball(), (Vector2::zeros(), box_reach));
    assert_eq!(
        bar_capsule.bounding_ball(),
        (Vector2::zeros(), capsule_reach)
    );
    // The kite of the rotating-obstacle test: reach 1 (its tip) about the reference point,
    // while its enclosing circle (on the tip and the back vertex) has radius 0.6.
    let k = kite();
    close(k.reach_from_origin(), 1.0, 1e-15, "kite reach");
    close(k.bounding_ball().1, 0.6, 1e-9, "kite enclosing circle");

    let disc = || vec![obstacle(circle(0.1), still(5.0, 0.0), 0.0, 0.0)];
    let (h, w, th0, th1) = (0.01, 2.0, 0.3, 0.32);
    let samples = [
        (0.0, pose(0.0, 0.0, th0, (0.0, 0.0), w)),
        (h, pose(0.0, 0.0, th1, (0.0, 0.0), w)),
    ];
    let d_capsule = |th: f64| (26.0 - 10.0 * f64::cos(th)).sqrt() - 0.15;
    let d_box = |th: f64| {
        let p = Vector2::new(5.0 * f64::cos(th), -5.0 * f64::sin(th));
        (p - Vector2::new(1.0, -0.05)).norm() - 0.1
    };
    type Distance = fn(f64) -> f64;
    let cases: [(ShapeSpec, f64, Distance); 2] = [
        (bar_capsule, capsule_reach, d_capsule),
        (bar_box, box_reach, d_box),
    ];
    // The same turn with the samples reporting no spin: the chord's turn rate,
    // `(0.32 - 0.3) / 0.01 = 2`, carries the term alone.
    let unspun = [
        (0.0, pose(0.0, 0.0, th0, (0.0, 0.0), 0.0)),
        (h, pose(0.0, 0.0, th1, (0.0, 0.0), 0.0)),
    ];
    for (shape, reach, d) in cases {
        let wld = world(Some(shape.clone()), disc(), h);
        close(wld.body_radius(), reach, 1e-15, "world body radius");
        for s in [&samples, &unspun] {
            let r = judge(&wld, s);
            close(r.distances[0][0], d(th0), 1e-9, "d0");
            close(r.distances[1][0], d(th1), 1e-9, "d1");
            close(
                r.swept[0][0],
                (d(th0) + d(th1) - w * reach * h) / 2.0,
                1e-9,
                &format!(
                    "{shape:?}: bound with R_A = {reach}, sampled spin {}",
                    s[0].1.spin
                ),
            );
        }
    }
}

/// Two samples 10 ms apart of a bar turning in place at 200 rad/s from `pi/2 - 1` to
/// `pi/2 + 1`: it sweeps through the vertical, where a still disc of radius 0.1 waits at
/// `(0, c)`. Write the bar's angle as `pi/2 - delta`, so `delta(t) = 1 - 200 t`.
fn spinning_bar(shape: ShapeSpec, c: f64) -> Run {
    let h = 0.01;
    let samples = [
        (0.0, pose(0.0, 0.0, FRAC_PI_2 - 1.0, (0.0, 0.0), 200.0)),
        (h, pose(0.0, 0.0, FRAC_PI_2 + 1.0, (0.0, 0.0), 200.0)),
    ];
    let w = world(
        Some(shape),
        vec![obstacle(circle(0.1), still(0.0, c), 0.0, 0.0)],
        h,
    );
    judge(&w, &samples)
}

/// Capsule bar, half-length 1, radius 0.05 (`R_A = 1.05`), disc at `(0, 1.1)`: at the
/// vertical the cap pokes 0.05 into the disc. At `delta` the cap's center is
/// `(sin delta, cos delta)`; the disc's center projects onto the bar's axis at
/// `1.1 cos delta >= 1` near contact, so the cap is the nearest part and contact is when
/// `1 + 1.21 - 2.2 cos delta = 0.15^2`: `cos delta_c = 2.1875 / 2.2`, `t_c = (1 - delta_c) / 200`.
/// At the samples (`delta = +-1`) the disc's center projects inside the segment
/// (`1.1 cos 1 < 1`): gap `1.1 sin 1 - 0.15 = 0.7756` at both. The whole step's bound is
/// `0.7756 - 210 * 0.01 / 2 < 0`; without `|w| R_A` the body's speed is 0 (it turns in place)
/// and the bound would be `+0.7756`: certified, and this test fails.
///
/// Twin: the disc at `1.05 + 0.1 + 0.02`, 0.02 beyond the cap's farthest reach.
#[test]
fn spinning_capsule_bar_is_caught_between_samples() {
    let r = spinning_bar(capsule(1.0, 0.05), 1.1);
    let gap = 1.1 * 1f64.sin() - 0.15;
    close(r.distances[0][0], gap, 1e-9, "d0");
    close(r.distances[1][0], gap, 1e-9, "d1");
    close(
        r.swept[0][0],
        gap - 210.0 * 0.01 / 2.0,
        1e-9,
        "whole-step bound",
    );
    let delta_c = (2.1875f64 / 2.2).acos();
    assert!(1.1 * delta_c.cos() >= 1.0, "the cap is the nearest part");
    assert_dated_touch(&r, (1.0 - delta_c) / 200.0, "spinning capsule");

    let r = spinning_bar(capsule(1.0, 0.05), 1.17);
    assert_certified_near_miss(&r, 0.02, "spinning capsule near miss");
}

/// Box bar, half-extents (1, 0.05) (`R_A = rho = hypot(1, 0.05)`), disc at `(0, 1.05)`: at
/// the vertical the end face (at 1) is 0.05 into the disc. The leading corner `(1, 0.05)` is
/// at `rho` from the origin, `phi = atan(0.05)` ahead of the bar's axis, so it makes the angle
/// `gamma = delta - phi` with the vertical; contact when
/// `rho^2 + 1.05^2 - 2 rho 1.05 cos gamma = 0.1^2`, `delta_c = phi + gamma_c`,
/// `t_c = (1 - delta_c) / 200`. The corner is the nearest feature there: the disc's center in
/// the bar's frame, `1.05 (cos delta_c, sin delta_c)`, lies beyond it in both coordinates
/// (checked below); before that (larger `delta`) the nearest feature is the long side, more
/// than 0.1 away. Samples: the long side is nearest, gap `1.05 sin 1 - 0.05 - 0.1`.
/// Without `|w| R_A` the bound would be that gap, positive: certified, and this test fails.
///
/// Twin: the disc at `rho + 0.1 + 0.02`: when the corner points at it the gap is 0.02, the
/// smallest along the turn.
#[test]
fn spinning_box_bar_is_caught_between_samples() {
    let rho = 1f64.hypot(0.05);
    let r = spinning_bar(cuboid(1.0, 0.05), 1.05);
    let gap = 1.05 * 1f64.sin() - 0.15;
    close(r.distances[0][0], gap, 1e-9, "d0");
    close(r.distances[1][0], gap, 1e-9, "d1");
    close(r.swept[0][0], gap - 200.0 * rho * 0.01 / 2.0, 1e-9, "bound");
    let gamma_c = ((rho * rho + 1.05 * 1.05 - 0.01) / (2.0 * rho * 1.05)).acos();
    let delta_c = 0.05f64.atan() + gamma_c;
    let p = Vector2::new(delta_c.cos(), delta_c.sin()) * 1.05;
    assert!(p.x > 1.0 && p.y > 0.05, "the corner is the nearest feature");
    assert_dated_touch(&r, (1.0 - delta_c) / 200.0, "spinning box");

    let r = spinning_bar(cuboid(1.0, 0.05), rho + 0.12);
    assert_certified_near_miss(&r, 0.02, "spinning box near miss");
}

/// A kite with its tip at (1, 0) and its other vertices at (0, 0.2), (-0.2, 0), (0, -0.2):
/// reach 1 about its reference point (the origin), enclosing circle 0.6.
fn kite() -> ShapeSpec {
    polygon(&[(1.0, 0.0), (0.0, 0.2), (-0.2, 0.0), (0.0, -0.2)])
}

/// A kite obstacle turning at 100 rad/s about the origin from `pi/2 - 0.5` to `pi/2 + 0.5` in
/// 10 ms, past a still point body at `(0, rho)`. In the kite's frame the point is at
/// `rho (cos psi, sin psi)` with `psi = pi/2 - angle`, `psi(t) = 0.5 - 100 t`.
fn rotating_kite(rho: f64, spin: f64, angle0: f64, twist: bool) -> Run {
    let h = 0.01;
    let w = world(
        None,
        vec![obstacle(kite(), still(0.0, 0.0), angle0, spin)],
        h,
    );
    let samples = [
        (0.0, pose(0.0, rho, 0.0, (0.0, 0.0), 0.0)),
        (h, pose(0.0, rho, 0.0, (0.0, 0.0), 0.0)),
    ];
    judge_with(&w, &samples, twist)
}

/// The point at `rho = 0.9` is inside the kite when its tip points at it. The leading edge
/// `x + 5 y = 1` reaches it when `0.9 cos psi + 4.5 sin psi = 1`, i.e.
/// `psi_c = atan 5 - acos(1 / sqrt(21.06))` (0.0322; the foot is inside the edge), so
/// `t_c = (0.5 - psi_c) / 100`. At the samples (`psi = +-0.5`) the point is nearest that edge
/// (the foot is inside it): gap `(0.9 cos 0.5 + 4.5 sin 0.5 - 1) / sqrt 26 = 0.3819`. The step's
/// bound is `0.3819 - 100 * 1 * 0.01 / 2 < 0`; without `|spin| R_B` the kite's speed bound is 0
/// (it does not translate) and the bound is `+0.3819`: certified, and this test fails. With the
/// kite's enclosing-circle radius 0.6 in place of its reach 1 the bound would be
/// `0.3819 - 0.3 > 0`, and bisection would take the whole step as proven: it fails too.
///
/// Twin: the point at `rho = 1.02`, 0.02 beyond the tip (the tip vertex is its nearest point
/// when it points at it; the distance `sqrt(1.02^2 + 1 - 2.04 cos psi)` is smallest there).
#[test]
fn rotating_polygon_obstacle_is_caught_between_samples() {
    let r = rotating_kite(0.9, 100.0, FRAC_PI_2 - 0.5, true);
    let gap = (0.9 * 0.5f64.cos() + 4.5 * 0.5f64.sin() - 1.0) / 26f64.sqrt();
    close(r.distances[0][0], gap, 1e-9, "d0");
    close(r.distances[1][0], gap, 1e-9, "d1");
    close(r.swept[0][0], gap - 100.0 * 0.01 / 2.0, 1e-9, "bound");
    let psi_c = 5f64.atan() - (1.0 / 21.06f64.sqrt()).acos();
    assert!(
        psi_c > 0.0 && 0.9 * psi_c.cos() < 1.0,
        "foot inside the edge"
    );
    assert_dated_touch(&r, (0.5 - psi_c) / 100.0, "rotating kite");

    let r = rotating_kite(1.02, 100.0, FRAC_PI_2 - 0.5, true);
    assert_certified_near_miss(&r, 0.02, "rotating kite near miss");
}

/// A box obstacle, half-extents (0.1, 0.05), at 60 m/s along x from `x = -0.45`, past a still
/// point body at the origin. Samples: gap 0.35 (its front face at -0.35) and 0.05 (its back
/// face at 0.05). It reaches the point at `t_c = 0.35 / 60`. `L = 60`, bound
/// `(0.35 + 0.05 - 0.6) / 2 = -0.1`; without the obstacle's speed (from its law and from its
/// samples) `L = 0` and the bound is `+0.2`: certified, and this test fails. (The contact is
/// kept off the step's midpoint: see the report on bisection at an exact first contact.)
///
/// Twin: the box's path 0.08 higher, so its lower face passes 0.03 above the point.
#[test]
fn linear_obstacle_speed_is_counted() {
    let h = 0.01;
    let body = [
        (0.0, pose(0.0, 0.0, 0.0, (0.0, 0.0), 0.0)),
        (h, pose(0.0, 0.0, 0.0, (0.0, 0.0), 0.0)),
    ];
    let line = |y: f64| MotionLaw::Linear {
        start: v(-0.45, y),
        velocity: v(60.0, 0.0),
    };
    let w = world(
        None,
        vec![obstacle(cuboid(0.1, 0.05), line(0.0), 0.0, 0.0)],
        h,
    );
    let r = judge(&w, &body);
    close(r.distances[0][0], 0.35, 1e-12, "d0");
    close(r.distances[1][0], 0.05, 1e-12, "d1");
    close(r.swept[0][0], -0.1, 1e-12, "bound");
    assert_dated_touch(&r, 0.35 / 60.0, "linear obstacle");

    let w = world(
        None,
        vec![obstacle(cuboid(0.1, 0.05), line(0.08), 0.0, 0.0)],
        h,
    );
    assert_certified_near_miss(&judge(&w, &body), 0.03, "linear obstacle near miss");
}

/// A disc of radius `r` on a circle of radius 1 about the origin at `omega`, starting `a` rad
/// before the still point body at `(0, body_y)` (phase `pi/2 - a`), over one 10 ms step. With
/// the body on the orbit (`body_y = 1`) the centers are `2 sin(|phi| / 2)` apart when the disc
/// is `phi` rad from the body.
fn orbiting(r: f64, omega: f64, a: f64, body_y: f64, twist: bool) -> Run {
    let h = 0.01;
    let law = MotionLaw::Circular {
        center: v(0.0, 0.0),
        radius: Num(1.0),
        angular_speed: Num(omega),
        phase: Num(FRAC_PI_2 - a),
    };
    let w = world(None, vec![obstacle(circle(r), law, 0.0, 0.0)], h);
    let body = [
        (0.0, pose(0.0, body_y, 0.0, (0.0, 0.0), 0.0)),
        (h, pose(0.0, body_y, 0.0, (0.0, 0.0), 0.0)),
    ];
    judge_with(&w, &body, twist)
}

/// Circular law, small step: a disc of radius 0.02 at 10 rad/s (10 m/s), from 0.05 rad before
/// the body to 0.05 rad past it in 10 ms. Samples clear by `2 sin 0.025 - 0.02 = 0.03`, bound
/// `0.03 - 10 * 0.01 / 2 < 0`; without the obstacle's speed the bound is `+0.03`. Contact when
/// `2 sin(phi / 2) = 0.02`: `t_c = (0.05 - 2 asin 0.01) / 10`.
///
/// Tolerance: parry's time of impact casts each piece of an obstacle's path in a straight line
/// (README, "The judge"), so here the disc moves on the chord, which sags
/// `s = 1 - cos 0.05 = 1.25e-3` below the arc (away from the body), at the chord's speed
/// `2 sin 0.05 / 0.01`. On the chord it meets the body at `x = sqrt(0.02^2 - s^2)` from the
/// middle, at `t = (sin 0.05 - sqrt(0.02^2 - s^2)) / (200 sin 0.05)`, 3.1e-6 s after `t_c`:
/// the date is checked to 1e-5 s, and to be no earlier than `t_c` (the sag only delays it).
///
/// Large step: a disc of radius 0.1 at 100 rad/s, 0.5 rad either side. The chord sags
/// `1 - cos 0.5 = 0.122 > 0.1` below the body, so the straight cast misses it; bisection, on the
/// law itself, finds the overlap (witness `between`), at a time inside the true overlap
/// `[t_c, h - t_c]`, `t_c = (0.5 - 2 asin 0.05) / 100`.
///
/// Twins: the body moved off the orbit, to `(0, 1 + r + g)`: the gap is smallest, `g`, when
/// the disc passes under it (`phi = 0`). Small step `g = 0.01`, large step `g = 0.02`.
#[test]
fn circular_obstacle_speed_is_counted() {
    let r = orbiting(0.02, 10.0, 0.05, 1.0, true);
    let gap = 2.0 * 0.025f64.sin() - 0.02;
    close(r.distances[0][0], gap, 1e-12, "d0");
    close(r.distances[1][0], gap, 1e-12, "d1");
    close(r.swept[0][0], gap - 10.0 * 0.01 / 2.0, 1e-12, "bound");
    let t_c = (0.05 - 2.0 * 0.01f64.asin()) / 10.0;
    let s = 1.0 - 0.05f64.cos();
    let on_chord = (0.05f64.sin() - (0.02f64 * 0.02 - s * s).sqrt()) / (200.0 * 0.05f64.sin());
    assert!(on_chord - t_c < 5e-6 && on_chord > t_c);
    let c = &r.cert;
    assert_eq!(c.verdict, Verdict::Violated, "{c:#?}");
    let v = c.first_violation.as_ref().unwrap();
    assert_eq!(v.witness, Witness::TimeOfImpact);
    assert!(
        v.time >= t_c - TOI_TOL && v.time - t_c <= 1e-5,
        "{} vs {t_c}",
        v.time
    );
    close(v.time, on_chord, TOI_TOL, "the chord's own contact");

    let r = orbiting(0.1, 100.0, 0.5, 1.0, true);
    let gap = 2.0 * 0.25f64.sin() - 0.1;
    close(r.distances[0][0], gap, 1e-12, "d0 (large step)");
    close(
        r.swept[0][0],
        gap - 100.0 * 0.01 / 2.0,
        1e-12,
        "bound (large step)",
    );
    let t_c = (0.5 - 2.0 * 0.05f64.asin()) / 100.0;
    let c = &r.cert;
    assert_eq!(c.verdict, Verdict::Violated, "{c:#?}");
    let v = c.first_violation.as_ref().unwrap();
    assert_eq!((v.kind, v.witness), (ContactKind::Touch, Witness::Between));
    assert!(
        v.time > t_c && v.time < 0.01 - t_c,
        "{} outside the overlap",
        v.time
    );

    assert_certified_near_miss(
        &orbiting(0.02, 10.0, 0.05, 1.03, true),
        0.01,
        "circular near miss, small step",
    );
    assert_certified_near_miss(
        &orbiting(0.1, 100.0, 0.5, 1.12, true),
        0.02,
        "circular near miss, large step",
    );
}

/// The law's speed terms stand alone: the obstacles' samples report no twist (velocity and
/// spin zero, poses on the law) and land on the same pose a whole turn later, so the sampled
/// poses' own bound (endpoint speeds and chord, kept in case a plant strays from its law) is
/// 0. Only `|omega| r` of the circular law and `|spin| R_B` of the law can see these.
///
/// Orbit: a disc of radius 0.1 on a unit circle at `200 pi` rad/s (one turn per 10 ms step),
/// starting 0.5 rad past the still point body at (0, 1): both samples clear by
/// `2 sin 0.25 - 0.1`. It comes round to the body, overlapping it while its angle to it is under
/// `2 asin 0.05`: from `t_c = (2 pi - 0.5 - 2 asin 0.05) / (200 pi)` to
/// `(2 pi - 0.5 + 2 asin 0.05) / (200 pi)`. Parry's straight cast sees a disc that does not
/// move (the two sampled centers coincide) and finds nothing; bisection on the law finds the
/// overlap (witness `between`, at a time inside it). Without `|omega| r` the bound is `+0.39`.
///
/// Spin: the kite at `200 pi` rad/s, starting with its tip 0.5 rad past the point body at
/// (0, 0.9) (`psi = -0.5`); its leading edge reaches the point when `psi = psi_c - 2 pi`, at
/// `t_c = (2 pi - 0.5 - psi_c) / (200 pi)`. The cast turns the kite at the law's spin, so the
/// time of impact dates it. Without the law's `|spin| R_B` the bound is `+0.3819`.
#[test]
fn law_speed_terms_hold_without_sampled_twists() {
    let omega = TAU / 0.01;
    let r = orbiting(0.1, omega, -0.5, 1.0, false);
    let gap = 2.0 * 0.25f64.sin() - 0.1;
    close(r.distances[0][0], gap, 1e-12, "d0");
    close(r.distances[1][0], gap, 1e-9, "d1");
    close(r.swept[0][0], gap - omega * 0.01 / 2.0, 1e-9, "bound");
    let c = &r.cert;
    assert_eq!(c.verdict, Verdict::Violated, "{c:#?}");
    let v = c.first_violation.as_ref().unwrap();
    assert_eq!((v.kind, v.witness), (ContactKind::Touch, Witness::Between));
    let half = 2.0 * 0.05f64.asin();
    let (enter, leave) = ((TAU - 0.5 - half) / omega, (TAU - 0.5 + half) / omega);
    assert!(
        v.time > enter && v.time < leave,
        "{} outside [{enter}, {leave}]",
        v.time
    );

    let r = rotating_kite(0.9, omega, FRAC_PI_2 + 0.5, false);
    let gap = (0.9 * 0.5f64.cos() + 4.5 * 0.5f64.sin() - 1.0) / 26f64.sqrt();
    close(r.distances[0][0], gap, 1e-9, "kite d0");
    close(r.distances[1][0], gap, 1e-9, "kite d1");
    close(r.swept[0][0], gap - omega * 0.01 / 2.0, 1e-9, "kite bound");
    let psi_c = 5f64.atan() - (1.0 / 21.06f64.sqrt()).acos();
    assert_dated_touch(&r, (TAU - 0.5 - psi_c) / omega, "whole-turn kite");
}

// ---------------------------------------------------------------------------------------------
// 2. The target half of the certificate.

/// A point body that ends 1.99 from the target's center (it goes from (0, 0) to (0.01, 0),
/// the target is at (2, 0)) with radius 0.5, with nothing near it: no touch, every step proven,
/// and still `violated`, because the target was missed at `t_f`. The twin with radius 2 holds
/// it (1.99 <= 2) and is certified.
#[test]
fn missing_the_target_alone_is_violated() {
    let far = || vec![obstacle(circle(0.1), still(10.0, 10.0), 0.0, 0.0)];
    let samples = straight((0.0, 0.0), (0.01, 0.0), 0.01);
    for (radius, verdict) in [(0.5, Verdict::Violated), (2.0, Verdict::Certified)] {
        let mut w = world(None, far(), 0.01);
        w.target.center = v(2.0, 0.0);
        w.target.radius = Num(radius);
        let c = judge(&w, &samples).cert;
        assert_eq!(c.verdict, verdict, "radius {radius}: {c:#?}");
        assert!(c.completed && c.first_violation.is_none() && c.unproven_steps == 0);
        close(c.final_distance, 1.99, 1e-12, "final distance");
        let missed = c.reasons.iter().any(|s| s.contains("missed the target"));
        assert_eq!(c.reached, verdict == Verdict::Certified, "{c:#?}");
        assert_eq!(missed, !c.reached, "{:?}", c.reasons);
    }
}

/// `reach = "shape"`: the whole true shape must be in the target ball (center 0, radius 1).
/// A box body, half-extents (0.3, 0.2), ends at (0.7, 0): its reference point is inside
/// (0.7 < 1), its far corners are at `hypot(1.0, 0.2) = 1.0198 > 1` (violated; the same end
/// with `reach = "point"` is certified). Its twin ends at (0.6, 0): corners at
/// `hypot(0.9, 0.2) = 0.922 <= 1`, certified. Turned a quarter turn at (0.75, 0), the corners are
/// at `hypot(0.95, 0.3) = 0.996`: inside, certified (the same box unturned would poke out at
/// `hypot(1.05, 0.2)`).
#[test]
fn shape_reach_needs_the_whole_shape_inside() {
    let end = |x: f64, angle: f64| {
        [
            (0.0, pose(x - 0.01, 0.0, angle, (1.0, 0.0), 0.0)),
            (0.01, pose(x, 0.0, angle, (1.0, 0.0), 0.0)),
        ]
    };
    for (x, angle, mode, reached) in [
        (0.7, 0.0, ReachMode::Shape, false),
        (0.7, 0.0, ReachMode::Point, true),
        (0.6, 0.0, ReachMode::Shape, true),
        (0.75, FRAC_PI_2, ReachMode::Shape, true),
        (0.75, 0.0, ReachMode::Shape, false),
    ] {
        let mut w = world(Some(cuboid(0.3, 0.2)), vec![], 0.01);
        w.target.center = v(0.0, 0.0);
        w.target.radius = Num(1.0);
        w.target.reach = mode;
        let c = judge(&w, &end(x, angle)).cert;
        let what = format!("x {x}, angle {angle}, {mode:?}");
        assert_eq!(c.reached, reached, "{what}: {c:#?}");
        let want = if reached {
            Verdict::Certified
        } else {
            Verdict::Violated
        };
        assert_eq!(c.verdict, want, "{what}");
        close(c.final_distance, x, 1e-12, &what);
        assert_eq!(
            c.reasons.iter().any(|s| s.contains("missed the target")),
            !reached,
            "{what}: {:?}",
            c.reasons
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 3. `inconclusive`, pinned.

/// The tunnel (`tests/fixtures/judge/tunnel.toml`: a still point body, a disc of radius 0.1 at
/// 100 m/s from (-0.55, y), samples every 10 ms to 0.05) with the bullet's line shifted so that
/// it grazes the body, 1 µm clear (`y = 0.1 + 1e-6`). The first step's bound fails
/// (`(0.47 + 0.37 - 1) / 2 < 0`), parry's time of impact finds no contact (there is none), and
/// bisection cannot prove it: a piece of length `tau` is proven only if its ends average more
/// than `L tau / 2` with `L = 100`, so within the `2 sqrt(2 y g) / v = 8.9e-6` s where the gap
/// is under `2 g`, pieces must be shorter than `2 g / L = 2e-8` s: over 400 distances, more
/// than the budget of 256. So the step stays unproven and the run is `inconclusive`.
///
/// Twins: 1 mm clear (`2 sqrt(2 y g) / v = 2.8e-4` s at pieces up to `2e-5` s: a few dozen
/// distances) and the 0.15 m off the line (0.05 clear) are both proven: certified.
/// (Issue #17 says the 0.15 m near miss was inconclusive; since bisection it is certified.)
#[test]
fn unprovable_graze_is_inconclusive() {
    let tunnel = |y: f64| {
        let law = MotionLaw::Linear {
            start: v(-0.55, y),
            velocity: v(100.0, 0.0),
        };
        let w = world(None, vec![obstacle(circle(0.1), law, 0.0, 0.0)], 0.05);
        let samples: Vec<(f64, Kinematics)> = (0..=5)
            .map(|k| (k as f64 * 0.01, pose(0.0, 0.0, 0.0, (0.0, 0.0), 0.0)))
            .collect();
        judge(&w, &samples)
    };
    let r = tunnel(0.1 + 1e-6);
    let c = &r.cert;
    assert_eq!(c.verdict, Verdict::Inconclusive, "{c:#?}");
    assert_eq!(c.unproven_steps, 1);
    assert!(c.first_violation.is_none() && c.first_engine_contact.is_none());
    assert!(c.completed && c.reached);
    assert!(
        c.toi_checks >= 1,
        "the time of impact was asked, and found nothing"
    );
    assert!(r.distances.iter().flatten().all(|&d| d > 0.3));
    assert!(c.min_swept_bound <= 1e-9 && c.min_swept_time == 0.0);
    assert!(
        c.reasons
            .iter()
            .any(|s| s.contains("1 step(s) between clear samples could not be proven")),
        "{:?}",
        c.reasons
    );
    assert_certified_near_miss(&tunnel(0.1 + 1e-3), 1e-3, "1 mm graze");
    assert_certified_near_miss(&tunnel(0.15), 0.05, "0.15 m off the line");
}

// ---------------------------------------------------------------------------------------------
// 4. Collisions on the judge's own geometry, every shape pair.

/// A shape laid along x with its extreme points on the x axis: `right` is how far it reaches
/// along +x (and, by symmetry, along -x), `top` along +y (and -y); both extremes are at the
/// other coordinate 0 (a face through it, a vertex on it, or a cap's pole).
struct Laid {
    name: &'static str,
    shape: Option<ShapeSpec>,
    right: f64,
    top: f64,
}

fn bodies() -> Vec<Laid> {
    let c30 = (PI / 6.0).cos();
    vec![
        Laid {
            name: "point",
            shape: None,
            right: 0.0,
            top: 0.0,
        },
        Laid {
            name: "circle",
            shape: Some(circle(0.1)),
            right: 0.1,
            top: 0.1,
        },
        Laid {
            name: "box",
            shape: Some(cuboid(0.1, 0.08)),
            right: 0.1,
            top: 0.08,
        },
        Laid {
            name: "capsule",
            shape: Some(capsule(0.1, 0.05)),
            right: 0.15,
            top: 0.05,
        },
        Laid {
            name: "polygon",
            shape: Some(hexagon(0.12)),
            right: 0.12 * c30,
            top: 0.12,
        },
    ]
}

fn obstacles() -> Vec<Laid> {
    let c30 = (PI / 6.0).cos();
    vec![
        Laid {
            name: "circle",
            shape: Some(circle(0.2)),
            right: 0.2,
            top: 0.2,
        },
        Laid {
            name: "box",
            shape: Some(cuboid(0.2, 0.15)),
            right: 0.2,
            top: 0.15,
        },
        Laid {
            name: "capsule",
            shape: Some(capsule(0.15, 0.1)),
            right: 0.25,
            top: 0.1,
        },
        Laid {
            name: "polygon",
            shape: Some(hexagon(0.25)),
            right: 0.25 * c30,
            top: 0.25,
        },
    ]
}

/// Every body against every obstacle (still, at the origin), the body moving along y = `y`
/// from `x0` to `x1` in one 10 ms step.
fn each_pair(mut check: impl FnMut(&str, &Laid, &Laid, &dyn Fn(f64, f64, f64) -> Run)) {
    for b in bodies() {
        for o in obstacles() {
            let what = format!("{} body, {} obstacle", b.name, o.name);
            let w = world(
                b.shape.clone(),
                vec![obstacle(
                    o.shape.clone().unwrap(),
                    still(0.0, 0.0),
                    0.0,
                    0.0,
                )],
                0.01,
            );
            let run = |x0: f64, x1: f64, y: f64| judge(&w, &straight((x0, y), (x1, y), 0.01));
            check(&what, &b, &o, &run);
        }
    }
}

/// A true touch at a sample. The body approaches face on along the x axis, from 0.05 clear to
/// 0.01 deep in 10 ms (6 m/s): the extreme points of both shapes are on the x axis, so the
/// sampled gap is the x gap, `-0.01` at the second sample (for a shallow overlap between blunt
/// shapes, the x axis is the shortest way out). Verdict violated, witness `sample` at 0.01,
/// depth 0.01, and the first contact dated by the time of impact inside the step:
/// `t_c = 0.05 / 6`. Every pair here is analytic (face, vertex or pole on the x axis against a
/// face or pole), and the depth is checked to 1e-9 for all twenty: parry's answer for these
/// (projection, SAT on the polygons' and boxes' faces, segment closest points for capsules)
/// is the x overlap to rounding (4e-16 at worst when this test was written).
#[test]
fn every_shape_pair_touches_at_a_sample() {
    each_pair(|what, b, o, run| {
        let x = -(b.right + o.right);
        let r = run(x - 0.05, x + 0.01, 0.0);
        close(r.distances[0][0], 0.05, 1e-9, &format!("{what}: d0"));
        let tol = 1e-9;
        close(r.distances[1][0], -0.01, tol, &format!("{what}: d1"));
        let c = &r.cert;
        assert_eq!(c.verdict, Verdict::Violated, "{what}: {c:#?}");
        let v = c.first_violation.as_ref().expect("a touch");
        assert_eq!(
            (v.kind, v.witness),
            (ContactKind::Touch, Witness::Sample),
            "{what}"
        );
        assert_eq!(v.witness_time, 0.01, "{what}");
        close(v.depth, 0.01, tol, &format!("{what}: depth"));
        close(v.gap, -0.01, tol, &format!("{what}: gap"));
        close(
            v.time,
            0.05 / 6.0,
            TOI_TOL,
            &format!("{what}: first contact"),
        );
    });
}

/// A touch strictly between two clear samples: the body goes right through the obstacle in
/// one 10 ms step, from 0.05 clear on its left to 0.05 clear on its right (a displacement of
/// `D = 2 (right_B + right_O) + 0.1`, at `100 D` m/s). The bound `(0.1 - D) / 2` fails, the time
/// of impact dates the contact at `t_c = 0.05 / (100 D)`, and bisection confirms the overlap
/// (the midpoint of the step has the centers together).
///
/// Twin: the same pass `top_B + top_O + 0.02` higher; the shapes' extreme points meet over the
/// obstacle's center 0.02 apart, the smallest gap of the pass: certified.
#[test]
fn every_shape_pair_touches_between_samples() {
    each_pair(|what, b, o, run| {
        let x = b.right + o.right + 0.05;
        let r = run(-x, x, 0.0);
        close(r.distances[0][0], 0.05, 1e-9, &format!("{what}: d0"));
        close(r.distances[1][0], 0.05, 1e-9, &format!("{what}: d1"));
        let d = 2.0 * x;
        close(
            r.swept[0][0],
            (0.1 - d) / 2.0,
            1e-9,
            &format!("{what}: bound"),
        );
        assert_dated_touch(&r, 0.05 / (100.0 * d), what);

        let r = run(-x, x, b.top + o.top + 0.02);
        assert_certified_near_miss(&r, 0.02, &format!("{what}: near miss"));
    });
}

/// The obstacle's speed bound is the larger of its law's (`max speed + |spin| R`) and its
/// samples' own. A disc-shaped obstacle of reach 2 spinning at 3 rad/s through one whole turn
/// in `[1, 1 + 2 pi / 3]`, with samples that report no spin: the chord's turn is 0 (the angle
/// is back where it was), so only the law's `3 * 2 = 6` bounds it. Samples that stray from a
/// still law, 1 m in the half second `[1, 1.5]`: the samples' chord, 2 m/s, bounds it.
#[test]
fn obstacle_speed_is_the_law_or_the_samples_whichever_is_larger() {
    use vcz::certify::obstacle_speed_bound;
    let spun = obstacle(circle(2.0), still(0.0, 0.0), 0.0, 3.0);
    let (t0, t1) = (1.0, 1.0 + TAU / 3.0);
    let (a, b) = (
        pose(0.0, 0.0, 0.5, (0.0, 0.0), 0.0),
        pose(0.0, 0.0, 0.5, (0.0, 0.0), 0.0),
    );
    close(
        obstacle_speed_bound(&spun, &a, &b, (t0, t1), 2.0),
        6.0,
        1e-12,
        "law's spin",
    );
    let fixed = obstacle(circle(0.1), still(0.0, 0.0), 0.0, 0.0);
    let (a, b) = (
        pose(0.0, 0.0, 0.0, (0.0, 0.0), 0.0),
        pose(1.0, 0.0, 0.0, (0.0, 0.0), 0.0),
    );
    close(
        obstacle_speed_bound(&fixed, &a, &b, (1.0, 1.5), 0.1),
        2.0,
        1e-12,
        "samples' chord",
    );
}
