//! Infeasibility on the working set: a subset of the CBF-QP's rows (paper eq. 9) that admits
//! no input proves the whole problem infeasible, since adding rows only shrinks the feasible
//! set. When the exact path cannot decide a screened working set (infeasible or degenerate),
//! clarabel is asked on those at most [`MAX_ROWS`] rows first, padded with the vacuous row
//! `0 . x <= 1`; only a clear `PrimalInfeasible` is taken, anything else goes to clarabel on
//! every row.

use super::super::exact::MAX_ROWS;
use super::{QpError, settings};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

/// A reused clarabel solver of [`MAX_ROWS`] rows.
pub struct SmallClarabel {
    solver: DefaultSolver<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    q: Vec<f64>,
}

impl SmallClarabel {
    /// For the cost `p` (the caller's, upper triangle).
    pub fn new(p: &CscMatrix<f64>) -> Result<SmallClarabel, QpError> {
        let m = MAX_ROWS;
        let a = CscMatrix::new(
            m,
            3,
            vec![0, m, 2 * m, 3 * m],
            (0..3).flat_map(|_| 0..m).collect(),
            vec![1.0; 3 * m],
        );
        let solver = DefaultSolver::new(
            p,
            &[0.0; 3],
            &a,
            &vec![1.0; m],
            &[NonnegativeConeT(m)],
            settings(false)?,
        )
        .map_err(|e| QpError::Setup(e.to_string()))?;
        Ok(SmallClarabel {
            solver,
            a: vec![0.0; 3 * m],
            b: vec![1.0; m],
            q: vec![0.0; 3],
        })
    }

    /// Whether clarabel finds the `n` rows held column-major in `a`, `b` (clarabel's form
    /// `a x <= b`) infeasible, with the cost's linear term `q`; `false` when in doubt.
    pub fn infeasible(&mut self, a: &[f64], b: &[f64], n: usize, q: &[f64]) -> bool {
        let m = MAX_ROWS;
        for k in 0..m {
            for col in 0..3 {
                self.a[col * m + k] = if k < n { a[col * n + k] } else { 0.0 };
            }
            self.b[k] = if k < n { b[k] } else { 1.0 };
        }
        self.q.copy_from_slice(q);
        let loaded = self
            .solver
            .update_q(&self.q)
            .and_then(|_| self.solver.update_A(&self.a))
            .and_then(|_| self.solver.update_b(&self.b));
        if loaded.is_err() {
            return false;
        }
        self.solver.solve();
        self.solver.solution.status == SolverStatus::PrimalInfeasible
    }
}
