//! What a scenario is: the world file's schema, its validation, shapes and motion laws.
//!
//! A world is one TOML file. Serde parses it with `deny_unknown_fields` everywhere, and the
//! value types in [`values`] check numbers where they are written, so a bad file is reported
//! with its line and column. Cross-field rules are checked in [`World::load`], and the paper's
//! assumptions by [`assumptions::check`].

pub mod assumptions;
pub mod bodies;
pub mod body_stress;
pub mod expr;
mod load;
pub mod motion;
pub mod name;
pub mod noise_level;
pub mod pair_premises;
pub mod perception;
pub mod preflight;
pub mod range;
pub mod rigid;
mod schedule;
pub mod shape;
pub mod span;
pub mod stress;
pub(crate) mod tagged;
pub mod time;
pub mod values;

use expr::Expr;
pub use load::line_col;
use motion::MotionLaw;
use nalgebra::{Rotation2, Vector2};
use name::safe_name;
pub use name::{MAX_NAME_LEN, name_problem};
use rigid::RigidSpec;
pub use schedule::Schedule;
use serde::{Deserialize, Serialize};
use shape::ShapeSpec;
use std::path::PathBuf;
use values::{Angle, Coefficient, Length, Num, Speed, TurnRate, Vec2, v2};

/// Errors of the world layer: reading, parsing and validating a world file.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
    /// The file is not a valid world: bad TOML, an unknown key, a wrong type or a bad value.
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The file parses but its parts do not fit together.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What does not fit.
        message: String,
    },
}

/// A whole scenario (DESIGN §1).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// Short name; also the default output folder `out/<name>/`, so only `[A-Za-z0-9._-]`.
    #[serde(deserialize_with = "safe_name")]
    pub name: String,
    /// What the world stresses, in words.
    #[serde(default)]
    pub description: String,
    /// The prescribed time `t_f`.
    pub horizon: Num<{ range::DURATION }>,
    /// The step `dt`: the ODE integration step, or the physics step (default 1/240 s).
    #[serde(default)]
    pub dt: Option<Num<{ range::STEP }>>,
    /// Base seed of everything random in the world (gusts, campaign draws).
    #[serde(default)]
    pub seed: u64,
    /// The unknown system.
    pub plant: PlantSpec,
    /// Obstacles, in order; index `j` in traces and certificates.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// The target ball `B(b_R, r_R)`.
    pub target: Target,
    /// The controller's parameters.
    pub controller: ControllerSpec,
    /// Ranges of a randomized stress campaign (`vcz stress`, `vcz falsify`).
    #[serde(default)]
    pub stress: Option<stress::StressSpec>,
    /// Imperfect sensing and actuation (`[imperfections]`): an episode folder's `world.toml`
    /// carries its episode's draws here, so that `vcz run` on it alone reproduces the episode.
    #[serde(default)]
    pub imperfections: Option<ImperfectionSpec>,
    /// Requirements in signal temporal logic (`[[requirement]]`; `crate::requirement`),
    /// checked when the file is read and evaluated on every run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub requirement: Vec<crate::requirement::RequirementSpec>,
    /// Where the world was read from.
    #[serde(skip)]
    pub source: PathBuf,
}

/// `[imperfections]`: sensor noise and actuation delay between the plant and the controller.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ImperfectionSpec {
    /// Standard deviation of the measured position's noise, m.
    #[serde(default)]
    pub position_noise: Num<{ range::SCALE0 }>,
    /// Standard deviation of the measured velocity's noise, m/s.
    #[serde(default)]
    pub velocity_noise: Num<{ range::SCALE0 }>,
    /// The plant receives the command of this many steps earlier (bounded by `--max-steps`).
    #[serde(default)]
    pub control_delay: u64,
    /// The obstacle sensor on with every other `obstacle_*` key at its default.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub obstacle_sensor: bool,
    /// Radius of the obstacle position noise's disc (the sigma when Gaussian), m.
    #[serde(default, skip_serializing_if = "Num::is_zero")]
    pub obstacle_position_noise: Num<{ range::SCALE0 }>,
    /// The position noise's level over time, a factor of `obstacle_position_noise` at each
    /// measurement (`world::noise_level`; default 1 throughout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_noise_level: Option<noise_level::NoiseLevels>,
    /// Half-width of the obstacle angle noise (the sigma when Gaussian), rad.
    #[serde(default, skip_serializing_if = "Num::is_zero")]
    pub obstacle_angle_noise: Num<{ range::SCALE0 }>,
    /// `disc` (bounded, the default) or `gaussian` (unbounded: the guarantee is void).
    #[serde(default, skip_serializing_if = "perception::NoiseKind::is_disc")]
    pub obstacle_noise: perception::NoiseKind,
    /// The position-noise bound the estimator is told (default: the disc's radius), m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_noise_bound: Option<Num<{ range::SCALE0 }>>,
    /// The angle-noise bound the estimator is told (default: the angle noise), rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_angle_bound: Option<Num<{ range::SCALE0 }>>,
    /// A measurement reaches the controller this many samples after it was taken.
    #[serde(default, skip_serializing_if = "is_zero_u64")]
    pub obstacle_delay: u64,
    /// The sensor updates every this many samples (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_rate: Option<u64>,
    /// Detection range from the body, m (default: unlimited).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_range: Option<Num<{ range::LENGTH }>>,
    /// Whether the controller grows its obstacle rows by the estimation bound (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_margin: Option<bool>,
}

fn is_zero_u64(v: &u64) -> bool {
    *v == 0
}

/// The plant, by kind.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum PlantSpec {
    /// The paper's first-order system `x' = f(x,t) + g(x,t) u + w(t)`.
    Ode(Box<OdeSpec>),
    /// A rapier rigid body pushed by forces.
    Rigid(Box<RigidSpec>),
}

// `kind` first, so a bad value deep in a multi-line `[plant]` keeps its line (see `tagged`).
tagged::tagged_deserialize!(PlantSpec, "kind", "[plant]", {
    "ode" => |rest| OdeSpec::deserialize(rest).map(|o| PlantSpec::Ode(Box::new(o))),
    "rigid" => |rest| RigidSpec::deserialize(rest).map(|r| PlantSpec::Rigid(Box::new(r))),
});

/// A first-order control-affine system given by expressions (paper eq. 1).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OdeSpec {
    /// Initial state.
    pub x0: Vec2,
    /// Drift `f`.
    pub f: [Expr; 2],
    /// Input matrix `g`, row-major.
    pub g: [[Expr; 2]; 2],
    /// Disturbance `w`.
    #[serde(default)]
    pub w: Option<[Expr; 2]>,
}

/// An obstacle: a true shape moving by a law, turning at a constant rate.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Optional label for tables.
    #[serde(default)]
    pub name: Option<String>,
    /// True shape in its local frame.
    pub shape: ShapeSpec,
    /// How its reference point moves.
    pub motion: MotionLaw,
    /// Orientation at `t = 0`, radians.
    #[serde(default)]
    pub angle: Angle,
    /// Constant turn rate, rad/s.
    #[serde(default)]
    pub spin: TurnRate,
}

/// Pose and twist of a rigid thing at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    /// Reference point.
    pub position: Vector2<f64>,
    /// Orientation.
    pub angle: f64,
    /// Velocity of the reference point.
    pub velocity: Vector2<f64>,
    /// Angular velocity.
    pub spin: f64,
}

impl Kinematics {
    /// At the origin, at rest.
    pub fn rest() -> Kinematics {
        Kinematics {
            position: Vector2::zeros(),
            angle: 0.0,
            velocity: Vector2::zeros(),
            spin: 0.0,
        }
    }
}

impl Obstacle {
    /// Exact pose and twist at `t`, from the motion law.
    pub fn kinematics(&self, t: f64) -> Kinematics {
        let (position, velocity) = self.motion.state(t);
        Kinematics {
            position,
            angle: self.angle.0 + self.spin.0 * t,
            velocity,
            spin: self.spin.0,
        }
    }

    /// The obstacle's bounding ball at `t`: center, center velocity, radius. This is what the
    /// controller is told (Assumption 2.1), before growing it by the body's own radius.
    pub fn ball(&self, t: f64) -> (Vector2<f64>, Vector2<f64>, f64) {
        self.ball_from(self.shape.bounding_ball(), t)
    }

    /// [`Obstacle::ball`] for a local bounding ball computed once beforehand.
    pub fn ball_from(
        &self,
        (local, r): (Vector2<f64>, f64),
        t: f64,
    ) -> (Vector2<f64>, Vector2<f64>, f64) {
        let k = self.kinematics(t);
        let off = Rotation2::new(k.angle) * local;
        let v = k.velocity + Vector2::new(-off.y, off.x) * k.spin;
        (k.position + off, v, r)
    }

    /// A label: its name, or `#j`.
    pub fn label(&self, j: usize) -> String {
        self.name.clone().unwrap_or_else(|| format!("#{j}"))
    }
}

/// Whether the reference point or the whole body must end in the target.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum ReachMode {
    /// The reference point `x(t_f)` must lie in the target ball.
    #[default]
    Point,
    /// The whole true shape must lie in the target ball.
    Shape,
}

/// The target ball.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// `b_R`.
    pub center: Vec2,
    /// `r_R`.
    pub radius: Length,
    /// What must be inside at `t_f`.
    #[serde(default)]
    pub reach: ReachMode,
}

/// The nominal goal-seeking velocity `u_nom = sat_vmax(k (b_R - c))`, giving `F = -H u_nom`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NominalSpec {
    /// Proportional gain, 1/s.
    pub gain: Num<{ range::RATE }>,
    /// Saturation speed.
    pub max_speed: Speed,
    /// The right-hand rule's largest turn (rad, below pi/2): near another body's zone the
    /// nominal turns clockwise, so that bodies that meet pass on the same side instead of
    /// deadlocking (`control::deadlock`; it changes the QP's objective only). Default none.
    #[serde(default)]
    pub right_hand: Option<Num<{ range::ANGLE }>>,
}

/// The second-order cascade's parameters (DESIGN §2.3).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CascadeSpec {
    /// Outer gain `k1` (m/s): the velocity reference's scale.
    pub k1: Speed,
    /// Inner gain `k2` (N): the force's scale. The `cbf-model` baseline reads it too: its
    /// velocity-tracking gain is `2 k2 / rho0` (the cascade's slope at `xi2 = 0`), built in
    /// `sim`'s baseline construction, so a change here changes that baseline.
    pub k2: Num<{ range::FORCE_SCALE }>,
    /// Velocity funnel start `rho0`; must exceed `|v(0) - v_d(0)|`.
    pub rho0: Speed,
    /// Velocity funnel floor `rho_inf`.
    pub rho_inf: Speed,
    /// Funnel decay rate `l`, 1/s.
    pub decay: values::Decay,
    /// Feed the zone's velocity forward into `v_d`, low-passed with this time constant (s):
    /// an alternative law (theory notes §2); absent means today's cascade.
    #[serde(default)]
    pub feedforward: Option<Num<{ range::DURATION }>>,
    /// Widen the velocity funnel while the command exceeds `force_limit` (funnel control
    /// with saturation): an alternative law; absent means today's fixed funnel.
    #[serde(default)]
    pub widening: Option<WideningSpec>,
    /// Angular-rate barrier for a free-rotating body.
    #[serde(default)]
    pub angular: Option<AngularSpec>,
}

/// `[controller.cascade.widening]`: the force limit the controller assumes and how fast the
/// funnel widens per unit of excess.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WideningSpec {
    /// The actuator's force limit the controller assumes (N).
    pub force_limit: Num<{ range::FORCE_SCALE }>,
    /// Widening rate per unit of excess `|F|/force_limit - 1` (1/s).
    pub gain: Num<{ range::RATE }>,
}

/// `tau = -gain zeta(|w|/rate_limit) sign(w)`: keeps the turn rate under `rate_limit`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AngularSpec {
    /// Torque scale, N m.
    pub gain: Num<{ range::TORQUE }>,
    /// Bound on `|w|`, rad/s.
    pub rate_limit: Num<{ range::RATE_LIMIT }>,
}

/// The controller: the CBF-QP on the zone center and the confinement law.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// `r_c`, the zone radius.
    pub zone_radius: Length,
    /// First-order confinement gain `k` (eq. 10); its sign is the known sign of `g + g^T`.
    #[serde(default)]
    pub gain: Option<Coefficient>,
    /// Second-order cascade, for force-driven plants.
    #[serde(default)]
    pub cascade: Option<CascadeSpec>,
    /// `alpha` of the avoid constraints (`gamma(h) = alpha h`). Default 2.
    #[serde(default)]
    pub alpha_avoid: Option<Num<{ range::RATE }>>,
    /// `alpha` of the reach constraint. Default `3 |r_r'| / r_rf`, half again the floor.
    #[serde(default)]
    pub alpha_reach: Option<Num<{ range::RATE }>>,
    /// `r_r0`. Default `|c(0) - b_R| + r_c`.
    #[serde(default)]
    pub reach_radius_start: Option<Length>,
    /// `r_rf`. Default `0.9 (r_R - r_c - R_a)` (R_a only when the whole shape must reach).
    #[serde(default)]
    pub reach_radius_end: Option<Length>,
    /// `H`, row-major; default identity.
    #[serde(default)]
    pub cost: Option<[[Coefficient; 2]; 2]>,
    /// Nominal velocity for `F`; none means `F = 0` (pure min-norm).
    #[serde(default)]
    pub nominal: Option<NominalSpec>,
    /// `p` in `1/2 p s^2`, the reach slack's cost. Default 1e6: large enough that the optimum
    /// takes slack only where the reach condition cannot be met, not as a trade against `F`.
    #[serde(default)]
    pub slack_penalty: Option<Num<{ range::PENALTY }>>,
    /// Box `|u_c|_inf <= limit` on the zone's speed. Default none.
    #[serde(default)]
    pub zone_speed_limit: Option<Speed>,
    /// How the controller knows the obstacles: bounding balls (the paper's Assumption 2.1)
    /// or their true convex parts. Default `ball`.
    #[serde(default)]
    pub obstacles: ObstacleModel,
}

/// `controller.obstacles`: what the avoid barriers are written on.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ObstacleModel {
    /// One ball per obstacle, grown by the body's radius (paper eq. 6, Assumption 2.1).
    #[default]
    Ball,
    /// One row per convex part, on the distance to the true shape (crate docs, "The shape
    /// barrier").
    Shape,
}

impl ObstacleModel {
    /// The name written in world files and tables.
    pub fn name(self) -> &'static str {
        match self {
            ObstacleModel::Ball => "ball",
            ObstacleModel::Shape => "shape",
        }
    }
}

impl World {
    /// Instructions of one evaluation of every expression of the plant (`f`, `g`, `w`, a
    /// rigid body's `field`): what the dynamics cost per evaluation.
    pub fn expression_ops(&self) -> usize {
        let sum = |v: &[&expr::Expr]| v.iter().map(|e| e.ops()).sum::<usize>();
        match &self.plant {
            PlantSpec::Ode(o) => {
                let mut v: Vec<&expr::Expr> = o.f.iter().chain(o.g.iter().flatten()).collect();
                v.extend(o.w.iter().flatten());
                sum(&v)
            }
            PlantSpec::Rigid(r) => sum(&r.disturbance.field.iter().flatten().collect::<Vec<_>>()),
        }
    }

    /// The step `dt`: as written, or 1 ms for an ODE and 1/240 s for a rigid body.
    pub fn dt(&self) -> f64 {
        match (&self.dt, &self.plant) {
            (Some(d), _) => d.0,
            (None, PlantSpec::Ode(_)) => 1e-3,
            (None, PlantSpec::Rigid(_)) => 1.0 / 240.0,
        }
    }

    /// The sample instants: `k dt`, ending at `t_f` exactly (a shortened last step when
    /// `t_f` is not a multiple of `dt`).
    pub fn time_grid(&self) -> time::TimeGrid {
        time::TimeGrid::new(self.horizon.0, self.dt())
    }

    /// Number of steps (the last one possibly shortened); the trace has one more row.
    pub fn steps(&self) -> usize {
        self.time_grid().steps
    }

    /// Initial reference point `x(0)`.
    pub fn start(&self) -> Vector2<f64> {
        match &self.plant {
            PlantSpec::Ode(o) => v2(&o.x0),
            PlantSpec::Rigid(r) => v2(&r.start),
        }
    }

    /// The body's true shape (centred on its centroid), or `None` for the ODE's point.
    pub fn body_shape(&self) -> Option<ShapeSpec> {
        match &self.plant {
            PlantSpec::Ode(_) => None,
            PlantSpec::Rigid(r) => Some(r.shape.centered()),
        }
    }

    /// `R_a`: the body's bounding radius about its reference point.
    pub fn body_radius(&self) -> f64 {
        self.body_shape().map_or(0.0, |s| s.reach_from_origin())
    }

    /// The target center `b_R`.
    pub fn target_center(&self) -> Vector2<f64> {
        v2(&self.target.center)
    }
}
