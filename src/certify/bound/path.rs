//! The rounding-safe bound between samples: the Lipschitz step bound on lower bounds, and
//! how far the f64 poses a proof along the model path evaluates (the body's straight line,
//! the obstacle's law) may be from the exact ones.

use super::{FLOOR, U, down, l1};
use crate::world::motion::MotionLaw;
use crate::world::{Kinematics, Obstacle};
use nalgebra::Vector2;

/// The rounding-safe twin of [`crate::certify::lipschitz_bound`]: `(lb0 + lb1 - L h) / 2` from lower
/// bounds at the ends, with `L h` taken up by `64 u` (each speed term is a handful of f64
/// operations, each within `u`) and the result's own rounding taken off.
pub fn lipschitz_lower(lb0: f64, lb1: f64, lipschitz: f64, h: f64) -> f64 {
    let travel = lipschitz * h * (1.0 + 64.0 * U);
    let x = (lb0 + lb1 - travel) / 2.0;
    let x = down(x, lb0.abs() + lb1.abs() + travel);
    if x.is_nan() { f64::NEG_INFINITY } else { x }
}

/// How far a pose computed in f64 from a straight line between two samples may be from the
/// exact line's point (position and angle, the angle's share times `reach`).
pub fn interpolation_error(a: &Kinematics, b: &Kinematics, reach: f64) -> f64 {
    let pos = l1(a.position) + l1(b.position - a.position);
    let ang = a.angle.abs() + (b.angle - a.angle).abs() + 8.0;
    16.0 * U * (pos + ang * reach) + FLOOR
}

/// How far the f64 pose `law.kinematics(t)` may be from the exact law's pose at `t` (position,
/// and the angle's share times `reach`): a few operations on the law's own sizes.
pub fn law_error(law: &Obstacle, t: f64, reach: f64) -> f64 {
    let scale = match &law.motion {
        MotionLaw::Static { position } => l1(v2(position)),
        MotionLaw::Linear { start, velocity } => l1(v2(start)) + l1(v2(velocity)) * t.abs(),
        MotionLaw::Circular {
            center,
            radius,
            angular_speed,
            phase,
        } => l1(v2(center)) + radius.0 * (4.0 + (angular_speed.0 * t).abs() + phase.0.abs()),
        MotionLaw::Waypoints { points } => {
            4.0 * points
                .iter()
                .map(|p| l1(v2(&p.position)))
                .fold(0.0, f64::max)
        }
    };
    let angle = law.angle.0.abs() + (law.spin.0 * t).abs() + 8.0;
    16.0 * U * (scale + angle * reach) + FLOOR
}

/// How far the sampled obstacle pose `k` at `t` is from the exact law's pose there: the gap a
/// proof on the law must bridge to join the sample (angles compared modulo a turn).
pub fn join_error(law: &Obstacle, t: f64, k: &Kinematics, reach: f64) -> f64 {
    let l = law.kinematics(t);
    let moved = (l.position - k.position).norm();
    let turned = if l.angle == k.angle {
        0.0
    } else {
        crate::certify::swept::wrapped(l.angle - k.angle).abs()
    };
    let wrap = 16.0 * U * (l.angle.abs() + k.angle.abs() + 8.0) * reach;
    (moved + turned * reach) * (1.0 + 16.0 * U) + wrap + law_error(law, t, reach)
}

fn v2<const Q: usize>(p: &crate::world::values::Vec2<Q>) -> Vector2<f64> {
    Vector2::new(p[0].0, p[1].0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::shape::ShapeSpec;
    use crate::world::values::Num;

    fn spinning_bar() -> Obstacle {
        Obstacle {
            name: None,
            shape: ShapeSpec::Box {
                half_extents: [Num(0.5), Num(0.1)],
            },
            motion: MotionLaw::Linear {
                start: [Num(1.0), Num(2.0)],
                velocity: [Num(3.0), Num(0.0)],
            },
            angle: Num(0.2),
            spin: Num(50.0),
        }
    }

    /// A sample on the law joins it within a few ulps, its angle wrapped by a turn or not; a
    /// sample 1e-6 m off the law, or 1e-6 rad turned, is that far (times the reach) away.
    #[test]
    fn join_error_is_the_gap_to_the_law() {
        let law = spinning_bar();
        let t = 1.7;
        let on = law.kinematics(t);
        let tiny = join_error(&law, t, &on, 0.51);
        assert!(tiny > 0.0 && tiny < 1e-12, "{tiny}");
        let wrapped = Kinematics {
            angle: on.angle - 14.0 * std::f64::consts::PI,
            ..on
        };
        assert!(join_error(&law, t, &wrapped, 0.51) < 1e-12);
        let moved = Kinematics {
            position: on.position + Vector2::new(1e-6, 0.0),
            ..on
        };
        assert!(join_error(&law, t, &moved, 0.51) >= 1e-6);
        let turned = Kinematics {
            angle: on.angle + 1e-6,
            ..on
        };
        assert!(join_error(&law, t, &turned, 0.51) >= 0.51e-6);
    }

    /// The step bound on lower bounds is below the f64 formula, by a few ulps of its sizes.
    #[test]
    fn lipschitz_lower_is_just_below_the_formula() {
        let (a, b, l, h) = (0.3, 0.2, 7.0, 1.0 / 240.0);
        let f = (a + b - l * h) / 2.0;
        let x = lipschitz_lower(a, b, l, h);
        assert!(x < f && f - x < 1e-14, "{x} vs {f}");
        assert_eq!(lipschitz_lower(f64::NAN, b, l, h), f64::NEG_INFINITY);
    }
}
