//! The loop: observe -> QP -> zone -> confine -> plant step -> judge -> trace (DESIGN §3).
//!
//! This is the only place that sees both sides of the two walls: it turns the plant's true
//! state into the controller's [`Observation`], and hands the same true state to the judge.

mod episode;
pub mod limits;
mod tally;

pub use episode::run_with_plant;
pub use limits::{LimitError, Limits};

use crate::certify::CertifyError;
use crate::control::barrier::ReachSchedule;
use crate::control::baseline::{BaselineConfig, ModelCbfController, NominalController, Order};
use crate::control::confine::{AngularBarrier, Cascade, FirstOrder, Widening};
use crate::control::qp::{QpConfig, QpError, QpSolver};
use crate::control::vcz::{Confinement, VczConfig, VczController};
use crate::control::{Controller, ObstacleBall};
use crate::plant::ode::OdePlant;
use crate::plant::rigid::RigidPlant;
use crate::plant::{Plant, PlantError};
use crate::report::summary::Summary;
use crate::report::trace::Trace;
use crate::world::{PlantSpec, World};
use nalgebra::{Matrix2, Vector2};

/// Errors of a run that stop it before it starts or in the middle.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The QP could not be set up.
    #[error(transparent)]
    Qp(#[from] QpError),
    /// The plant failed.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// The judge could not be built.
    #[error(transparent)]
    Certify(#[from] CertifyError),
    /// The run would cost more than its [`Limits`] allow (refused before it started).
    #[error(transparent)]
    Limit(#[from] LimitError),
}

/// How to run a world.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Keep the per-step trace (campaigns leave it off).
    pub record_trace: bool,
    /// Seed override (default: the world's own `seed`).
    pub seed: Option<u64>,
    /// Imperfect sensing and actuation (stress campaigns).
    pub imperfections: Imperfections,
    /// The controller (default VCZ-CBF).
    pub controller: ControllerKind,
    /// What the run may cost; checked before it starts.
    pub limits: Limits,
    /// Which QP solvers the VCZ controller may use (default: exact path, then clarabel).
    pub qp_solver: QpSolver,
}

/// Sensor noise and actuation delay between the plant and the controller. The judge always
/// sees the truth.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Imperfections {
    /// Standard deviation of Gaussian noise on each measured position coordinate.
    pub position_noise: f64,
    /// Standard deviation of Gaussian noise on each measured velocity coordinate.
    pub velocity_noise: f64,
    /// The plant receives the command computed this many steps earlier (zero before).
    pub control_delay: usize,
}

impl Imperfections {
    /// The imperfections a world file states (`[imperfections]`), none if it states none.
    pub fn of(world: &World) -> Imperfections {
        world
            .imperfections
            .map_or_else(Imperfections::default, |i| Imperfections {
                position_noise: i.position_noise.0,
                velocity_noise: i.velocity_noise.0,
                // Past `usize` is past any limit, and refused by it.
                control_delay: usize::try_from(i.control_delay).unwrap_or(usize::MAX),
            })
    }
}

impl RunOptions {
    /// The run's imperfections: these options' if they set any, else the world file's.
    pub fn imperfections_for(&self, world: &World) -> Imperfections {
        if self.imperfections == Imperfections::default() {
            Imperfections::of(world)
        } else {
            self.imperfections
        }
    }
}

/// The result of one run.
pub struct RunResult {
    /// The summary.
    pub summary: Summary,
    /// The trace, if recorded.
    pub trace: Option<Trace>,
}

/// Which controller drives a run.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum ControllerKind {
    /// VCZ-CBF: the method under test.
    #[default]
    Vcz,
    /// Goal seeking, no barrier.
    Nominal,
    /// A CBF-QP on an assumed model (unit-mass double integrator, or `x' = u`), no zone.
    CbfModel,
    /// The VCZ's QP with the cascade replaced by a PD tracker of `c`.
    Pd {
        /// Stiffness.
        kp: f64,
        /// Damping.
        kd: f64,
    },
}

impl ControllerKind {
    /// The name used in summaries and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerKind::Vcz => "vcz",
            ControllerKind::Nominal => "nominal",
            ControllerKind::CbfModel => "cbf-model",
            ControllerKind::Pd { .. } => "pd",
        }
    }
}

/// Builds the controller of the given kind from the world's controller section only.
pub fn controller(world: &World, kind: ControllerKind) -> Result<Box<dyn Controller>, QpError> {
    controller_with_solver(world, kind, QpSolver::Auto)
}

/// [`controller`], with the VCZ QP's solvers chosen.
pub fn controller_with_solver(
    world: &World,
    kind: ControllerKind,
    solver: QpSolver,
) -> Result<Box<dyn Controller>, QpError> {
    let c = &world.controller;
    let nominal = c
        .nominal
        .as_ref()
        .map_or((1.0, 1.5), |n| (n.gain.0, n.max_speed.0));
    let order = match (&c.gain, &c.cascade) {
        (Some(k), _) => Order::First { gain: k.0.signum() },
        (None, Some(cas)) => Order::Second {
            velocity_gain: 2.0 * cas.k2.0 / cas.rho0.0,
        },
        (None, None) => Order::First { gain: 1.0 },
    };
    let base = BaselineConfig {
        target: world.target_center(),
        nominal,
        order,
        alpha: world.schedule().alpha_avoid,
    };
    Ok(match kind {
        ControllerKind::Vcz => Box::new(vcz_controller_with(world, None, solver)?),
        ControllerKind::Nominal => Box::new(NominalController::new(base)),
        ControllerKind::CbfModel => Box::new(ModelCbfController::new(base, world.obstacles.len())?),
        ControllerKind::Pd { kp, kd } => Box::new(vcz_controller_with(
            world,
            Some(Confinement::Pd { kp, kd }),
            solver,
        )?),
    })
}

/// Builds the VCZ-CBF controller from the world's controller section (never from the plant).
pub fn vcz_controller(world: &World) -> Result<VczController, QpError> {
    vcz_controller_with(world, None, QpSolver::Auto)
}

/// The VCZ-CBF controller, with its confinement law optionally replaced.
pub fn vcz_controller_with(
    world: &World,
    law: Option<Confinement>,
    solver: QpSolver,
) -> Result<VczController, QpError> {
    let s = world.schedule();
    let c = &world.controller;
    let confinement = match (law, &c.gain, &c.cascade) {
        (Some(law), _, _) => law,
        (None, Some(k), _) => Confinement::FirstOrder(FirstOrder {
            gain: k.0,
            zone_radius: s.zone_radius,
        }),
        (None, None, Some(cas)) => Confinement::Cascade(
            Cascade {
                k1: cas.k1.0,
                k2: cas.k2.0,
                zone_radius: s.zone_radius,
                rho0: cas.rho0.0,
                rho_inf: cas.rho_inf.0,
                decay: cas.decay.0,
                feedforward: cas.feedforward.map(|t| t.0),
                widening: cas.widening.as_ref().map(|w| Widening {
                    force_limit: w.force_limit.0,
                    gain: w.gain.0,
                }),
            },
            cas.angular.as_ref().map(|a| AngularBarrier {
                gain: a.gain.0,
                rate_limit: a.rate_limit.0,
            }),
        ),
        (None, None, None) => {
            return Err(QpError::Setup("the world has no confinement law".into()));
        }
    };
    let cost = c.cost.map_or(Matrix2::identity(), |h| {
        Matrix2::new(h[0][0].0, h[0][1].0, h[1][0].0, h[1][1].0)
    });
    let config = VczConfig {
        zone_radius: s.zone_radius,
        target: world.target_center(),
        reach: ReachSchedule {
            start: s.reach_start,
            end: s.reach_end,
            horizon: world.horizon.0,
        },
        alpha_avoid: s.alpha_avoid,
        alpha_reach: s.alpha_reach,
        nominal: c.nominal.as_ref().map(|n| (n.gain.0, n.max_speed.0)),
        period: world.dt(),
        confinement,
    };
    let qp = QpConfig {
        cost,
        slack_penalty: c.slack_penalty.map_or(1e6, |p| p.0),
        speed_limit: c.zone_speed_limit.map(|p| p.0),
        solver,
    };
    VczController::new(config, qp, world.obstacles.len(), world.start())
}

/// Builds the plant the world describes.
pub fn plant(world: &World, seed: u64) -> Result<Box<dyn Plant>, PlantError> {
    match &world.plant {
        PlantSpec::Ode(spec) => Ok(Box::new(OdePlant::new(
            spec,
            &world.obstacles,
            world.time_grid(),
        ))),
        PlantSpec::Rigid(spec) => Ok(Box::new(RigidPlant::new(world, spec, seed)?)),
    }
}

/// The controller's view of the obstacles at `t`: bounding balls grown by `R_a` (Assumption 2.1).
pub fn observe_obstacles(world: &World, t: f64, out: &mut [ObstacleBall]) {
    ObstacleView::new(world).observe(world, t, out)
}

/// The fixed part of the controller's view: each obstacle's local bounding ball and the body's
/// radius, computed once per run (a polygon's minimal circle is not per-step work).
pub struct ObstacleView {
    local_balls: Vec<(Vector2<f64>, f64)>,
    body_radius: f64,
}

impl ObstacleView {
    /// Precomputes the view of `world`.
    pub fn new(world: &World) -> ObstacleView {
        ObstacleView {
            local_balls: world
                .obstacles
                .iter()
                .map(|o| o.shape.bounding_ball())
                .collect(),
            body_radius: world.body_radius(),
        }
    }

    /// The balls at `t`, grown by `R_a`.
    pub fn observe(&self, world: &World, t: f64, out: &mut [ObstacleBall]) {
        for ((o, local), slot) in world.obstacles.iter().zip(&self.local_balls).zip(out) {
            let (center, velocity, r) = o.ball_from(*local, t);
            *slot = ObstacleBall {
                center,
                velocity,
                radius: r + self.body_radius,
            };
        }
    }
}

/// Runs a world with its VCZ controller (or `options.controller`).
pub fn run(world: &World, options: &RunOptions) -> Result<RunResult, SimError> {
    let mut c = controller_with_solver(world, options.controller, options.qp_solver)?;
    run_with(world, c.as_mut(), options.controller.name(), options)
}

/// Runs a world with any controller.
pub fn run_with(
    world: &World,
    controller: &mut dyn Controller,
    controller_name: &str,
    options: &RunOptions,
) -> Result<RunResult, SimError> {
    // Before the plant: a rigid plant draws its gust schedule when it is built.
    options
        .limits
        .check(world, options.imperfections_for(world).control_delay)?;
    let seed = options.seed.unwrap_or(world.seed);
    let plant = plant(world, seed)?;
    run_with_plant(world, plant, controller, controller_name, options)
}
