//! The `rigid` plant's schema: a rapier body, its hidden actuator, friction and wind.
//!
//! Everything here is unknown to the controller; only the plant and the judge read it.

use super::expr::Expr;
use super::range;
use super::shape::ShapeSpec;
use super::values::{Angle, Coefficient, Decay, Num, Vec2};
use nalgebra::Matrix2;
use serde::{Deserialize, Serialize};

/// Whether the body may turn.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum Rotation {
    /// Rotations locked: the body only translates.
    #[default]
    Locked,
    /// The body turns under contact torques and the controller's angular-rate barrier.
    Free,
}

/// A rigid body pushed by forces (issue: second-order confinement).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RigidSpec {
    /// Initial position of the reference point (the center of mass).
    pub start: Vec2,
    /// Initial orientation in radians.
    #[serde(default)]
    pub angle: Angle,
    /// Initial velocity.
    #[serde(default)]
    pub velocity: Vec2<{ range::VELOCITY }>,
    /// The body's true shape; a polygon is re-centred on its centroid.
    pub shape: ShapeSpec,
    /// The body's mass in kg (unknown to the controller).
    pub mass: Num<{ range::MASS }>,
    /// Locked (default) or free rotation.
    #[serde(default)]
    pub rotation: Rotation,
    /// Rapier's linear damping, per second.
    #[serde(default)]
    pub linear_damping: Decay,
    /// Rapier's angular damping, per second.
    #[serde(default)]
    pub angular_damping: Decay,
    /// Material friction against debris and obstacles.
    #[serde(default = "half")]
    pub friction: Friction,
    /// Material restitution.
    #[serde(default)]
    pub restitution: Num<{ range::RESTITUTION }>,
    /// The hidden actuator `B`.
    pub actuator: Actuator,
    /// Ground friction the plant applies each step.
    #[serde(default)]
    pub ground_friction: GroundFriction,
    /// External forces.
    #[serde(default)]
    pub disturbance: Disturbance,
    /// Loose bodies the robot may push.
    #[serde(default)]
    pub debris: Vec<Debris>,
}

/// A friction coefficient.
pub type Friction = Num<{ range::FRICTION }>;

fn half() -> Friction {
    Num(0.5)
}

/// The actuator: applied force `B F`, with `F` the commanded force, after an optional limit.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// `B`, row-major. `B + B^T` must be positive definite (Assumption 1, sign known).
    pub gain: GainMatrix,
    /// Largest commanded force norm, in newtons.
    #[serde(default)]
    pub force_limit: Option<Num<{ range::FORCE_SCALE }>>,
    /// Largest commanded torque magnitude, in newton-metres.
    #[serde(default)]
    pub torque_limit: Option<Num<{ range::TORQUE }>>,
}

/// A 2x2 input matrix whose symmetric part is positive definite, checked at parse time.
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(transparent)]
pub struct GainMatrix(pub [[Coefficient; 2]; 2]);

impl GainMatrix {
    /// As a nalgebra matrix.
    pub fn matrix(&self) -> Matrix2<f64> {
        let g = &self.0;
        Matrix2::new(g[0][0].0, g[0][1].0, g[1][0].0, g[1][1].0)
    }
}

/// Whether `(M + M^T)/2` is positive definite, with its smallest eigenvalue.
pub fn symmetric_part_min_eig(m: &Matrix2<f64>) -> f64 {
    let s = (m + m.transpose()) / 2.0;
    let (a, b, d) = (s[(0, 0)], s[(0, 1)], s[(1, 1)]);
    let mean = (a + d) / 2.0;
    mean - (((a - d) / 2.0).powi(2) + b * b).sqrt()
}

impl<'de> Deserialize<'de> for GainMatrix {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let g = GainMatrix(<[[Coefficient; 2]; 2]>::deserialize(d)?);
        let e = symmetric_part_min_eig(&g.matrix());
        if e > 0.0 {
            Ok(g)
        } else {
            Err(serde::de::Error::custom(format!(
                "the actuator gain B must have B + B^T positive definite (Assumption 1); \
                 its symmetric part has smallest eigenvalue {e:.4}"
            )))
        }
    }
}

/// Coulomb plus viscous friction against the ground: `-coulomb v/|v| - viscous v`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct GroundFriction {
    /// Coulomb force magnitude in newtons (regularised below 1 mm/s so it stays continuous).
    #[serde(default)]
    pub coulomb: Num<{ range::FORCE_SIZE }>,
    /// Viscous coefficient in N s/m.
    #[serde(default)]
    pub viscous: Num<{ range::VISCOUS }>,
}

/// External forces on the body, all unknown to the controller.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Disturbance {
    /// A constant force in newtons.
    #[serde(default)]
    pub constant: Vec2<{ range::FORCE }>,
    /// `amplitude_i sin(omega t + phase_i)` per axis.
    #[serde(default)]
    pub sine: Option<Sine>,
    /// Seeded random gusts.
    #[serde(default)]
    pub gusts: Option<Gusts>,
    /// A force field `[F1(x1,x2,t), F2(x1,x2,t)]` in newtons, as expressions.
    #[serde(default)]
    pub field: Option<[Expr; 2]>,
}

/// A sinusoidal force.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sine {
    /// Per-axis amplitude in newtons.
    pub amplitude: Vec2<{ range::FORCE }>,
    /// Angular frequency in rad/s.
    pub omega: Decay,
    /// Per-axis phase in radians.
    #[serde(default)]
    pub phase: Vec2<{ range::ANGLE }>,
}

/// Gusts: arrivals at `rate` per second, each a constant force of random direction and of
/// magnitude uniform in `[0, strength]`, for `duration` seconds.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Gusts {
    /// Largest gust force in newtons.
    pub strength: Num<{ range::FORCE_SIZE }>,
    /// Mean arrivals per second.
    pub rate: Decay,
    /// How long each gust blows, in seconds.
    pub duration: Num<{ range::DURATION }>,
}

/// A loose dynamic body: not an obstacle, touching it is allowed.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Debris {
    /// Its shape.
    pub shape: ShapeSpec,
    /// Where it starts.
    pub position: Vec2,
    /// Its initial angle.
    #[serde(default)]
    pub angle: Angle,
    /// Its mass.
    pub mass: Num<{ range::MASS }>,
    /// Its material friction.
    #[serde(default = "half")]
    pub friction: Friction,
    /// Linear damping (resting on the ground it should stop).
    #[serde(default = "one")]
    pub linear_damping: Decay,
}

fn one() -> Decay {
    Num(1.0)
}
