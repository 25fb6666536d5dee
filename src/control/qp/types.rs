//! The CBF-QP's data types: configuration, rows, answers (paper eq. 9).

use super::super::barrier::Barrier;
use super::super::{QpPath, QpStatus};
use nalgebra::{Matrix2, Vector2};

/// Errors of the QP layer: only construction can fail; solves report a [`QpStatus`].
#[derive(Debug, thiserror::Error)]
pub enum QpError {
    /// Clarabel refused the problem data.
    #[error("the CBF-QP could not be set up: {0}")]
    Setup(String),
}

/// The QP's fixed parts for one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QpConfig {
    /// `H` (symmetric positive definite).
    pub cost: Matrix2<f64>,
    /// `p`, the slack's quadratic cost.
    pub slack_penalty: f64,
    /// Optional box on each component of `u_c`.
    pub speed_limit: Option<f64>,
    /// Which solvers may answer.
    pub solver: QpSolver,
}

/// Which solvers the QP may use (the answer is the same optimum either way, to tolerance).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum QpSolver {
    /// The exact active-set path first, clarabel for what it cannot decide.
    #[default]
    Auto,
    /// clarabel for every constrained sample (the referee, and the old behaviour).
    Clarabel,
}

/// One affine constraint `coef . u + offset >= 0` on the QP's input.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Constraint {
    /// Coefficient of `u`.
    pub coef: Vector2<f64>,
    /// Everything else.
    pub offset: f64,
}

impl Constraint {
    /// The CBF condition `dh/dc u + dh/dt + alpha h >= 0` for single-integrator virtual
    /// dynamics (paper eq. 9 with `f_c = 0`, `g_c = I`).
    pub fn cbf(h: &Barrier, alpha: f64) -> Constraint {
        Constraint {
            coef: h.gradient,
            offset: h.time_derivative + alpha * h.value,
        }
    }

    /// A constraint every input meets (for controllers without a reach barrier).
    pub fn vacuous() -> Constraint {
        Constraint {
            coef: Vector2::zeros(),
            offset: 1.0,
        }
    }
}

/// The solution of one sample's QP.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QpSolution {
    /// `u_c` (from the QP, or the caller's fallback when the status is a failure).
    pub input: Vector2<f64>,
    /// Reach slack actually used: how far `u_c` falls short of the un-relaxed reach condition
    /// (0 when the shortfall is within [`SLACK_TOLERANCE`], the solver's residue).
    pub slack: f64,
    /// How the solve ended.
    pub status: QpStatus,
    /// Which path answered.
    pub path: QpPath,
    /// Rows the answering solver saw: 0 for the unconstrained minimum, the working set when
    /// screening answered, every row otherwise (issue #12: how much screening kept).
    pub rows: usize,
}

/// One sample's QP data, as [`CbfQp::solve`](super::CbfQp::solve) received it (see [`CbfQp::capture`](super::CbfQp::capture)).
#[derive(Clone, Debug, PartialEq)]
pub struct CapturedQp {
    /// The avoid rows.
    pub avoid: Vec<Constraint>,
    /// The reach row.
    pub reach: Constraint,
    /// `u_nom`.
    pub nominal: Vector2<f64>,
}

/// Relative size below which a reach shortfall is solver residue, not slack.
pub const SLACK_TOLERANCE: f64 = 1e-6;
