//! What the certificate records when several things tie or arrive out of order (issue #17's
//! mutation runs): the first of equal minima, the lower-numbered of obstacles met at the same
//! instant, and the earliest contact even when a later obstacle in world order dates it.
//! Scripted samples fed straight to the judge, as in `judge_terms.rs`.

use std::f64::consts::TAU;
use vcz::certify::{ContactKind, Judge, Verdict, Witness};
use vcz::world::motion::MotionLaw;
use vcz::world::values::Num;

use crate::support::oracle;
use crate::support::script::*;

/// A point body resting at the origin for three samples, 1 m from two still discs of radius
/// 0.5 at (1.5, 0) and (-1.5, 0): every sample and every step ties. The certificate names the
/// first of the tied minima: time 0 and obstacle 0 for the sampled clearance, the first step
/// (starting at 0) and obstacle 0 for the swept bound.
#[test]
fn tied_minima_keep_the_first_sample_and_the_first_obstacle() {
    let discs = vec![
        obstacle(circle(0.5), still(1.5, 0.0), 0.0, 0.0),
        obstacle(circle(0.5), still(-1.5, 0.0), 0.0, 0.0),
    ];
    let w = world(None, discs, 0.2);
    let rest = pose(0.0, 0.0, 0.0, (0.0, 0.0), 0.0);
    let r = judge(&w, &[(0.0, rest), (0.1, rest), (0.2, rest)]);
    let c = &r.cert;
    assert_eq!(c.verdict, Verdict::Certified, "{c:#?}");
    assert!(
        c.reasons.is_empty(),
        "a certified run has nothing to explain: {c:#?}"
    );
    close(c.min_clearance, 1.0, 1e-12, "clearance");
    assert_eq!(
        (c.min_clearance_time, c.min_clearance_obstacle),
        (0.0, Some(0))
    );
    // Both steps' bounds are (1 + 1 - 0) / 2 = 1 for both discs.
    close(c.min_swept_bound, 1.0, 1e-12, "swept bound");
    assert_eq!((c.min_swept_time, c.min_swept_obstacle), (0.0, Some(0)));
}

/// The body steps from (0, 0) onto the point (1, 0), where two discs of radius 0.5 at
/// (1, +-0.25) overlap it by 0.25 each: both are entered in the same step, at the same instant
/// (the path meets each circle where `(x - 1)^2 + 0.0625 = 0.25`, `x = 1 - sqrt(0.1875)`). The
/// first violation is the first obstacle in world order.
#[test]
fn touches_at_the_same_instant_name_the_first_obstacle() {
    let discs = vec![
        obstacle(circle(0.5), still(1.0, 0.25), 0.0, 0.0),
        obstacle(circle(0.5), still(1.0, -0.25), 0.0, 0.0),
    ];
    let w = world(None, discs, 1.0);
    let r = judge(&w, &straight((0.0, 0.0), (1.0, 0.0), 1.0));
    let v = r.cert.first_violation.as_ref().expect("a touch");
    assert_eq!(r.cert.verdict, Verdict::Violated);
    assert_eq!(
        (v.kind, v.witness, v.obstacle),
        (ContactKind::Touch, Witness::Sample, 0)
    );
    close(v.time, 1.0 - 0.1875f64.sqrt(), 1e-9, "entry time");
    close(v.depth, 0.25, 1e-12, "depth");
}

/// The body steps from (0, 0) to (1, 0) at 1 m/s and ends inside both discs: obstacle 0 (radius
/// 0.1 at (1.05, 0)) is entered at t = 0.95, obstacle 1 (radius 0.8 at (1, 0)) already at
/// t = 0.2. The judge meets them in world order, but the first violation is the earlier one:
/// obstacle 1 at 0.2.
#[test]
fn the_earliest_touch_wins_over_world_order() {
    let discs = vec![
        obstacle(circle(0.1), still(1.05, 0.0), 0.0, 0.0),
        obstacle(circle(0.8), still(1.0, 0.0), 0.0, 0.0),
    ];
    let w = world(None, discs, 1.0);
    let r = judge(&w, &straight((0.0, 0.0), (1.0, 0.0), 1.0));
    let v = r.cert.first_violation.as_ref().expect("a touch");
    assert_eq!(v.obstacle, 1, "{v:#?}");
    close(v.time, 0.2, 1e-9, "entry time of the large disc");
    close(v.depth, 0.8, 1e-12, "depth at the sample");
    assert_eq!(v.witness_time, 1.0);
    assert_eq!(r.cert.toi_checks, 2, "one time of impact per disc entered");
}

/// A near miss between clear samples: a point body from (0, 0) to (2, 0) in 1 s passes 0.1 m
/// from a disc of radius 0.5 at (1, 0.6). The whole step's bound,
/// `(2 (sqrt(1.36) - 0.5) - 2) / 2 < 0`, fails, so the step gets exactly one time of impact
/// (it finds nothing) and bisection proves it.
#[test]
fn a_near_miss_costs_one_time_of_impact() {
    let w = world(
        None,
        vec![obstacle(circle(0.5), still(1.0, 0.6), 0.0, 0.0)],
        1.0,
    );
    let r = judge(&w, &straight((0.0, 0.0), (2.0, 0.0), 1.0));
    assert_eq!(r.cert.verdict, Verdict::Certified, "{:#?}", r.cert);
    assert_eq!((r.cert.toi_checks, r.cert.unproven_steps), (1, 0));
}

/// Time of impact follows the obstacle's chord between samples; bisection follows its law. A
/// disc of radius 0.1 runs once round the circle of radius 0.5 about (0.5, 0) in the step
/// `[0, 1]`, from (1, 0) back to (1, 0), so its chord stands still at (1, 0). The body, from
/// (-2, 0) to (2, 0) at 4 m/s, crosses that still chord at t = 0.725 (x = 0.9), but on its
/// true path the disc is at (0, 0) at t = 0.5, where the body is too, and at t = 0.725 it is
/// 0.7 m away. So the chord's date is late: bisection's first cut finds the overlap at 0.5,
/// and the judge reports that (`between`), not the later time of impact.
#[test]
fn a_time_of_impact_later_than_the_overlap_is_not_the_date() {
    let orbit = MotionLaw::Circular {
        center: oracle::v(0.5, 0.0),
        radius: Num(0.5),
        angular_speed: Num(TAU),
        phase: Num(0.0),
    };
    let w = world(None, vec![obstacle(circle(0.1), orbit, 0.0, 0.0)], 1.0);
    let r = judge(&w, &straight((-2.0, 0.0), (2.0, 0.0), 1.0));
    assert!(
        r.distances.iter().flatten().all(|&d| d > 0.0),
        "{:?}",
        r.distances
    );
    let v = r.cert.first_violation.as_ref().expect("a touch");
    assert_eq!(
        (v.kind, v.witness),
        (ContactKind::Touch, Witness::Between),
        "{v:#?}"
    );
    assert_eq!(v.time, 0.5);
}

/// A step is judged on its own length, not on the clock: the body-speed case of
/// `judge_terms.rs` (a point body from (0, 0) to (0.04, 0) at a reported 4 m/s, a still disc of
/// radius 0.1 at (5, 0)) moved to `[5, 5.01]` has the same swept bound,
/// `(4.9 + 4.86 - 4 * 0.01) / 2 = 4.86`.
#[test]
fn a_late_step_is_bounded_by_its_own_length() {
    let w = world(
        None,
        vec![obstacle(circle(0.1), still(5.0, 0.0), 0.0, 0.0)],
        5.01,
    );
    let samples = [
        (5.0, pose(0.0, 0.0, 0.0, (4.0, 0.0), 0.0)),
        (5.01, pose(0.04, 0.0, 0.0, (4.0, 0.0), 0.0)),
    ];
    let r = judge(&w, &samples);
    close(r.swept[0][0], 4.86, 1e-9, "swept bound of the late step");
    assert_eq!(r.cert.min_swept_time, 5.0);
    assert_eq!(
        r.cert.toi_checks, 0,
        "a comfortable bound needs no time of impact"
    );
}

/// Exact zeros at samples. The body passes through a disc of radius 0.5 at (1.5, 0) on its way
/// from (0, 0) to (2, 0) and stops on the far edge, `d_1 = 2 - 1.5 - 0.5 = 0` exactly: a touch
/// at the sample (witness `sample`, seen at t = 1), dated to the entry at `x = 1`, t = 0.5.
/// Then a body that starts exactly on a disc's edge (`d_0 = 0`) and leaves: the touch is the
/// first sample itself, and the step that starts in contact is not re-checked by time of
/// impact (only steps that start clear are).
#[test]
fn a_sample_exactly_on_the_edge_is_a_touch_at_that_sample() {
    let w = world(
        None,
        vec![obstacle(circle(0.5), still(1.5, 0.0), 0.0, 0.0)],
        1.0,
    );
    let r = judge(&w, &straight((0.0, 0.0), (2.0, 0.0), 1.0));
    assert_eq!(r.distances[1][0], 0.0);
    let v = r.cert.first_violation.as_ref().expect("a touch");
    assert_eq!(
        (v.kind, v.witness),
        (ContactKind::Touch, Witness::Sample),
        "{v:#?}"
    );
    assert_eq!((v.witness_time, v.gap, v.depth), (1.0, 0.0, 0.0));
    // A depth of zero is +0: summaries print `0.0`, not `-0.0`.
    assert!(
        v.depth.is_sign_positive() && v.gap.is_sign_positive(),
        "{v:?}"
    );
    close(v.time, 0.5, 1e-9, "entry");

    let w = world(
        None,
        vec![obstacle(circle(0.5), still(0.5, 0.0), 0.0, 0.0)],
        1.0,
    );
    let r = judge(&w, &straight((0.0, 0.0), (-1.0, 0.0), 1.0));
    assert_eq!(r.distances[0][0], 0.0);
    let v = r.cert.first_violation.as_ref().expect("a touch");
    assert_eq!(
        (v.witness, v.time, v.witness_time),
        (Witness::Sample, 0.0, 0.0)
    );
    assert_eq!(r.cert.toi_checks, 0, "{:#?}", r.cert);
}

/// The engine's contact flags are counted per sample and obstacle, true touch or not, and an
/// engine-only contact at a positive gap is kept apart from the touches: a point body resting
/// 1 m from two discs, the engine reporting obstacle 0 at all three samples and obstacle 1 at
/// the last only.
#[test]
fn engine_contacts_are_counted_per_sample_and_obstacle() {
    let discs = vec![
        obstacle(circle(0.5), still(1.5, 0.0), 0.0, 0.0),
        obstacle(circle(0.5), still(-1.5, 0.0), 0.0, 0.0),
    ];
    let w = world(None, discs, 0.2);
    let mut judge = Judge::new(&w).expect("judge");
    let rest = pose(0.0, 0.0, 0.0, (0.0, 0.0), 0.0);
    let obs: Vec<_> = w.obstacles.iter().map(|o| o.kinematics(0.0)).collect();
    for (t, flags) in [
        (0.0, [true, false]),
        (0.1, [true, false]),
        (0.2, [true, true]),
    ] {
        judge.observe(t, &rest, &obs, &flags);
    }
    let c = judge.finish();
    assert_eq!(c.engine_contacts, 4);
    assert!(c.first_violation.is_none());
    let e = c
        .first_engine_contact
        .as_ref()
        .expect("an engine-only contact");
    assert_eq!(
        (e.kind, e.witness, e.obstacle),
        (ContactKind::EngineOnly, Witness::Engine, 0)
    );
    assert_eq!((e.time, e.depth), (0.0, 0.0));
    close(e.gap, 1.0, 1e-12, "gap");
}

/// Bisection follows the obstacle's law between samples, so it only proves a step whose
/// sampled obstacle poses are the law's, to `1e-9 (1 + |b|)` in position and `1e-9` in angle.
/// The near miss of `a_near_miss_costs_one_time_of_impact` (bisection proves it), with the
/// disc's samples moved off its law: 5 cm in position, or 0.1 rad in angle (a disc, so only
/// the bookkeeping sees it), the step stays unproven. Moved by 1e-12 with the law at the
/// origin, where the tolerance is 1e-9 itself, the samples are the law's and it is proven.
#[test]
fn bisection_proves_only_steps_whose_samples_are_on_the_law() {
    let run_at =
        |centre: (f64, f64), path: [(f64, f64); 2], shift: (f64, f64, f64), end_only: bool| {
            let w = world(
                None,
                vec![obstacle(circle(0.5), still(centre.0, centre.1), 0.0, 0.0)],
                1.0,
            );
            let mut judge = Judge::new(&w).expect("judge");
            for (t, body) in straight(path[0], path[1], 1.0) {
                let mut k = w.obstacles[0].kinematics(t);
                if t == 1.0 || !end_only {
                    k.position.x += shift.0;
                    k.position.y += shift.1;
                    k.angle += shift.2;
                }
                judge.observe(t, &body, &[k], &[false]);
            }
            judge.finish()
        };
    let run = |centre, path, shift| run_at(centre, path, shift, false);
    let near = [(0.0, 0.0), (2.0, 0.0)];
    let c = run((1.0, 0.6), near, (0.0, 0.0, 0.0));
    assert_eq!(
        (c.verdict, c.unproven_steps),
        (Verdict::Certified, 0),
        "{c:#?}"
    );
    for shift in [(0.0, 0.05, 0.0), (0.0, 0.0, 0.1)] {
        let c = run((1.0, 0.6), near, shift);
        assert_eq!(
            (c.verdict, c.unproven_steps),
            (Verdict::Inconclusive, 1),
            "{shift:?}"
        );
    }
    // One end off the law is enough.
    let c = run_at((1.0, 0.6), near, (0.0, 0.0, 0.1), true);
    assert_eq!(
        (c.verdict, c.unproven_steps),
        (Verdict::Inconclusive, 1),
        "one end off"
    );
    let c = run((0.0, 0.0), [(-1.0, 0.6), (1.0, 0.6)], (1e-12, 0.0, 0.0));
    assert_eq!(
        (c.verdict, c.unproven_steps),
        (Verdict::Certified, 0),
        "{c:#?}"
    );
}

/// The reasons say how a touch was seen. A body that passes into a disc and stops on its far
/// edge (`d_1 = 0` exactly) touched at the sample, dated to its entry by time of impact; a
/// body that starts on a disc's edge touched at the first sample itself. One that starts on
/// the edge and goes in is dated at that first sample too: the step did not start clear, so
/// it is not re-checked by time of impact.
#[test]
fn the_reasons_say_how_a_touch_was_seen() {
    let said = |c: &vcz::certify::Certificate, words: &str| {
        assert!(
            c.reasons.iter().any(|r| r.contains(words)),
            "{words}: {:?}",
            c.reasons
        );
    };
    let w = world(
        None,
        vec![obstacle(circle(0.5), still(1.5, 0.0), 0.0, 0.0)],
        1.0,
    );
    let r = judge(&w, &straight((0.0, 0.0), (2.0, 0.0), 1.0));
    said(
        &r.cert,
        "first contact by parry time of impact; the sample after it overlaps",
    );
    let w = world(
        None,
        vec![obstacle(circle(0.5), still(0.5, 0.0), 0.0, 0.0)],
        1.0,
    );
    let r = judge(&w, &straight((0.0, 0.0), (-1.0, 0.0), 1.0));
    said(&r.cert, "at t = 0.0000 at a sample");
    let r = judge(&w, &straight((0.0, 0.0), (0.5, 0.0), 1.0));
    assert!(r.distances[1][0] < 0.0);
    assert_eq!(r.cert.toi_checks, 0, "{:#?}", r.cert);
    said(&r.cert, "at t = 0.0000 at a sample");
}

/// Far from the origin the on-law tolerance grows with the distance, `1e-9 (1 + |b|)`: the
/// near miss of `bisection_proves_only_steps_whose_samples_are_on_the_law` 991 m out (inside
/// the scripted target of radius 1000), its
/// samples 1e-8 m off the law (within 9.9e-7), is proven.
#[test]
fn far_out_the_law_tolerance_grows_with_the_distance() {
    let w = world(
        None,
        vec![obstacle(circle(0.5), still(991.0, 0.6), 0.0, 0.0)],
        1.0,
    );
    let mut judge = Judge::new(&w).expect("judge");
    for (t, body) in straight((990.0, 0.0), (992.0, 0.0), 1.0) {
        let mut k = w.obstacles[0].kinematics(t);
        k.position.x += 1e-8;
        judge.observe(t, &body, &[k], &[false]);
    }
    let c = judge.finish();
    assert_eq!(
        (c.verdict, c.unproven_steps),
        (Verdict::Certified, 0),
        "{c:#?}"
    );
}

/// A step that starts clear and ends in overlap is dated on the obstacle's sampled ends,
/// which the judge trusts over its law where they differ: a still point body, a disc of
/// radius 0.5 on a still law at (3, 0) whose sample at t = 1 says (0.25, 0). Along the
/// sampled chord (2.75 m/s) the disc's edge reaches the body at `t = 2.5 / 2.75`.
#[test]
fn an_entry_is_dated_on_the_sampled_ends() {
    close(
        entry_from_samples(3.0, 0.25),
        2.5 / 2.75,
        1e-9,
        "entry on the sampled chord",
    );
}

/// When a still point body at the origin first touched a disc of radius 0.5 on a still law at
/// (3, 0), sampled at `x0` at t = 0 and at `x1` (overlapping the body) at t = 1.
fn entry_from_samples(x0: f64, x1: f64) -> f64 {
    let w = world(
        None,
        vec![obstacle(circle(0.5), still(3.0, 0.0), 0.0, 0.0)],
        1.0,
    );
    let mut judge = Judge::new(&w).expect("judge");
    let rest = pose(0.0, 0.0, 0.0, (0.0, 0.0), 0.0);
    for (t, x) in [(0.0, x0), (1.0, x1)] {
        judge.observe(t, &rest, &[pose(x, 0.0, 0.0, (0.0, 0.0), 0.0)], &[false]);
    }
    let c = judge.finish();
    c.first_violation.as_ref().expect("a touch").time
}

/// A judge that saw no sample proves nothing and knows no final position: the run stopped at
/// t = 0, before `t_f`, and the final distance is unknown (NaN), not the origin's.
#[test]
fn a_judge_that_saw_nothing_knows_nothing() {
    let w = world(
        None,
        vec![obstacle(circle(0.5), still(3.0, 0.0), 0.0, 0.0)],
        1.0,
    );
    let c = Judge::new(&w).expect("judge").finish();
    assert_eq!(
        (c.verdict, c.completed, c.reached),
        (Verdict::Inconclusive, false, false)
    );
    assert!(c.final_distance.is_nan(), "{c:#?}");
    assert!(
        c.reasons
            .iter()
            .any(|r| r.contains("the run stopped at t = 0.0000")),
        "{c:#?}"
    );
}

/// The same with the start off the law: the sample at t = 0 says (4, 0), so the sampled
/// chord runs from (4, 0) to (0.25, 0) at 3.75 m/s and the entry is at `t = 3.5 / 3.75`.
#[test]
fn an_entry_is_dated_from_the_sampled_start() {
    close(
        entry_from_samples(4.0, 0.25),
        3.5 / 3.75,
        1e-9,
        "entry on the sampled chord",
    );
}
