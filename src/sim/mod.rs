//! The loop: observe -> QP -> zone -> confine -> plant step -> judge -> trace (DESIGN §3).
//!
//! This is the only place that sees both sides of the two walls: it turns the plant's true
//! state into the controller's [`Observation`](crate::control::Observation), and hands the
//! same true state to the judge. Its stages, one file each:
//!
//! - [`assemble`]: world -> controller, QP and plant (every default named once);
//! - [`sensing`]: the controller's view (obstacle balls, noise) and the actuation delay;
//! - `episode`: one sample at a time, observe -> act -> apply -> judge -> record, one lane
//!   per body around one plant (a one-body world is N = 1);
//! - `record`: the counts, the notes, the guarantee and the summary;
//! - [`Stepper`]: the same episode one sample at a time, for a caller deciding between them;
//! - [`limits`]: what a run may cost, checked before it starts.

pub mod assemble;
mod episode;
mod factory;
mod lane;
pub mod limits;
mod parallel;
mod perception;
mod record;
pub mod sensing;
pub mod shapes;
mod stepper;
mod watch;

pub use assemble::{
    controller, controller_with_solver, plant, vcz_controller, vcz_controller_with,
};
use episode::{Bodies, run_episode};
pub use factory::{ControllerFactory, MakeController};
pub use limits::{LimitError, Limits};
pub use sensing::{ObstacleView, observe_obstacles};
pub use stepper::{PairFacts, StepFacts, Stepper};

use crate::certify::CertifyError;
use crate::control::Controller;
use crate::control::qp::{QpError, QpSolver};
use crate::plant::{Plant, PlantError};
use crate::report::ReportError;
use crate::report::summary::Summary;
use crate::report::trace::{Trace, TraceSink};
use crate::world::World;
use crate::world::bodies::Fleet;
use crate::world::perception::ObstacleSensing;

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
    /// A user's [`ControllerFactory`] could not build its controller for this world.
    #[error("controller `{name}` could not be built: {message}")]
    Controller {
        /// The factory's name.
        name: String,
        /// Its reason.
        message: String,
    },
    /// The trace could not be written as it was made.
    #[error(transparent)]
    Trace(#[from] ReportError),
    /// A requirement of a world built in code does not parse (a world file's are checked
    /// when it is read, at their line and column).
    #[error(transparent)]
    Requirement(#[from] crate::requirement::RequirementError),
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
    /// A user's controller; when set it drives the run instead of `controller`.
    pub factory: Option<ControllerFactory>,
    /// Which obstacles' distances the trace gives (default all; the certificate is the same).
    pub trace_distances: crate::report::trace::Distances,
    /// Only these obstacles' columns in a streamed `trace.csv` (`vcz run --trace-obstacles`;
    /// default all): the others' distances are then not measured where the broad phase
    /// prunes them. The certificate is the same.
    pub trace_obstacles: Option<crate::report::trace::Pick>,
    /// Evaluate the implicit requirement `certified` even where the world declares none (a
    /// search that minimises its robustness); a world with `[[requirement]]` has it anyway.
    pub evaluate_certified: bool,
    /// Threads for the bodies' act stage (0 or 1: the episode's own thread). The answer is the
    /// same bit for bit on any number (`sim/parallel.rs`); a controller that may not leave
    /// its thread ([`Controller::as_send`](crate::control::Controller::as_send) is `None`, as
    /// for a user's or a Python controller unless it says otherwise) keeps the stage on one.
    pub threads: usize,
}

/// Sensor noise and actuation delay between the plant and the controller. The judge always
/// sees the truth.
#[derive(Clone, Copy, Default, PartialEq)]
pub struct Imperfections {
    /// Standard deviation of Gaussian noise on each measured position coordinate.
    pub position_noise: f64,
    /// Standard deviation of Gaussian noise on each measured velocity coordinate.
    pub velocity_noise: f64,
    /// The plant receives the command computed this many steps earlier (zero before).
    pub control_delay: usize,
    /// The obstacle sensor (`obstacle_*` keys; off by default: the laws' poses, exactly).
    pub obstacles: ObstacleSensing,
}

/// As derived, with the obstacle sensor shown only when it is on: run ids hash this text, and
/// a run without the sensor keeps the id it had.
impl std::fmt::Debug for Imperfections {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("Imperfections");
        d.field("position_noise", &self.position_noise)
            .field("velocity_noise", &self.velocity_noise)
            .field("control_delay", &self.control_delay);
        if self.obstacles.on() {
            d.field("obstacles", &self.obstacles);
        }
        d.finish()
    }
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
                obstacles: ObstacleSensing::of(&i),
            })
    }
}

impl Imperfections {
    /// These imperfections as a world file states them (`[imperfections]`).
    pub fn spec(&self) -> crate::world::ImperfectionSpec {
        let mut spec = crate::world::ImperfectionSpec {
            position_noise: crate::world::values::Num(self.position_noise),
            velocity_noise: crate::world::values::Num(self.velocity_noise),
            control_delay: self.control_delay as u64,
            ..Default::default()
        };
        self.obstacles.write(&mut spec);
        spec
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

/// Body `world`'s controller and its name, sized for `peers` other bodies:
/// `options.factory`'s, else the built-in `options.controller`.
fn chosen(
    world: &World,
    options: &RunOptions,
    peers: usize,
) -> Result<(Box<dyn Controller>, String), SimError> {
    match &options.factory {
        Some(f) => Ok((f.build(world)?, f.name().to_string())),
        None => Ok((
            assemble::controller_for(world, options.controller, options.qp_solver, peers)?,
            options.controller.name().to_string(),
        )),
    }
}

/// Runs a world with its VCZ controller (or `options.controller`, or `options.factory`'s).
pub fn run(world: &World, options: &RunOptions) -> Result<RunResult, SimError> {
    let (mut c, name) = chosen(world, options, 0)?;
    run_with(world, c.as_mut(), &name, options)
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

/// Runs a world with its VCZ controller (or `options.controller`), handing every row to
/// `sink` as it is made (whatever `options.record_trace` says): a streamed trace keeps the
/// run's memory flat in the horizon. Returns the summary; the rows are the sink's.
pub fn run_into(
    world: &World,
    options: &RunOptions,
    sink: &mut dyn TraceSink,
) -> Result<Summary, SimError> {
    let (mut c, name) = chosen(world, options, 0)?;
    options
        .limits
        .check(world, options.imperfections_for(world).control_delay)?;
    let seed = options.seed.unwrap_or(world.seed);
    let plant = plant(world, seed)?;
    let bodies = Bodies::one(world);
    run_episode(
        &bodies,
        plant,
        vec![(c.as_mut(), &name)],
        options,
        Some(sink),
    )
}

/// Runs a world on a given plant (for fault injection: a test can wrap the real plant).
pub fn run_with_plant(
    world: &World,
    plant: Box<dyn Plant>,
    controller: &mut dyn Controller,
    controller_name: &str,
    options: &RunOptions,
) -> Result<RunResult, SimError> {
    let bodies = Bodies::one(world);
    let controllers = vec![(controller, controller_name)];
    if options.record_trace {
        let mut trace = Trace::new(0, 0, 0);
        let summary = run_episode(&bodies, plant, controllers, options, Some(&mut trace))?;
        Ok(RunResult {
            summary,
            trace: Some(trace),
        })
    } else {
        let summary = run_episode(&bodies, plant, controllers, options, None)?;
        Ok(RunResult {
            summary,
            trace: None,
        })
    }
}

/// Runs a world of several bodies (`[[bodies]]`) in one plant, each body driven by its own
/// controller (the VCZ-CBF with one row per other zone, `options.controller`, or
/// `options.factory`'s), handing every row to `sink` when given. The summary joins every
/// body's with the pair certificate ([`Summary::join`]).
pub fn run_fleet(
    fleet: &Fleet,
    options: &RunOptions,
    sink: Option<&mut dyn TraceSink>,
) -> Result<Summary, SimError> {
    let peers = fleet.bodies.len().saturating_sub(1);
    let mut built = Vec::with_capacity(fleet.bodies.len());
    for w in &fleet.bodies {
        options
            .limits
            .check(w, options.imperfections_for(w).control_delay)?;
        built.push(chosen(w, options, peers)?);
    }
    let seed = options.seed.unwrap_or(fleet.seed());
    let plant = assemble::plant_of(&fleet.bodies, seed)?;
    let controllers = built
        .iter_mut()
        .map(|(c, name)| (c.as_mut() as &mut dyn Controller, name.as_str()))
        .collect();
    run_episode(&Bodies::of(fleet), plant, controllers, options, sink)
}
