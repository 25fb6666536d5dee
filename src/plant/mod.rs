//! The unknown systems the controller drives: the paper's first-order ODE and rapier bodies,
//! one or many in one plant.
//!
//! A plant advances itself by one step under a held input and reports the true state of the
//! body and of every obstacle. The controller never sees a plant; the simulation loop reads
//! measurements from it and the judge reads true poses from it.

pub mod disturbance;
mod engine;
pub mod ode;
pub mod rigid;

use crate::world::Kinematics;
use nalgebra::Vector2;

/// Errors of the plant layer.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    /// The state became NaN or infinite (a drift expression blew up, say).
    #[error("the plant state became non-finite at t = {t:.4}")]
    NonFinite {
        /// When.
        t: f64,
    },
    /// The world's plant could not be built.
    #[error("cannot build the plant: {0}")]
    Build(String),
}

/// What the actuator did with one command.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Applied {
    /// The force (or `g u`) that actually acted.
    pub force: Vector2<f64>,
    /// Whether the force limit cut the command.
    pub saturated: bool,
}

/// A system under test: N controlled bodies (one for most worlds) among the obstacles,
/// stepping together along the world's time grid. The loop drives every world through this
/// one trait; a one-body plant is the case `body_count() == 1`.
pub trait Plant {
    /// The current time.
    fn time(&self) -> f64;
    /// Number of controlled bodies.
    fn body_count(&self) -> usize {
        1
    }
    /// Body `i`'s true pose and twist now (file order).
    fn body_at(&self, i: usize) -> Kinematics;
    /// Body 0's true pose and twist now (the body of a one-body world).
    fn body(&self) -> Kinematics {
        self.body_at(0)
    }
    /// Every obstacle's true pose and twist now, in world order.
    fn obstacles(&self, out: &mut [Kinematics]);
    /// The obstacles whose pose [`Plant::obstacles`] may change from call to call, ascending:
    /// every other one's is the same bits at every call. `None` (the default, and what any
    /// plant that wraps another must answer unless it moves none): no such promise, and the
    /// judge compares each pose it relies on at every sample.
    fn moving_obstacles(&self) -> Option<&[usize]> {
        None
    }
    /// [`Plant::obstacles`] into `out` as an earlier call left it: only the poses that may
    /// have changed are written (all of them by default).
    fn refresh_obstacles(&self, out: &mut [Kinematics]) {
        self.obstacles(out);
    }
    /// Number of loose debris bodies.
    fn debris_count(&self) -> usize {
        0
    }
    /// Debris poses now (none by default).
    fn debris(&self, _out: &mut [Kinematics]) {}
    /// Which obstacles the engine itself reports as touching body `i` (`dist <= 0`).
    fn engine_contacts(&self, _i: usize, out: &mut [bool]) {
        out.fill(false);
    }
    /// The body pairs `(i, j)`, `i < j`, the engine reports touching, sorted.
    fn engine_pairs(&self, out: &mut Vec<(usize, usize)>) {
        out.clear();
    }
    /// Holds `inputs[i]` (input, torque) on body `i` over one step and advances time to the
    /// grid's next sample; writes what each actuator did into `applied`.
    fn step_all(
        &mut self,
        inputs: &[(Vector2<f64>, f64)],
        applied: &mut [Applied],
    ) -> Result<(), PlantError>;
    /// [`Plant::step_all`] for a one-body plant: holds `input` (and `torque`) over one step.
    fn step(&mut self, input: Vector2<f64>, torque: f64) -> Result<Applied, PlantError> {
        let mut applied = [Applied::default()];
        self.step_all(&[(input, torque)], &mut applied)?;
        Ok(applied[0])
    }
}
