//! Motion laws `b(t)` with their exact derivatives `b'(t)` (Assumption 2.1: known center and
//! velocity). Each law is closed-form so that the controller's `b'` and the engine's kinematic
//! path come from the same formula.

use super::range;
use super::values::{Angle, Num, TurnRate, Vec2, v2};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// One timed waypoint of a piecewise-linear path.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Time at which the obstacle is at `position`.
    pub t: Num<{ range::TIME }>,
    /// Where it is then.
    pub position: Vec2,
}

/// How an obstacle's reference point moves.
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum MotionLaw {
    /// Fixed at `position`.
    Static {
        /// Where.
        position: Vec2,
    },
    /// `b(t) = start + velocity t`.
    Linear {
        /// `b(0)`.
        start: Vec2,
        /// Constant velocity.
        velocity: Vec2<{ range::VELOCITY }>,
    },
    /// `b(t) = center + radius (cos(w t + phase), sin(w t + phase))`.
    Circular {
        /// Circle center.
        center: Vec2,
        /// Circle radius.
        radius: Num<{ range::DISTANCE }>,
        /// `w`, signed (counterclockwise positive).
        angular_speed: TurnRate,
        /// Phase at `t = 0`.
        phase: Angle,
    },
    /// Piecewise linear through timed points; held at the first before it and the last after.
    Waypoints {
        /// The timed points, in time order.
        points: Vec<Waypoint>,
    },
}

mod fields {
    //! Each law's fields, read straight from the table after its `type`.
    use super::*;
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Static {
        pub position: Vec2,
    }
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Linear {
        pub start: Vec2,
        pub velocity: Vec2<{ range::VELOCITY }>,
    }
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Circular {
        pub center: Vec2,
        pub radius: Num<{ range::DISTANCE }>,
        pub angular_speed: TurnRate,
        #[serde(default)]
        pub phase: Angle,
    }
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Waypoints {
        pub points: Vec<Waypoint>,
    }
}

crate::world::tagged::tagged_deserialize!(MotionLaw, "type", "a motion law", {
    "static" => |r| fields::Static::deserialize(r).map(|f| MotionLaw::Static { position: f.position }),
    "linear" => |r| fields::Linear::deserialize(r)
        .map(|f| MotionLaw::Linear { start: f.start, velocity: f.velocity }),
    "circular" => |r| fields::Circular::deserialize(r).map(|f| MotionLaw::Circular {
        center: f.center,
        radius: f.radius,
        angular_speed: f.angular_speed,
        phase: f.phase,
    }),
    "waypoints" => |r| fields::Waypoints::deserialize(r).map(|f| MotionLaw::Waypoints { points: f.points }),
});

impl MotionLaw {
    /// Checks what serde cannot: waypoint times strictly increasing, at least one point.
    pub fn validate(&self) -> Result<(), String> {
        if let MotionLaw::Waypoints { points } = self {
            if points.is_empty() {
                return Err("a waypoint path needs at least one point".into());
            }
            for w in points.windows(2) {
                if w[1].t.0 <= w[0].t.0 {
                    return Err(format!(
                        "waypoint times must increase strictly, found {} then {}",
                        w[0].t.0, w[1].t.0
                    ));
                }
            }
        }
        Ok(())
    }

    /// Position `b(t)`.
    pub fn position(&self, t: f64) -> Vector2<f64> {
        self.state(t).0
    }

    /// Velocity `b'(t)` (the right derivative at waypoint knots).
    pub fn velocity(&self, t: f64) -> Vector2<f64> {
        self.state(t).1
    }

    /// `(b(t), b'(t))` together.
    pub fn state(&self, t: f64) -> (Vector2<f64>, Vector2<f64>) {
        match self {
            MotionLaw::Static { position } => (v2(position), Vector2::zeros()),
            MotionLaw::Linear { start, velocity } => {
                let v = v2(velocity);
                (v2(start) + v * t, v)
            }
            MotionLaw::Circular {
                center,
                radius,
                angular_speed,
                phase,
            } => {
                let (w, th) = (angular_speed.0, angular_speed.0 * t + phase.0);
                let (s, c) = th.sin_cos();
                (
                    v2(center) + Vector2::new(c, s) * radius.0,
                    Vector2::new(-s, c) * (radius.0 * w),
                )
            }
            MotionLaw::Waypoints { points } => waypoint_state(points, t),
        }
    }

    /// An upper bound on `|b'(t)|` over all time (for swept bounds and sampling margins).
    pub fn max_speed(&self) -> f64 {
        match self {
            MotionLaw::Static { .. } => 0.0,
            MotionLaw::Linear { velocity, .. } => v2(velocity).norm(),
            MotionLaw::Circular {
                radius,
                angular_speed,
                ..
            } => radius.0 * angular_speed.0.abs(),
            MotionLaw::Waypoints { points } => points
                .windows(2)
                .map(|w| (v2(&w[1].position) - v2(&w[0].position)).norm() / (w[1].t.0 - w[0].t.0))
                .fold(0.0, f64::max),
        }
    }
}

impl MotionLaw {
    /// An upper bound on `|b'(t)|` over `[t0, t1]` only: the speed of every waypoint segment
    /// the interval touches (a corner inside a step counts both sides), `|w| r` on a circle,
    /// `|v|` on a line. Swept bounds need it because the law moves between samples too.
    pub fn max_speed_over(&self, t0: f64, t1: f64) -> f64 {
        match self {
            MotionLaw::Waypoints { points } => points
                .windows(2)
                .filter(|w| w[0].t.0 <= t1 && w[1].t.0 >= t0)
                .map(|w| (v2(&w[1].position) - v2(&w[0].position)).norm() / (w[1].t.0 - w[0].t.0))
                .fold(0.0, f64::max),
            other => other.max_speed(),
        }
    }

    /// Waypoint times strictly inside `(t0, t1)`, farther than `margin` from both ends: the
    /// corners a step must not cut. Empty for the smooth laws.
    pub fn knots_within(&self, t0: f64, t1: f64, margin: f64) -> Vec<f64> {
        match self {
            MotionLaw::Waypoints { points } => points
                .iter()
                .map(|p| p.t.0)
                .filter(|&t| t > t0 + margin && t < t1 - margin)
                .collect(),
            _ => Vec::new(),
        }
    }
}

fn waypoint_state(points: &[Waypoint], t: f64) -> (Vector2<f64>, Vector2<f64>) {
    let Some(first) = points.first() else {
        return (Vector2::zeros(), Vector2::zeros());
    };
    if t < first.t.0 || points.len() == 1 {
        return (v2(&first.position), Vector2::zeros());
    }
    for w in points.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if t < b.t.0 {
            let v = (v2(&b.position) - v2(&a.position)) / (b.t.0 - a.t.0);
            return (v2(&a.position) + v * (t - a.t.0), v);
        }
    }
    let last = &points[points.len() - 1];
    (v2(&last.position), Vector2::zeros())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p<const Q: usize>(x: f64, y: f64) -> Vec2<Q> {
        [Num(x), Num(y)]
    }

    /// Every law's velocity is the derivative of its position (central differences).
    #[test]
    fn velocity_is_derivative_of_position() {
        let laws = [
            MotionLaw::Static {
                position: p(1.0, 2.0),
            },
            MotionLaw::Linear {
                start: p(5.0, 5.0),
                velocity: p(0.4, -0.4),
            },
            MotionLaw::Circular {
                center: p(1.0, -1.0),
                radius: Num(2.0),
                angular_speed: Num(0.7),
                phase: Num(0.3),
            },
            MotionLaw::Waypoints {
                points: vec![
                    Waypoint {
                        t: Num(0.0),
                        position: p(0.0, 0.0),
                    },
                    Waypoint {
                        t: Num(2.0),
                        position: p(2.0, 1.0),
                    },
                    Waypoint {
                        t: Num(5.0),
                        position: p(-1.0, 4.0),
                    },
                ],
            },
        ];
        let h = 1e-6;
        for law in &laws {
            for &t in &[0.37, 1.1, 3.3, 4.4, 7.0] {
                let fd = (law.position(t + h) - law.position(t - h)) / (2.0 * h);
                assert!((fd - law.velocity(t)).norm() < 1e-6, "{law:?} at {t}");
                assert!(law.velocity(t).norm() <= law.max_speed() + 1e-12);
            }
        }
    }

    fn out_and_back() -> MotionLaw {
        let w = |t: f64, x: f64| Waypoint {
            t: Num(t),
            position: p(x, 0.0),
        };
        MotionLaw::Waypoints {
            points: vec![w(1.0, 0.0), w(1.5, 2.0), w(2.0, 0.0), w(4.0, 1.0)],
        }
    }

    /// A step that holds still at both ends but spans an excursion gets the excursion's speed.
    #[test]
    fn max_speed_over_sees_an_excursion_inside_a_step() {
        let law = out_and_back();
        // Samples at 0.9 and 2.1 both see the obstacle at rest near x = 0.
        assert_eq!(law.velocity(0.9).norm(), 0.0);
        assert_eq!(law.max_speed_over(0.9, 2.1), 4.0);
        assert_eq!(law.max_speed_over(2.1, 3.0), 0.5);
        assert_eq!(law.max_speed_over(0.0, 0.5), 0.0);
        assert_eq!(law.max_speed_over(5.0, 6.0), 0.0);
        // A step ending exactly on a knot counts both sides (conservative).
        assert_eq!(law.max_speed_over(1.9, 2.0), 4.0);
    }

    /// Dense sampling never exceeds the per-interval bound, for every law.
    #[test]
    fn max_speed_over_bounds_the_velocity_inside() {
        let circ = MotionLaw::Circular {
            center: p(0.0, 0.0),
            radius: Num(2.0),
            angular_speed: Num(-3.0),
            phase: Num(0.0),
        };
        for law in [out_and_back(), circ] {
            for k in 0..50 {
                let (t0, t1) = (k as f64 * 0.1, k as f64 * 0.1 + 0.1);
                let bound = law.max_speed_over(t0, t1);
                for i in 0..=100 {
                    let t = t0 + (t1 - t0) * i as f64 / 100.0;
                    assert!(law.velocity(t).norm() <= bound + 1e-12, "{law:?} at {t}");
                }
            }
        }
    }

    #[test]
    fn knots_within_skips_the_ends() {
        let law = out_and_back();
        assert_eq!(law.knots_within(0.9, 2.1, 0.0), vec![1.0, 1.5, 2.0]);
        assert_eq!(law.knots_within(1.0, 2.0, 1e-9), vec![1.5]);
        assert!(law.knots_within(2.0, 3.9, 0.0).is_empty());
        assert!(
            MotionLaw::Static {
                position: p(0.0, 0.0)
            }
            .knots_within(0.0, 1.0, 0.0)
            .is_empty()
        );
    }

    #[test]
    fn waypoints_must_increase() {
        let law = MotionLaw::Waypoints {
            points: vec![
                Waypoint {
                    t: Num(1.0),
                    position: p(0.0, 0.0),
                },
                Waypoint {
                    t: Num(1.0),
                    position: p(1.0, 0.0),
                },
            ],
        };
        assert!(law.validate().is_err());
    }
}
