//! The CBF-QP (paper eq. 9) on clarabel, one reused solver per run.
//!
//! Variables `(u_c, s)`: `min 1/2 u^T H u + F^T u + 1/2 p s^2` subject to, for single-integrator
//! virtual dynamics (`f_c = 0`, `g_c = I`),
//! - avoid `j`: `dh_j/dc u + dh_j/dt + alpha_a h_j >= 0` (never relaxed),
//! - reach: `dh_d/dc u + dh_d/dt + alpha_d h_d + s >= 0`, `s >= 0`,
//! - optionally `|u_i| <= u_max`.
//!
//! In clarabel's form `A x + z = b, z >= 0` each row is `-(row) x <= rhs`. The constraint matrix
//! keeps a fixed dense pattern so that `update_A` writes in place; rows are scaled to unit norm,
//! which changes no feasible set but keeps the interior-point method well conditioned.
//!
//! Under [`QpSolver::Auto`] a sample whose unconstrained minimum is infeasible goes first to the
//! exact active-set path ([`super::exact`]); clarabel gets what it cannot decide (degenerate
//! sets, infeasibility). Past [`MAX_ROWS`] rows the exact path works on a screened subset and
//! checks the rest (`screen`); a working set it cannot decide has its hard rows decided in the
//! input plane (`plane`), and only the band that leaves goes to clarabel. [`QpSolution::path`]
//! says who answered (`Exact` for a plane proof of infeasibility).

use super::exact::{ExactQp, MAX_ROWS};
use super::{QpPath, QpStatus};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus,
};
use nalgebra::{Vector2, Vector3};

mod grow;
mod plane;
mod retry;
mod screen;
mod screened;
mod small;
mod types;
use grow::dense_solver;
use retry::Retry;
pub use screen::{ROUNDS as SCREEN_ROUNDS, START as SCREEN_START, ScreenStats};
use screened::{Screened, ScreenedQp};
pub use types::{CapturedQp, Constraint, QpConfig, QpError, QpSolution, QpSolver, SLACK_TOLERANCE};

/// Rows the exact path takes on (see [`super::exact`]).
pub const EXACT_ROW_BUDGET: usize = MAX_ROWS;

/// A CBF-QP solver reused every sample, sized for its avoid rows: a sample with more rows than
/// before grows it (clarabel's two solvers by half at least, so growth is amortised), fewer
/// rows leave the room in place.
pub struct CbfQp {
    /// Boxed, as `retry`: clarabel's solvers are kilobytes that most samples never touch, and
    /// inline they spread the fields every sample reads over many cache lines (issue #28).
    solver: Box<DefaultSolver<f64>>,
    /// Rows clarabel's solvers were built for (at least `rows`; the rest padded vacuous).
    capacity: usize,
    /// The padded copy of `a`, `b` clarabel gets when `capacity > rows`.
    padded: (Vec<f64>, Vec<f64>),
    config: QpConfig,
    obstacles: usize,
    rows: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    q: Vec<f64>,
    fast_path: usize,
    iterations: u64,
    rescues: usize,
    p: CscMatrix<f64>,
    retry: Box<Retry>,
    /// Boxed for the same reason: its fixed arrays (2 kB of Gram matrix) sit apart.
    exact: Option<Box<ExactQp>>,
    screen: Option<ScreenedQp>,
    captured: Option<Vec<CapturedQp>>,
}

impl CbfQp {
    /// Builds the solver for `obstacles` avoid constraints.
    pub fn new(obstacles: usize, config: QpConfig) -> Result<CbfQp, QpError> {
        let rows = obstacles + 2 + if config.speed_limit.is_some() { 4 } else { 0 };
        let h = config.cost;
        let p = CscMatrix::new(
            3,
            3,
            vec![0, 1, 3, 4],
            vec![0, 0, 1, 2],
            vec![h[(0, 0)], h[(0, 1)], h[(1, 1)], config.slack_penalty],
        );
        let mut qp = CbfQp {
            solver: Box::new(dense_solver(&p, rows)?),
            capacity: rows,
            padded: (Vec::new(), Vec::new()),
            config,
            obstacles,
            rows,
            a: vec![0.0; 3 * rows],
            b: vec![0.0; rows],
            q: vec![0.0; 3],
            fast_path: 0,
            iterations: 0,
            rescues: 0,
            retry: Box::new(Retry::new(&p, rows)?),
            p,
            exact: match config.solver {
                QpSolver::Auto => ExactQp::new(config.cost, config.slack_penalty).map(Box::new),
                QpSolver::Clarabel => None,
            },
            screen: None,
            captured: None,
        };
        if config.solver == QpSolver::Auto && rows > MAX_ROWS {
            let limit = qp.config.speed_limit;
            qp.screen = Some(ScreenedQp::new(obstacles, limit, &qp.p)?);
        }
        if !qp.solver.is_data_update_allowed() {
            return Err(QpError::Setup(
                "clarabel does not allow data updates".into(),
            ));
        }
        qp.set_fixed();
        Ok(qp)
    }

    /// Number of avoid constraints this solver was sized for.
    pub fn obstacles(&self) -> usize {
        self.obstacles
    }

    /// The fixed configuration.
    pub fn config(&self) -> &QpConfig {
        &self.config
    }

    /// Solves that the reused solver could not finish and the equilibrated retry solved again.
    pub fn rescue_count(&self) -> usize {
        self.rescues
    }

    /// Interior-point iterations taken by clarabel, summed over every solve so far.
    pub fn iterations(&self) -> u64 {
        self.iterations
    }

    /// What screening did so far (zero unless the auto path has more than [`MAX_ROWS`] rows).
    pub fn screen_stats(&self) -> ScreenStats {
        self.screen
            .as_ref()
            .map_or_else(ScreenStats::default, ScreenedQp::stats)
    }

    /// Samples answered by the unconstrained minimum without calling clarabel.
    pub fn fast_path_count(&self) -> usize {
        self.fast_path
    }

    /// Whether the input `u` with zero slack meets every row `a x <= b` exactly (the slack's
    /// column then adds nothing).
    fn satisfied_by(&self, u: Vector2<f64>) -> bool {
        (0..self.rows).all(|i| self.a[i] * u.x + self.a[self.rows + i] * u.y <= self.b[i])
    }

    /// Writes row `i` as `coef . x <= rhs`, scaled to unit norm.
    fn set_row(&mut self, i: usize, coef: [f64; 3], rhs: f64) {
        let n = (coef[0] * coef[0] + coef[1] * coef[1] + coef[2] * coef[2]).sqrt();
        let s = if n > 1e-12 { 1.0 / n } else { 1.0 };
        for (col, c) in coef.iter().enumerate() {
            self.a[col * self.rows + i] = c * s;
        }
        self.b[i] = rhs * s;
    }

    /// Keeps a copy of every problem solved from now on (`true`), or stops (`false`). For
    /// referees that replay a run's QPs; it allocates per sample, so runs leave it off.
    pub fn capture(&mut self, on: bool) {
        self.captured = on.then(Vec::new);
    }

    /// The problems captured so far (emptying the store).
    pub fn take_captured(&mut self) -> Vec<CapturedQp> {
        self.captured
            .as_mut()
            .map(std::mem::take)
            .unwrap_or_default()
    }

    /// Sum of the exact path's KKT multipliers at its last answer (unit rows): the size of
    /// the dual, which bounds how far a solver's residue can move the cost.
    pub fn exact_multiplier_sum(&self) -> f64 {
        self.exact.as_ref().map_or(0.0, |e| e.multiplier_sum())
    }

    /// Solves for `u` given this sample's hard constraints, the soft reach constraint and the
    /// nominal input (`F = -H u_nom`). On infeasibility or failure the solution carries
    /// `fallback` and says so in its status.
    // About 80 lines on purpose: the per-sample hot path, read top to bottom in the order the
    // solvers are tried (unconstrained, exact, screened, clarabel).
    pub fn solve(
        &mut self,
        avoid: &[Constraint],
        reach: &Constraint,
        nominal: Vector2<f64>,
        fallback: Vector2<f64>,
    ) -> QpSolution {
        if avoid.len() != self.obstacles {
            self.resize(avoid.len());
        }
        if let Some(store) = self.captured.as_mut() {
            store.push(CapturedQp {
                avoid: avoid.to_vec(),
                reach: *reach,
                nominal,
            });
        }
        let all = self.rows;
        let fail = |status, path, rows| QpSolution {
            input: fallback,
            slack: 0.0,
            status,
            path,
            rows,
        };
        if !self.load(avoid, reach, nominal) {
            return fail(QpStatus::Failed, QpPath::None, 0);
        }
        // The objective's unconstrained minimum is (u_nom, 0). When it meets every constraint it
        // is the QP's exact solution, and no solver has anything to add.
        if self.satisfied_by(nominal) {
            self.fast_path += 1;
            return QpSolution {
                input: nominal,
                slack: 0.0,
                status: QpStatus::Solved,
                path: QpPath::Unconstrained,
                rows: 0,
            };
        }
        if let Some(exact) = self.exact.as_mut() {
            let x0 = Vector3::new(nominal.x, nominal.y, 0.0);
            let data = (&self.a[..], &self.b[..], self.rows);
            let screen = self.screen.as_mut().filter(|_| self.rows > MAX_ROWS);
            let answer = match screen {
                None => exact
                    .solve(data.0, data.1, self.rows, x0)
                    .ok()
                    .map(|x| (x, all)),
                Some(screened) => match screened.solve(exact, data, self.obstacles, x0, &self.q) {
                    Screened::Solved(x, rows) => Some((x, rows)),
                    Screened::Infeasible(path, rows) => {
                        return fail(QpStatus::Infeasible, path, rows);
                    }
                    Screened::HandedOn => None,
                },
            };
            if let Some((x, rows)) = answer {
                let input = Vector2::new(x.x, x.y);
                return self.finish(input, (QpStatus::Solved, QpPath::Exact, rows), reach);
            }
        }
        let (status, x) = self.solve_clarabel();
        let status = match status {
            SolverStatus::Solved => QpStatus::Solved,
            SolverStatus::AlmostSolved => QpStatus::Inaccurate,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return fail(QpStatus::Infeasible, QpPath::Clarabel, all);
            }
            _ => return fail(QpStatus::Failed, QpPath::Clarabel, all),
        };
        self.finish(
            Vector2::new(x[0], x[1]),
            (status, QpPath::Clarabel, all),
            reach,
        )
    }

    /// Writes the sample's rows and cost into the solver's data; `false` when any is not finite.
    fn load(&mut self, avoid: &[Constraint], reach: &Constraint, nominal: Vector2<f64>) -> bool {
        for (j, c) in avoid.iter().enumerate() {
            self.set_row(j, [-c.coef.x, -c.coef.y, 0.0], c.offset);
        }
        self.set_row(
            self.obstacles,
            [-reach.coef.x, -reach.coef.y, -1.0],
            reach.offset,
        );
        let f = -(self.config.cost * nominal);
        self.q[0] = f.x;
        self.q[1] = f.y;
        // A branch-free fold over each slice (a chained `all` was 1.6 % of a 256-body run).
        let finite = |v: &[f64]| v.iter().fold(true, |ok, x| ok & x.is_finite());
        finite(&self.b) & finite(&self.a) & finite(&self.q)
    }

    /// clarabel on the loaded data, with the equilibrated retry when the reused solver stalls.
    fn solve_clarabel(&mut self) -> (SolverStatus, [f64; 3]) {
        if self.capacity < self.rows && self.grow_clarabel().is_err() {
            return (SolverStatus::NumericalError, [0.0; 3]);
        }
        self.pad();
        let (a, b) = if self.capacity == self.rows {
            (&self.a, &self.b)
        } else {
            (&self.padded.0, &self.padded.1)
        };
        // clarabel's copy of the data is refreshed only here, when it is asked.
        let updated = self
            .solver
            .update_q(&self.q)
            .and_then(|_| self.solver.update_A(a))
            .and_then(|_| self.solver.update_b(b));
        if updated.is_err() {
            return (SolverStatus::NumericalError, [0.0; 3]);
        }
        self.solver.solve();
        self.iterations += u64::from(self.solver.info.iterations);
        let sol = &self.solver.solution;
        let (mut status, mut x) = (sol.status, [sol.x[0], sol.x[1], sol.x[2]]);
        if !matches!(
            status,
            SolverStatus::Solved
                | SolverStatus::AlmostSolved
                | SolverStatus::PrimalInfeasible
                | SolverStatus::AlmostPrimalInfeasible
        ) {
            // Without equilibration the reused solver stalls on about one problem in 1500
            // (MaxIterations, InsufficientProgress). Solve that one again equilibrated on its
            // own data, on the second solver kept for it (`retry`).
            self.rescues += 1;
            let (a, b) = if self.capacity == self.rows {
                (&self.a[..], &self.b[..])
            } else {
                (&self.padded.0[..], &self.padded.1[..])
            };
            let (st, sol, iterations) = self.retry.solve(a, b, &self.q);
            self.iterations += u64::from(iterations);
            (status, x) = (st, sol);
        }
        (status, x)
    }

    /// The answer with its reported slack: how far `input` falls short of the un-relaxed
    /// reach condition, ignoring residue at the solver's tolerance.
    fn finish(
        &self,
        input: Vector2<f64>,
        (status, path, rows): (QpStatus, QpPath, usize),
        reach: &Constraint,
    ) -> QpSolution {
        let shortfall = -(reach.coef.dot(&input) + reach.offset);
        let slack = if shortfall > SLACK_TOLERANCE * (1.0 + reach.coef.norm() + reach.offset.abs())
        {
            shortfall
        } else {
            0.0
        };
        QpSolution {
            input,
            slack,
            status,
            path,
            rows,
        }
    }
}

/// Equilibration off for the reused solver (its scaling would go stale as the data change,
/// api.md C6, and small well-scaled problems solve faster without it); on for a rescue.
fn settings(equilibrate: bool) -> Result<DefaultSettings<f64>, QpError> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        .tol_gap_abs(1e-8)
        .tol_gap_rel(1e-8)
        .tol_feas(1e-8)
        .presolve_enable(false)
        .equilibrate_enable(equilibrate)
        .input_sparse_dropzeros(false)
        .build()
        .map_err(|e| QpError::Setup(e.to_string()))
}
