//! clarabel's retry for a stalled CBF-QP solve (paper eq. 9), built once and reused.
//!
//! The reused solver runs without equilibration (its scaling would go stale as the data
//! change: api.md C6) and stalls on about one problem in 1500. That problem is solved again
//! equilibrated on its own data, as a fresh solver would: this second solver, built once with
//! equilibration on, is reset to identity scaling, given the raw data, and re-equilibrated in
//! place (clarabel's own Ruiz pass, `ProblemData::equilibrate`, which works in the scaling's
//! own vectors). The scaled values then reach its KKT system through the update calls under
//! identity scaling, and the scaling is put back for unscaling the answer. So the solver sees
//! exactly the scaled problem a fresh one would, with nothing allocated (`tests/qp_alloc.rs`).

use super::{QpError, settings};
use clarabel::algebra::CscMatrix;
use clarabel::solver::traits::ProblemData;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

/// The equilibrated retry solver and its scratch, sized once for `rows` rows.
pub struct Retry {
    solver: DefaultSolver<f64>,
    settings: DefaultSettings<f64>,
    p: Vec<f64>,
    d: Vec<f64>,
    e: Vec<f64>,
    scaled: (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>),
}

impl Retry {
    /// For the cost `p` (upper triangle) and `rows` dense rows on three variables.
    pub fn new(p: &CscMatrix<f64>, rows: usize) -> Result<Retry, QpError> {
        let a = CscMatrix::new(
            rows,
            3,
            vec![0, rows, 2 * rows, 3 * rows],
            (0..3).flat_map(|_| 0..rows).collect(),
            vec![1.0; 3 * rows],
        );
        let settings = settings(true)?;
        let solver = DefaultSolver::new(
            p,
            &[0.0; 3],
            &a,
            &vec![1.0; rows],
            &[NonnegativeConeT(rows)],
            settings.clone(),
        )
        .map_err(|e| QpError::Setup(e.to_string()))?;
        Ok(Retry {
            solver,
            settings,
            p: p.nzval.clone(),
            d: vec![1.0; 3],
            e: vec![1.0; rows],
            scaled: (
                vec![0.0; p.nzval.len()],
                vec![0.0; 3 * rows],
                vec![0.0; 3],
                vec![0.0; rows],
            ),
        })
    }

    /// Solves `min 1/2 x^T P x + q^T x` subject to `a x <= b` (column-major, clarabel's
    /// form) equilibrated on this data; the status, the answer and the iterations taken.
    pub fn solve(&mut self, a: &[f64], b: &[f64], q: &[f64]) -> (SolverStatus, [f64; 3], u32) {
        if self.equilibrate(a, b, q).is_err() {
            return (SolverStatus::NumericalError, [0.0; 3], 0);
        }
        self.solver.solve();
        let x = &self.solver.solution.x;
        (
            self.solver.solution.status,
            [x[0], x[1], x[2]],
            self.solver.info.iterations,
        )
    }

    /// Loads the raw data, equilibrates it in place and hands the scaled values to the KKT
    /// system (see the module text).
    fn equilibrate(&mut self, a: &[f64], b: &[f64], q: &[f64]) -> Result<(), ()> {
        let data = &mut self.solver.data;
        identity(&mut data.equilibration);
        data.P.nzval.copy_from_slice(&self.p);
        data.A.nzval.copy_from_slice(a);
        data.q.copy_from_slice(q);
        data.b.copy_from_slice(b);
        data.equilibrate(&self.solver.cones, &self.settings);
        let eq = &mut data.equilibration;
        self.d.copy_from_slice(&eq.d);
        self.e.copy_from_slice(&eq.e);
        let c = eq.c;
        let (sp, sa, sq, sb) = &mut self.scaled;
        sp.copy_from_slice(&data.P.nzval);
        sa.copy_from_slice(&data.A.nzval);
        sq.copy_from_slice(&data.q);
        sb.copy_from_slice(&data.b);
        identity(&mut data.equilibration);
        let s = &mut self.solver;
        s.update_P(sp)
            .and_then(|_| s.update_A(sa))
            .and_then(|_| s.update_q(sq))
            .and_then(|_| s.update_b(sb))
            .map_err(|_| ())?;
        let eq = &mut s.data.equilibration;
        eq.d.copy_from_slice(&self.d);
        eq.e.copy_from_slice(&self.e);
        for (inv, v) in eq.dinv.iter_mut().zip(&self.d) {
            *inv = 1.0 / v;
        }
        for (inv, v) in eq.einv.iter_mut().zip(&self.e) {
            *inv = 1.0 / v;
        }
        eq.c = c;
        Ok(())
    }
}

/// Identity scaling (what a fresh solver starts its Ruiz pass from).
fn identity(eq: &mut clarabel::solver::DefaultEquilibrationData<f64>) {
    eq.d.fill(1.0);
    eq.dinv.fill(1.0);
    eq.e.fill(1.0);
    eq.einv.fill(1.0);
    eq.c = 1.0;
}
