//! Fast-turning obstacles (issue #24, item 1). An arm about 1 m long turning about its end at
//! 18 degrees per step or more (75 rad/s at 240 Hz), up to a whole turn per step, sweeps through
//! a still disc between two clear samples. The judge must call the step `violated` at a time
//! whose exact distance on the obstacle's law is `<= 0`, not `inconclusive`; the same arm
//! passing 5 cm beyond the disc, and a slow turn, stay certified.
//!
//! The obstacle poses are fed as the engine reports them: rapier keeps a rotation as a unit
//! complex number, so the angle it gives back is wrapped to `(-pi, pi]`, while the law's angle
//! `angle + spin t` grows without end. (Old code compared the two unwrapped, found the sample
//! "off the law", and gave up on the step without bisecting it.)

use parry2d_f64::math::{Pose, Vector};
use vcz::certify::{Judge, Verdict, signed_distance};
use vcz::sim::{self, ControllerKind, RunOptions};
use vcz::world::motion::MotionLaw;
use vcz::world::shape::{CompoundPart, ShapeSpec};
use vcz::world::values::Num;
use vcz::world::{Kinematics, Obstacle, World};

use crate::support::oracle::v;
use crate::support::script::*;

/// The physics step (240 Hz).
const H: f64 = 1.0 / 240.0;
/// The disc body's radius, and its distance from the arm's pivot.
const DISC: f64 = 0.04;
const RHO: f64 = 0.7;
/// The arm's half-width: a crossing is `DISC + HALF_WIDTH = 7 cm` deep.
const HALF_WIDTH: f64 = 0.03;
/// The step judged starts here, late enough that the law's angle is far past `pi`.
const T0: f64 = 1.0;

/// The angle rapier gives back for a body posed at `a`: the argument of `(cos a, sin a)`.
fn engine_angle(a: f64) -> f64 {
    Pose::new(Vector::ZERO, a).rotation.angle()
}

/// An arm 1 m long from the pivot at the origin, turning at `spin` and at `angle` at `t = 0`:
/// a box bar and a capsule ride a circle of radius 0.5 about the pivot (their centres), a
/// compound of a box and a capsule turns about its own reference point, the pivot.
fn arm(kind: &str, angle: f64, spin: f64) -> Obstacle {
    let circle = MotionLaw::Circular {
        center: v(0.0, 0.0),
        radius: Num(0.5),
        angular_speed: Num(spin),
        phase: Num(angle),
    };
    let (shape, motion) = match kind {
        "box" => (cuboid(0.5, HALF_WIDTH), circle),
        "capsule" => (capsule(0.5 - HALF_WIDTH, HALF_WIDTH), circle),
        _ => (
            ShapeSpec::Compound {
                parts: vec![
                    CompoundPart {
                        shape: cuboid(0.3, HALF_WIDTH),
                        offset: v(0.3, 0.0),
                        angle: Num(0.0),
                    },
                    CompoundPart {
                        shape: capsule(0.17, HALF_WIDTH),
                        offset: v(0.8, 0.0),
                        angle: Num(0.0),
                    },
                ],
            },
            still(0.0, 0.0),
        ),
    };
    obstacle(shape, motion, angle, spin)
}

/// One step `[T0, T0 + H]` of the arm turning `turn` radians, judged with the still disc at
/// distance `rho` from the pivot, midway (in angle) between the arm's two sampled directions.
/// Returns the judge's certificate, the world and the disc's pose.
fn one_step(kind: &str, turn: f64, rho: f64) -> (vcz::certify::Certificate, World, Kinematics) {
    let spin = turn / H;
    // The arm points along 0.3 rad at T0 (its law's angle two turns on), the disc sits half a
    // step's turn further on.
    let angle0 = 0.3 + 2.0 * std::f64::consts::TAU - spin * T0;
    let o = arm(kind, angle0, spin);
    let phi = 0.3 + turn / 2.0;
    let disc = pose(rho * phi.cos(), rho * phi.sin(), 0.0, (0.0, 0.0), 0.0);
    let w = world(Some(circle(DISC)), vec![o.clone()], T0 + H);
    let mut judge = Judge::new(&w).expect("judge");
    for t in [T0, T0 + H] {
        let mut k = o.kinematics(t);
        k.angle = engine_angle(k.angle);
        judge.observe(t, &disc, &[k], &[false]);
    }
    (judge.finish(), w, disc)
}

/// Turns per step from 18 degrees to a whole turn.
fn turns() -> Vec<f64> {
    [18.0, 30.0, 45.0, 90.0, 135.0, 180.0, 270.0, 330.0, 360.0]
        .iter()
        .map(|d: &f64| d.to_radians())
        .collect()
}

const KINDS: [&str; 3] = ["box", "capsule", "compound"];

/// Both samples are clear, the arm crosses the disc's centre between them (7 cm deep), and the
/// judge calls it `violated` between the samples at a time whose exact distance on the law is
/// `<= 0`, inside the step.
#[test]
fn a_fast_arm_through_a_still_disc_is_violated() {
    for kind in KINDS {
        for turn in turns() {
            let what = format!("{kind} at {:.0} deg/step", turn.to_degrees());
            let (c, w, disc) = one_step(kind, turn, RHO);
            assert!(
                c.min_clearance > 0.0,
                "{what}: the samples are clear ({})",
                c.min_clearance
            );
            assert_eq!(c.verdict, Verdict::Violated, "{what}: {:?}", c.reasons);
            let v = c.first_violation.as_ref().expect("a touch");
            assert!(v.time > T0 && v.time < T0 + H, "{what}: at {}", v.time);
            let body = w.body_shape().unwrap().to_parry().unwrap();
            let shape = w.obstacles[0].shape.to_parry().unwrap();
            let law = w.obstacles[0].kinematics(v.time);
            let d = signed_distance(body.as_ref(), &disc, shape.as_ref(), &law);
            assert!(d <= 0.0, "{what}: exact distance {d} at {}", v.time);
            assert_eq!(c.unproven_steps, 0, "{what}");
        }
    }
}

/// The twin: the same arms and turns with the disc 5 cm beyond the arm's tip (at 1.09 m) are
/// proven clear by bisection on the law. (Old code: `inconclusive`, the step not bisected.)
#[test]
fn a_fast_arm_passing_beyond_the_disc_is_certified() {
    for kind in KINDS {
        for turn in turns() {
            let what = format!("{kind} at {:.0} deg/step", turn.to_degrees());
            let (c, ..) = one_step(kind, turn, 1.0 + DISC + 0.05);
            assert_eq!(c.verdict, Verdict::Certified, "{what}: {:?}", c.reasons);
            assert!(c.min_swept_bound > 0.0 && c.min_swept_bound <= 0.05 + 1e-9);
        }
    }
}

/// A slow turn (a quarter degree per step, 1.05 rad/s) over 400 steps whose engine angles wrap
/// past `pi`, with the disc inside the arm's sweep but ahead of where the arm gets, is certified
/// at every step; turned fast enough to reach the disc, the same run is violated.
#[test]
fn a_slow_turn_stays_certified_and_its_fast_twin_is_not() {
    let run = |turn: f64| {
        let spin = turn / H;
        let o = arm("compound", 3.0, spin);
        // The arm sweeps from 3.0 rad to 3.0 + 400 turn; the disc is at 3.0 + 2 rad.
        let phi = 5.0f64;
        let disc = pose(RHO * phi.cos(), RHO * phi.sin(), 0.0, (0.0, 0.0), 0.0);
        let w = world(Some(circle(DISC)), vec![o.clone()], 400.0 * H);
        let mut judge = Judge::new(&w).expect("judge");
        for k in 0..=400 {
            let t = k as f64 * H;
            let mut ko = o.kinematics(t);
            ko.angle = engine_angle(ko.angle);
            judge.observe(t, &disc, &[ko], &[false]);
        }
        judge.finish()
    };
    let slow = run(0.25f64.to_radians());
    assert_eq!(slow.verdict, Verdict::Certified, "{:?}", slow.reasons);
    assert!(slow.min_clearance > 0.05);
    let fast = run(18f64.to_radians());
    assert_eq!(fast.verdict, Verdict::Violated, "{:?}", fast.reasons);
}

/// The same through the engine: a rapier disc resting at its target while a kinematic compound
/// arm turns at 75 rad/s (18 degrees a step) about a pivot 0.7 m away. The disc sits midway (in
/// angle) between the arm's directions at samples 12 and 13, after the engine's angle has
/// wrapped: both samples are clear, and the run is `violated` inside that step.
#[test]
fn an_engine_run_with_a_fast_arm_is_violated() {
    let (turn, k) = (75.0 * H, 12.0);
    let phi = turn * (k + 0.5);
    let text = format!(
        r#"
name = "fast_arm"
horizon = 0.1
[plant]
kind = "rigid"
start = [{x}, {y}]
shape = {{ type = "circle", radius = {DISC} }}
mass = 1.0
actuator = {{ gain = [[1.0, 0.0], [0.0, 1.0]] }}
[[obstacles]]
name = "arm"
shape = {{ type = "compound", parts = [
  {{ shape = {{ type = "box", half_extents = [0.3, {HALF_WIDTH}] }}, offset = [0.3, 0.0] }},
  {{ shape = {{ type = "capsule", half_length = 0.17, radius = {HALF_WIDTH} }}, offset = [0.8, 0.0] }},
] }}
motion = {{ type = "static", position = [0.0, 0.0] }}
spin = 75.0
[target]
center = [{x}, {y}]
radius = 1.0
[controller]
zone_radius = 0.3
nominal = {{ gain = 1.0, max_speed = 1.0 }}
[controller.cascade]
k1 = 2.0
k2 = 20.0
rho0 = 1.0
rho_inf = 0.3
decay = 1.0
"#,
        x = RHO * phi.cos(),
        y = RHO * phi.sin(),
    );
    let w = World::parse(&text, std::path::Path::new("fast_arm.toml")).expect("world");
    let r = sim::run(
        &w,
        &RunOptions {
            controller: ControllerKind::Nominal,
            ..RunOptions::default()
        },
    )
    .expect("run");
    let c = &r.summary.certificate;
    assert_eq!(r.summary.verdict, Verdict::Violated, "{:#?}", c.reasons);
    let v = c.first_violation.as_ref().expect("a touch");
    let (t12, t13) = (k * H, (k + 1.0) * H);
    assert!(
        v.time > t12 && v.time < t13,
        "first touch at {} ({:?}), not inside [{t12}, {t13}]",
        v.time,
        v.witness
    );
    // The arm's edge, 7 cm ahead of its centre line at 0.7 m, reaches the disc about 0.1 rad
    // before the centre line does, at (phi - 0.1) / 75 s.
    assert!((v.time - (phi - 0.1) / 75.0).abs() < 0.5e-3, "{}", v.time);
}
