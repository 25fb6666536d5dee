//! Steps late in a run: every part of both judges works on the step's own clock (`t - t0`
//! over `h = t1 - t0`), so a step at t = 5 is judged as the same step at t = 0 would be, its
//! times moved by 5 (issue #17's mutation runs found these parts pinned only at t0 = 0).

use nalgebra::Vector2;
use vcz::certify::pairs::{BodyGeometry, PairJudge};
use vcz::certify::{ContactKind, Verdict, Witness};
use vcz::world::Kinematics;
use vcz::world::shape::ShapeSpec;
use vcz::world::values::Num;

use crate::support::script::*;

/// A point body from (0, 0) to (2, 0) over `[5, 6]` goes through a still disc of radius 0.5
/// at (1, 0); both samples are 0.5 clear. Time of impact dates the entry at x = 0.5:
/// t = 5.25.
#[test]
fn a_late_touch_between_samples_is_dated_on_the_runs_clock() {
    let w = world(
        None,
        vec![obstacle(circle(0.5), still(1.0, 0.0), 0.0, 0.0)],
        6.0,
    );
    let samples = [
        (5.0, pose(0.0, 0.0, 0.0, (2.0, 0.0), 0.0)),
        (6.0, pose(2.0, 0.0, 0.0, (2.0, 0.0), 0.0)),
    ];
    let r = judge(&w, &samples);
    assert_eq!(r.cert.verdict, Verdict::Violated);
    let v = r.cert.first_violation.as_ref().expect("a touch");
    assert_eq!(
        (v.kind, v.witness),
        (ContactKind::Touch, Witness::TimeOfImpact)
    );
    close(v.time, 5.25, 1e-9, "entry");
}

fn disc(r: f64) -> BodyGeometry {
    BodyGeometry {
        shape: Some(ShapeSpec::Circle { radius: Num(r) }),
        reach: r,
    }
}

fn at(x: f64, y: f64, vx: f64) -> Kinematics {
    Kinematics {
        position: Vector2::new(x, y),
        velocity: Vector2::new(vx, 0.0),
        ..Kinematics::rest()
    }
}

/// `judge_pairs.rs`'s pass-through (discs of radius 0.1 on lines 0.15 apart, closing at 20
/// m/s from x = -+1, through each other inside one 0.25 s step) moved to `[5, 5.25]`: first
/// contact at `5 + (2 - sqrt(0.0175)) / 20`, and its 1 mm near-miss twin (lines 0.201 apart)
/// is certified by bisection on the same late step.
#[test]
fn a_late_pass_through_of_two_bodies_is_caught_and_its_twin_certified() {
    let run = |dy: f64| {
        let mut j = PairJudge::new(&[disc(0.1), disc(0.1)]).expect("judge");
        j.observe(5.0, &[at(-1.0, 0.0, 10.0), at(1.0, dy, -10.0)], &[]);
        j.observe(5.25, &[at(1.5, 0.0, 10.0), at(-1.5, dy, -10.0)], &[]);
        j.certificate()
    };
    let c = run(0.15);
    assert_eq!(c.verdict, Verdict::Violated, "{c:#?}");
    let v = c.first_violation.expect("a touch");
    close(
        v.time,
        5.0 + (2.0 - 0.0175f64.sqrt()) / 20.0,
        1e-9,
        "first contact",
    );
    let c = run(0.201);
    assert_eq!(c.verdict, Verdict::Certified, "{c:#?}");
    assert!(
        c.min_swept_bound > 0.0 && c.min_swept_bound <= 1e-3 + 1e-12,
        "{c:#?}"
    );
}
