//! The unknown systems the controller drives: the paper's first-order ODE and a rapier body.
//!
//! A plant advances itself by one step under a held input and reports the true state of the
//! body and of every obstacle. The controller never sees a plant; the simulation loop reads
//! measurements from it and the judge reads true poses from it.

pub mod disturbance;
mod engine;
pub mod fleet;
pub mod fleet_rigid;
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

/// A system under test, stepping at a fixed `dt`.
pub trait Plant {
    /// The current time.
    fn time(&self) -> f64;
    /// The body's true pose and twist now.
    fn body(&self) -> Kinematics;
    /// Every obstacle's true pose and twist now, in world order.
    fn obstacles(&self, out: &mut [Kinematics]);
    /// Number of loose debris bodies.
    fn debris_count(&self) -> usize {
        0
    }
    /// Debris poses now (none by default).
    fn debris(&self, _out: &mut [Kinematics]) {}
    /// Which obstacles the engine itself reports as touching the body (`dist <= 0`).
    fn engine_contacts(&self, out: &mut [bool]) {
        out.fill(false);
    }
    /// Holds `input` (and `torque`) over one step and advances time by `dt`.
    fn step(&mut self, input: Vector2<f64>, torque: f64) -> Result<Applied, PlantError>;
}
