//! The referee's second opinion at extreme scales: clarabel on the problem rescaled to unit size.

use super::Problem;
use nalgebra::Vector2;
use vcz::control::qp::{CbfQp, Constraint, QpConfig, QpSolution, QpSolver};

/// clarabel alone on `p` with the input scaled by `1 / sigma`, `sigma` the size of `u_nom`,
/// the box and the rows' offsets; the answer scaled back by `sigma`.
pub fn rescaled(p: &Problem) -> (QpSolution, f64) {
    let q = &p.qp;
    let sigma = q
        .avoid
        .iter()
        .map(|c| c.offset.abs() / c.coef.norm().max(1e-300))
        .chain([q.nominal.amax(), p.config.speed_limit.unwrap_or(0.0)])
        .fold(f64::MIN_POSITIVE, f64::max);
    let avoid: Vec<Constraint> = q
        .avoid
        .iter()
        .map(|c| Constraint {
            coef: c.coef,
            offset: c.offset / sigma,
        })
        .collect();
    let reach = Constraint {
        coef: q.reach.coef,
        offset: q.reach.offset / sigma,
    };
    let config = QpConfig {
        speed_limit: p.config.speed_limit.map(|m| m / sigma),
        solver: QpSolver::Clarabel,
        ..p.config
    };
    let mut qp = CbfQp::new(avoid.len(), config).expect("solver");
    let mut sol = qp.solve(&avoid, &reach, q.nominal / sigma, Vector2::zeros());
    sol.input *= sigma;
    (sol, sigma)
}
