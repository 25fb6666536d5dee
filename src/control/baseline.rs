//! Baselines the testbed compares VCZ-CBF against (issue: the judge must catch them).
//!
//! - [`NominalController`]: goal seeking with no barrier at all.
//! - [`ModelCbfController`]: a CBF-QP on an *assumed* model — a unit-mass double integrator
//!   without friction for force-driven plants, `x' = u` for first-order ones — and no zone.
//!   It is what a model-based CBF does when the model is wrong.

use super::qp::{CbfQp, Constraint, QpConfig, QpError, QpSolver};
use super::vcz::nominal_velocity;
use super::{Action, Controller, Observation, QpStatus};
use nalgebra::{Matrix2, Vector2};

/// What order the plant is, as far as a baseline assumes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Order {
    /// `u` is a velocity-like input; `sign` is the known sign of `g`.
    First {
        /// Sign (and scale) applied to the velocity command.
        gain: f64,
    },
    /// `u` is a force; `velocity_gain` turns a velocity error into a force.
    Second {
        /// N per m/s.
        velocity_gain: f64,
    },
}

/// Shared settings of the baselines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaselineConfig {
    /// `b_R`.
    pub target: Vector2<f64>,
    /// `(gain, max_speed)` of the goal-seeking velocity.
    pub nominal: (f64, f64),
    /// Plant order the baseline assumes.
    pub order: Order,
    /// CBF class-K gain (the world's `alpha_avoid`).
    pub alpha: f64,
}

impl BaselineConfig {
    /// The goal-seeking input at this observation.
    fn goal(&self, obs: &Observation) -> Vector2<f64> {
        let (k, vmax) = self.nominal;
        let v_ref = nominal_velocity(k, vmax, self.target, obs.position);
        match self.order {
            Order::First { gain } => v_ref * gain,
            Order::Second { velocity_gain } => (v_ref - obs.velocity) * velocity_gain,
        }
    }
}

/// Goal seeking with no barrier.
pub struct NominalController {
    config: BaselineConfig,
}

impl NominalController {
    /// A nominal controller.
    pub fn new(config: BaselineConfig) -> Self {
        NominalController { config }
    }
}

impl Controller for NominalController {
    fn as_send(&mut self) -> Option<&mut (dyn Controller + Send)> {
        Some(self)
    }

    fn act(&mut self, obs: &Observation) -> Action {
        Action {
            input: self.config.goal(obs),
            zone_center: obs.position,
            qp_status: QpStatus::None,
            ..Action::default()
        }
    }
}

/// A CBF-QP on an assumed model, with no confinement.
pub struct ModelCbfController {
    config: BaselineConfig,
    qp: CbfQp,
    rows: Vec<Constraint>,
    last: Vector2<f64>,
}

impl ModelCbfController {
    /// Sized for `obstacles` avoid constraints.
    pub fn new(config: BaselineConfig, obstacles: usize) -> Result<Self, QpError> {
        Ok(ModelCbfController {
            config,
            qp: CbfQp::new(
                obstacles,
                QpConfig {
                    cost: Matrix2::identity(),
                    slack_penalty: 1e6,
                    speed_limit: None,
                    solver: QpSolver::Auto,
                },
            )?,
            rows: vec![Constraint::default(); obstacles],
            last: Vector2::zeros(),
        })
    }
}

impl Controller for ModelCbfController {
    fn as_send(&mut self) -> Option<&mut (dyn Controller + Send)> {
        Some(self)
    }

    fn act(&mut self, obs: &Observation) -> Action {
        let a = self.config.alpha;
        let (x, v) = (obs.position, obs.velocity);
        for (row, o) in self.rows.iter_mut().zip(obs.obstacles) {
            if o.hidden {
                *row = Constraint::vacuous();
                continue;
            }
            let d = x - o.center;
            let h = d.norm_squared() - o.radius * o.radius;
            *row = match self.config.order {
                // x' = gain^-1 u assumed: dh/dt = 2 d.(u/gain - b').
                Order::First { gain } => Constraint {
                    coef: 2.0 * d / gain,
                    offset: -2.0 * d.dot(&o.velocity) + a * h,
                },
                // x'' = F (unit mass, no friction): exponential CBF of relative degree 2,
                // h'' + 2a h' + a^2 h >= 0 with h'' = 2|v - b'|^2 + 2 d.F (b'' taken as 0).
                Order::Second { .. } => {
                    let rel = v - o.velocity;
                    let h_dot = 2.0 * d.dot(&rel);
                    Constraint {
                        coef: 2.0 * d,
                        offset: 2.0 * rel.norm_squared() + 2.0 * a * h_dot + a * a * h,
                    }
                }
            };
        }
        let goal = self.config.goal(obs);
        let sol = self
            .qp
            .solve(&self.rows, &Constraint::vacuous(), goal, self.last);
        if !sol.status.is_failure() {
            self.last = sol.input;
        }
        Action {
            input: sol.input,
            zone_center: obs.position,
            qp_status: sol.status,
            qp_path: sol.path,
            qp_rows: sol.rows,
            ..Action::default()
        }
    }
}
