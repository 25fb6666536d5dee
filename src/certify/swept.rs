//! Between two samples: the Lipschitz lower bound (the proof) and parry's nonlinear time of
//! impact (the cross-check), both over the engine's straight-line interpolation of the step.

use crate::world::Kinematics;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::{self, NonlinearRigidMotion};
use parry2d_f64::shape::Shape;

/// Speed bound of any point of a body over a step: the larger endpoint speed and the chord
/// speed, plus the turn rate times the body's reach `R` (DESIGN §2.5).
pub fn point_speed_bound(a: &Kinematics, b: &Kinematics, h: f64, reach: f64) -> f64 {
    let (lin, ang) = chord(a, b, h);
    let v = a.velocity.norm().max(b.velocity.norm()).max(lin.norm());
    let w = a.spin.abs().max(b.spin.abs()).max(ang.abs());
    v + w * reach
}

/// `min d over the step >= (d0 + d1 - L h) / 2` for `L`-Lipschitz `d`.
pub fn lipschitz_bound(d0: f64, d1: f64, lipschitz: f64, h: f64) -> f64 {
    (d0 + d1 - lipschitz * h) / 2.0
}

/// The step's straight-line velocity and turn rate (angle difference wrapped to `(-pi, pi]`).
fn chord(a: &Kinematics, b: &Kinematics, h: f64) -> (nalgebra::Vector2<f64>, f64) {
    let mut dth = b.angle - a.angle;
    dth = (dth + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    ((b.position - a.position) / h, dth / h)
}

fn motion(a: &Kinematics, b: &Kinematics, h: f64) -> NonlinearRigidMotion {
    let (lin, ang) = chord(a, b, h);
    NonlinearRigidMotion::new(
        Pose::new(Vector::new(a.position.x, a.position.y), a.angle),
        Vector::ZERO,
        Vector::new(lin.x, lin.y),
        ang,
    )
}

/// Parry's conservative-advancement time of impact within the step, if the shapes meet.
/// Returns the time offset into the step.
pub fn time_of_impact(
    body: &dyn Shape,
    body_from: &Kinematics,
    body_to: &Kinematics,
    obstacle: &dyn Shape,
    obstacle_from: &Kinematics,
    obstacle_to: &Kinematics,
    h: f64,
) -> Option<f64> {
    let m1 = motion(body_from, body_to, h);
    let m2 = motion(obstacle_from, obstacle_to, h);
    match query::cast_shapes_nonlinear(&m1, body, &m2, obstacle, 0.0, h, true) {
        Ok(Some(hit)) => Some(hit.time_of_impact),
        _ => None,
    }
}
