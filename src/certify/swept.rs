//! Between two samples: the Lipschitz lower bound (the proof) and parry's nonlinear time of
//! impact (the cross-check). The body follows the engine's straight-line interpolation of the
//! step; an obstacle follows its own motion law, corners included.

use crate::world::{Kinematics, Obstacle};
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

/// Speed bound of any point of an obstacle over `[t0, t1]` from its motion law, which holds
/// between the samples too (an excursion inside the step is not seen by the endpoints): the
/// law's largest speed over the interval plus `|spin|` times the reach. The sampled poses'
/// own bound is kept as well, in case the plant's poses stray from the law.
pub fn obstacle_speed_bound(
    law: &Obstacle,
    a: &Kinematics,
    b: &Kinematics,
    (t0, t1): (f64, f64),
    reach: f64,
) -> f64 {
    let from_law = law.motion.max_speed_over(t0, t1) + law.spin.0.abs() * reach;
    from_law.max(point_speed_bound(a, b, t1 - t0, reach))
}

/// `min d over the step >= (d0 + d1 - L h) / 2` for `L`-Lipschitz `d`.
pub fn lipschitz_bound(d0: f64, d1: f64, lipschitz: f64, h: f64) -> f64 {
    (d0 + d1 - lipschitz * h) / 2.0
}

/// Angle difference wrapped to `(-pi, pi]`.
pub(super) fn wrapped(d: f64) -> f64 {
    (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// The step's straight-line velocity and turn rate.
fn chord(a: &Kinematics, b: &Kinematics, h: f64) -> (nalgebra::Vector2<f64>, f64) {
    (
        (b.position - a.position) / h,
        wrapped(b.angle - a.angle) / h,
    )
}

/// The body's pose a fraction `s` into the step, on the engine's straight-line interpolation.
pub fn interpolate(a: &Kinematics, b: &Kinematics, s: f64) -> Kinematics {
    Kinematics {
        position: a.position + (b.position - a.position) * s,
        angle: a.angle + wrapped(b.angle - a.angle) * s,
        ..*a
    }
}

/// A straight-line motion from `a` to `b` over `h`, turning at `turn` (the chord's rate when
/// `None`).
fn motion(a: &Kinematics, b: &Kinematics, h: f64, turn: Option<f64>) -> NonlinearRigidMotion {
    let (lin, ang) = chord(a, b, h);
    NonlinearRigidMotion::new(
        Pose::new(Vector::new(a.position.x, a.position.y), a.angle),
        Vector::ZERO,
        Vector::new(lin.x, lin.y),
        turn.unwrap_or(ang),
    )
}

/// Parry's conservative-advancement time of impact over one straight piece, if the shapes
/// meet: both move on their chords, the second turning at `spin` (its chord's rate when
/// `None`). Returns the time offset into the piece.
pub(super) fn cast(
    body: &dyn Shape,
    (b0, b1): (&Kinematics, &Kinematics),
    obstacle: &dyn Shape,
    (o0, o1): (&Kinematics, &Kinematics),
    h: f64,
    spin: Option<f64>,
) -> Option<f64> {
    let m1 = motion(b0, b1, h, None);
    let m2 = motion(o0, o1, h, spin);
    match query::cast_shapes_nonlinear(&m1, body, &m2, obstacle, 0.0, h, true) {
        Ok(Some(hit)) => Some(hit.time_of_impact),
        _ => None,
    }
}

/// One step `[t0, t1]` of one body–obstacle pair, as the judge sees it.
pub struct Step<'a> {
    /// Start and end time.
    pub span: (f64, f64),
    /// The body's sampled kinematics at both ends.
    pub body: (&'a Kinematics, &'a Kinematics),
    /// The obstacle's sampled kinematics at both ends.
    pub obstacle: (&'a Kinematics, &'a Kinematics),
}

/// Parry's time of impact over the step, following the obstacle's true path: the step is cut
/// at the waypoint knots inside it, and each piece is cast as a straight motion (exact for a
/// waypoint segment and a constant spin). The body is interpolated in a straight line over the
/// whole step. Returns the time offset into the step of the first contact found.
pub fn time_of_impact(
    body: &dyn Shape,
    obstacle: &dyn Shape,
    law: &Obstacle,
    step: &Step,
) -> Option<f64> {
    let (t0, t1) = step.span;
    let h = t1 - t0;
    let mut cuts = vec![t0];
    cuts.extend(law.motion.knots_within(t0, t1, 0.0));
    cuts.push(t1);
    let body_at = |t: f64| interpolate(step.body.0, step.body.1, (t - t0) / h);
    let obstacle_at = |t: f64| match t {
        _ if t == t0 => *step.obstacle.0,
        _ if t == t1 => *step.obstacle.1,
        _ => law.kinematics(t),
    };
    cuts.windows(2).find_map(|w| {
        let (a, b) = (w[0], w[1]);
        let (ba, bb) = (body_at(a), body_at(b));
        let (oa, ob) = (obstacle_at(a), obstacle_at(b));
        cast(
            body,
            (&ba, &bb),
            obstacle,
            (&oa, &ob),
            b - a,
            Some(law.spin.0),
        )
        .map(|toi| a - t0 + toi)
    })
}
