//! The CBF-QP (`vcz::control::qp::CbfQp`) against an exact brute-force active-set solution of
//! the same QP.
//!
//! The QP in the variables `x = (u1, u2, s)`:
//!
//! ```text
//! min 1/2 u^T H u - (H u_nom)^T u + 1/2 p s^2
//! s.t. a_j . u + o_j >= 0            (avoid, hard)
//!      a_r . u + o_r + s >= 0        (reach, with slack)
//!      s >= 0
//!      -m <= u_i <= m                (optional speed limit)
//! ```
//!
//! The objective is strictly convex (`H` SPD, `p > 0`), so the optimum is unique, and by
//! Caratheodory it satisfies the KKT conditions with multipliers on a linearly independent set
//! of at most 3 active constraints. The brute force enumerates every such set, solves the KKT
//! equalities, keeps the primal-feasible, dual-nonnegative candidates and takes the best. No
//! candidate at all means the QP is infeasible.

use nalgebra::{DMatrix, DVector, Matrix2, Rotation2, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vcz::control::barrier;
use vcz::control::qp::{CbfQp, Constraint, QpConfig, QpSolution, QpSolver, SLACK_TOLERANCE};
use vcz::control::{QpPath, QpStatus};

/// Both ways of solving: clarabel alone, and the exact path with clarabel behind it.
const SOLVERS: [QpSolver; 2] = [QpSolver::Clarabel, QpSolver::Auto];

/// clarabel's stopping tolerances as `src/control/qp.rs` sets them (`tol_gap_abs`,
/// `tol_gap_rel`, `tol_feas`), and its defaults for the reduced ("almost solved") ones.
const GAP_TOL: f64 = 1e-8;
const FEAS_TOL: f64 = 1e-8;
const REDUCED_GAP_TOL: f64 = 5e-5;
const REDUCED_FEAS_TOL: f64 = 1e-4;

/// One instance of the QP.
#[derive(Clone, Debug)]
struct Problem {
    cost: Matrix2<f64>,
    slack_penalty: f64,
    speed_limit: Option<f64>,
    avoid: Vec<Constraint>,
    reach: Constraint,
    nominal: Vector2<f64>,
}

impl Problem {
    fn config(&self, solver: QpSolver) -> QpConfig {
        QpConfig {
            cost: self.cost,
            slack_penalty: self.slack_penalty,
            speed_limit: self.speed_limit,
            solver,
        }
    }

    /// The objective at `(u, s)`.
    fn objective(&self, u: Vector2<f64>, s: f64) -> f64 {
        let f = -(self.cost * self.nominal);
        0.5 * u.dot(&(self.cost * u)) + f.dot(&u) + 0.5 * self.slack_penalty * s * s
    }

    /// Every constraint as `g . x + g0 >= 0` over `x = (u1, u2, s)`, normalised to unit `|g|`
    /// as the solver normalises its rows (no feasible set changes; the multipliers and the
    /// residues below are then in the solver's own units).
    fn rows(&self) -> Vec<(Vector3<f64>, f64)> {
        let mut rows: Vec<(Vector3<f64>, f64)> = self
            .avoid
            .iter()
            .map(|c| (Vector3::new(c.coef.x, c.coef.y, 0.0), c.offset))
            .collect();
        rows.push((
            Vector3::new(self.reach.coef.x, self.reach.coef.y, 1.0),
            self.reach.offset,
        ));
        rows.push((Vector3::new(0.0, 0.0, 1.0), 0.0));
        if let Some(m) = self.speed_limit {
            rows.push((Vector3::new(-1.0, 0.0, 0.0), m));
            rows.push((Vector3::new(1.0, 0.0, 0.0), m));
            rows.push((Vector3::new(0.0, -1.0, 0.0), m));
            rows.push((Vector3::new(0.0, 1.0, 0.0), m));
        }
        rows.into_iter()
            .map(|(g, g0)| {
                let n = g.norm();
                (g / n, g0 / n)
            })
            .collect()
    }

    /// The same problem with every avoid offset moved by `delta |a_j|` (tightened for
    /// `delta < 0`, relaxed for `delta > 0`).
    fn shifted(&self, delta: f64) -> Problem {
        let mut p = self.clone();
        for c in &mut p.avoid {
            c.offset += delta * c.coef.norm();
        }
        p
    }
}

/// The exact optimum of a [`Problem`], by enumeration of active sets.
#[derive(Clone, Copy, Debug)]
struct Exact {
    u: Vector2<f64>,
    s: f64,
    objective: f64,
    /// Sum of the KKT multipliers (normalised rows).
    multipliers: f64,
    /// `|b|_inf + |x|_inf + |z|_inf` at the optimum: the scale of clarabel's primal residual.
    residual_scale: f64,
}

fn brute_force(p: &Problem) -> Option<Exact> {
    let rows = p.rows();
    let m = rows.len();
    let mut q = DMatrix::<f64>::zeros(3, 3);
    q.view_mut((0, 0), (2, 2)).copy_from(&p.cost);
    q[(2, 2)] = p.slack_penalty;
    let q_inv = q.clone().try_inverse().expect("H SPD and p > 0");
    let f = -(p.cost * p.nominal);
    let c = DVector::from_vec(vec![f.x, f.y, 0.0]);

    let mut subsets: Vec<Vec<usize>> = vec![vec![]];
    for i in 0..m {
        subsets.push(vec![i]);
        for j in i + 1..m {
            subsets.push(vec![i, j]);
            for k in j + 1..m {
                subsets.push(vec![i, j, k]);
            }
        }
    }

    let mut best: Option<Exact> = None;
    for active in subsets {
        let k = active.len();
        let mut g = DMatrix::<f64>::zeros(k, 3);
        let mut g0 = DVector::<f64>::zeros(k);
        for (r, &i) in active.iter().enumerate() {
            for col in 0..3 {
                g[(r, col)] = rows[i].0[col];
            }
            g0[r] = rows[i].1;
        }
        // Stationarity Q x + c - G_A^T lambda = 0 and activity G_A x + g0_A = 0 give
        // (G_A Q^-1 G_A^T) lambda = G_A Q^-1 c - g0_A, x = Q^-1 (G_A^T lambda - c).
        let mut lambda = DVector::zeros(k);
        if k > 0 {
            let s = &g * &q_inv * g.transpose();
            let eig = s.clone().symmetric_eigen().eigenvalues;
            // Exactly dependent rows (duplicates): a smaller set carries the same multipliers.
            // Nearly antiparallel rows (a thin wedge) are kept: their apex can be the optimum.
            if eig.min() <= 1e-14 * eig.max() {
                continue;
            }
            let Some(ch) = s.cholesky() else { continue };
            lambda = ch.solve(&(&g * &q_inv * &c - &g0));
            // One step of iterative refinement on the activity residual.
            let x = &q_inv * (g.transpose() * &lambda - &c);
            lambda -= ch.solve(&(&g * &x + &g0));
        }
        let x = &q_inv * (g.transpose() * &lambda - &c);
        // Rounding in x: a big slack penalty times a big slack makes G_A^T lambda large, and
        // x is a difference of such terms.
        let noise = 1e-12 * (1.0 + (g.transpose() * &lambda).norm() + c.norm()) * q_inv.norm();
        if lambda.iter().any(|&l| l < -1e-9 * (1.0 + lambda.amax())) {
            continue;
        }
        let x3 = Vector3::new(x[0], x[1], x[2]);
        if rows
            .iter()
            .any(|(gi, g0i)| gi.dot(&x3) + g0i < -(1e-9 * (1.0 + g0i.abs()) + noise))
        {
            continue;
        }
        let u = Vector2::new(x[0], x[1]);
        let s = x[2].max(0.0);
        let objective = p.objective(u, s);
        if best.is_none_or(|b| objective < b.objective) {
            let b_inf = rows.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
            let z_inf = rows.iter().map(|r| r.0.dot(&x3) + r.1).fold(0.0, f64::max);
            best = Some(Exact {
                u,
                s,
                objective,
                multipliers: lambda.iter().map(|l| l.max(0.0)).sum(),
                residual_scale: b_inf + x3.amax() + z_inf,
            });
        }
    }
    best
}

/// clarabel's guarantee for a returned solution, in the problem's units.
///
/// clarabel stops when the duality gap is below `tol_gap_abs` or below `tol_gap_rel` times
/// `max(1, |cost|)`, and the primal residual below `tol_feas * max(1, |b| + |x| + |z|)` (its
/// `res_primal`); "almost solved" uses the reduced tolerances. Write `gap` and `r` for these.
/// The returned `x` satisfies every normalised row up to `r`. For such an `x`, with the KKT
/// multipliers `lambda` of the exact optimum `x*`,
///
/// ```text
/// f(x) - f* >= grad f(x*) . (x - x*) + mu/2 |x - x*|^2 >= -r sum(lambda) + mu/2 |x - x*|^2
/// ```
///
/// (`mu` the smallest eigenvalue of `diag(H, p)`), and `f(x) - f* <= gap + r sum(lambda)`
/// (the dual bound is off by at most the same residue). Hence
/// `|x - x*| <= sqrt(2 (gap + 2 r sum(lambda)) / mu)`. This is a bound the solver must meet,
/// not a measured error; interior-point answers are usually far closer (see
/// `typical_error_is_small`). Near-degenerate problems are where it matters: there the error
/// grows like the square root of the tolerance (the notes measured 5e-5 at 1e-8).
struct Guarantee {
    /// Bound on `|u - u*|`.
    u: f64,
    /// Bound on each row's violation (normalised rows).
    residual: f64,
}

fn guarantee(p: &Problem, exact: &Exact, status: QpStatus) -> Guarantee {
    let (gap_tol, feas_tol) = match status {
        QpStatus::Inaccurate => (REDUCED_GAP_TOL, REDUCED_FEAS_TOL),
        _ => (GAP_TOL, FEAS_TOL),
    };
    let mu = p.cost.symmetric_eigenvalues().min().min(p.slack_penalty);
    let gap = gap_tol * exact.objective.abs().max(1.0);
    let residual = feas_tol * exact.residual_scale.max(1.0);
    Guarantee {
        // The 1e-9 floor covers the brute force's own rounding.
        u: (2.0 * (gap + 2.0 * residual * exact.multipliers) / mu).sqrt() + 1e-9,
        residual,
    }
}

fn random_cost(rng: &mut ChaCha8Rng) -> Matrix2<f64> {
    // H = R diag(l1, l2) R^T with eigenvalues in [0.2, 5]: SPD with condition number <= 25.
    let r = Rotation2::new(rng.random_range(0.0..std::f64::consts::PI)).into_inner();
    let l = Matrix2::from_diagonal(&Vector2::new(
        rng.random_range(0.2..5.0),
        rng.random_range(0.2..5.0),
    ));
    let h = r * l * r.transpose();
    (h + h.transpose()) / 2.0
}

fn random_direction(rng: &mut ChaCha8Rng) -> Vector2<f64> {
    let a = rng.random_range(0.0..std::f64::consts::TAU);
    Vector2::new(a.cos(), a.sin())
}

/// A coefficient vector with a size spread over three decades, as barrier gradients are
/// (`2 |c - b_j|` ranges from centimetres to tens of metres).
fn random_coef(rng: &mut ChaCha8Rng) -> Vector2<f64> {
    random_direction(rng) * 10f64.powf(rng.random_range(-1.0..2.0))
}

fn random_config(rng: &mut ChaCha8Rng) -> (Matrix2<f64>, f64, Option<f64>) {
    let cost = random_cost(rng);
    let slack_penalty = 10f64.powf(rng.random_range(0.0..4.0));
    let speed_limit = rng.random_bool(0.5).then(|| rng.random_range(0.5..5.0));
    (cost, slack_penalty, speed_limit)
}

/// The reach row: within +-3 of being met at `u0`, so the slack is sometimes used, at the
/// loop's scale (near the target the shortfall is `2 r_rf |r_r'|`, about 1.5 for the paper).
fn random_reach(rng: &mut ChaCha8Rng, u0: Vector2<f64>) -> Constraint {
    let coef = random_coef(rng);
    Constraint {
        coef,
        offset: -coef.dot(&u0) + rng.random_range(-3.0..3.0),
    }
}

/// A problem made feasible by construction: every avoid constraint holds at a planted point
/// `u0` (inside the speed box), with a margin that is often near zero so that constraints are
/// active at the optimum. A few rows are duplicated or nearly parallel (two obstacles seen
/// from the same side), the degenerate case for an active-set method.
fn planted_problem(
    rng: &mut ChaCha8Rng,
    n: usize,
    config: (Matrix2<f64>, f64, Option<f64>),
) -> Problem {
    let (cost, slack_penalty, speed_limit) = config;
    let box_m = speed_limit.unwrap_or(4.0);
    let u0 = Vector2::new(
        rng.random_range(-0.9..0.9) * box_m,
        rng.random_range(-0.9..0.9) * box_m,
    );
    let mut avoid: Vec<Constraint> = Vec::with_capacity(n);
    for j in 0..n {
        let coef = if j > 0 && rng.random_bool(0.1) {
            let prev: Constraint = avoid[rng.random_range(0..j)];
            if rng.random_bool(0.5) {
                avoid.push(prev);
                continue;
            }
            Rotation2::new(rng.random_range(-1e-3..1e-3)) * prev.coef
        } else {
            random_coef(rng)
        };
        let margin = coef.norm() * rng.random_range(0.0f64..1.0).powi(3) * box_m;
        avoid.push(Constraint {
            coef,
            offset: -coef.dot(&u0) + margin,
        });
    }
    // The nominal velocity is usually outside the feasible set, so the QP has work to do.
    let nominal = u0 + random_direction(rng) * rng.random_range(0.0..4.0);
    Problem {
        cost,
        slack_penalty,
        speed_limit,
        avoid,
        reach: random_reach(rng, u0),
        nominal,
    }
}

/// A problem with no planted point: random half-planes that may or may not intersect.
fn wild_problem(
    rng: &mut ChaCha8Rng,
    n: usize,
    config: (Matrix2<f64>, f64, Option<f64>),
) -> Problem {
    let (cost, slack_penalty, speed_limit) = config;
    let avoid = (0..n)
        .map(|_| {
            let coef = random_coef(rng);
            Constraint {
                coef,
                offset: coef.norm() * rng.random_range(-3.0..1.0),
            }
        })
        .collect();
    Problem {
        cost,
        slack_penalty,
        speed_limit,
        avoid,
        reach: random_reach(rng, Vector2::zeros()),
        nominal: Vector2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)),
    }
}

/// A problem as the loop builds it near the target, where the reach barrier's gradient
/// `-2 (c - b_R)` vanishes while `dh_d/dt = 2 r r' < 0`, so the slack carries the reach row
/// (`|c - b_R|` log-uniform in [1e-4, 0.5]):
/// the paper's numbers (`p = 1e4`, `H = I`, `r_rf = 0.5`, `r_r' = -1.45`, `alpha = 2 / 8`),
/// with obstacles from the avoid barrier at a few metres.
fn near_target_problem(rng: &mut ChaCha8Rng) -> Problem {
    let d = random_direction(rng) * 10f64.powf(rng.random_range(-4.0..-0.3));
    let reach = barrier::reach(
        d,
        rng.random_range(9.7..10.0),
        Vector2::zeros(),
        &barrier::ReachSchedule {
            start: 15.0,
            end: 0.5,
            horizon: 10.0,
        },
    );
    let alpha_reach = rng.random_range(0.5..8.0);
    let avoid = (0..rng.random_range(1..=4))
        .map(|_| {
            let b = d + random_direction(rng) * rng.random_range(2.5..6.0);
            let v = Vector2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            Constraint::cbf(&barrier::avoid(d, b, v, 1.5, 0.5), 2.0)
        })
        .collect();
    Problem {
        cost: Matrix2::identity(),
        slack_penalty: 1e4,
        speed_limit: None,
        avoid,
        reach: Constraint::cbf(&reach, alpha_reach),
        nominal: -d,
    }
}

/// The solver's answer must be the brute force's, within clarabel's [`guarantee`]. Returns
/// `|u - u*|`.
fn assert_matches(p: &Problem, sol: &QpSolution, exact: &Exact, what: &str) -> f64 {
    assert!(
        matches!(sol.status, QpStatus::Solved | QpStatus::Inaccurate),
        "{what}: feasible problem reported {:?}\n{p:?}",
        sol.status
    );
    let g = guarantee(p, exact, sol.status);
    let err = (sol.input - exact.u).norm();
    assert!(
        err <= g.u,
        "{what}: |u - u*| = {err:.3e} > {:.3e}; u = {:?}, u* = {:?}\n{p:?}",
        g.u,
        sol.input,
        exact.u
    );
    // The reported slack is the reach shortfall of the returned u, zeroed below the solver's
    // residue threshold; at the optimum s* is exactly that shortfall, so the two differ by at
    // most |a_r| |u - u*| plus the threshold.
    let slack_tol = p.reach.coef.norm() * g.u
        + SLACK_TOLERANCE * (1.0 + p.reach.coef.norm() + p.reach.offset.abs());
    assert!(
        (sol.slack - exact.s).abs() <= slack_tol,
        "{what}: slack {} vs exact {} (tol {slack_tol:.3e})\n{p:?}",
        sol.slack,
        exact.s
    );
    // Hard constraints hold at the returned input, up to clarabel's primal residue.
    for (j, c) in p.avoid.iter().enumerate() {
        let v = (c.coef.dot(&sol.input) + c.offset) / c.coef.norm();
        assert!(
            v >= -g.residual,
            "{what}: avoid row {j} violated by {v:.3e}\n{p:?}"
        );
    }
    if let Some(m) = p.speed_limit {
        assert!(
            sol.input.amax() <= m + g.residual,
            "{what}: speed limit {m} exceeded by {:?}",
            sol.input
        );
    }
    err
}

/// What a batch of feasible problems gave.
#[derive(Default)]
struct Batch {
    /// `|u - u*|` of every solved problem.
    errors: Vec<f64>,
    /// Feasible problems the solver reported as failed or infeasible (a fallback was used).
    refused: Vec<(usize, QpStatus)>,
    /// Solved problems clarabel only called "almost solved" (checked at its reduced tolerances).
    inaccurate: usize,
}

/// Draws solver configurations and reuses each solver for `per_solver` planted problems.
fn run_planted(seed: u64, problems: usize, per_solver: usize, solver: QpSolver) -> Batch {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut batch = Batch::default();
    let mut done = 0;
    while done < problems {
        let n = rng.random_range(1..=10);
        let config = random_config(&mut rng);
        let mut p = planted_problem(&mut rng, n, config);
        let mut qp = CbfQp::new(n, p.config(solver)).expect("solver builds");
        assert_eq!(qp.obstacles(), n);
        for i in 0..per_solver {
            if i > 0 {
                p = planted_problem(&mut rng, n, config);
            }
            let exact = brute_force(&p).expect("a planted problem is feasible");
            let fallback = Vector2::new(1234.5, -678.25);
            let before = (qp.iterations(), qp.fast_path_count());
            let sol = qp.solve(&p.avoid, &p.reach, p.nominal, fallback);
            // The counters say which path ran: clarabel's iterations grow only when it ran,
            // the fast-path count only on the unconstrained path.
            let iterations = qp.iterations().wrapping_sub(before.0);
            // (A clarabel solve takes 1 to `max_iter` = 100 iterations, 200 with its retry.)
            assert_eq!(
                (1..=200).contains(&iterations),
                sol.path == QpPath::Clarabel,
                "problem {done}: {iterations} iterations on {:?}",
                sol.path
            );
            let fast = qp.fast_path_count() - before.1;
            assert_eq!(fast, usize::from(sol.path == QpPath::Unconstrained));
            if sol.status.is_failure() {
                assert_eq!(
                    sol.input, fallback,
                    "problem {done}: a failure returns the fallback"
                );
                batch.refused.push((done, sol.status));
            } else {
                let err = assert_matches(&p, &sol, &exact, &format!("problem {done}"));
                if sol.path == QpPath::Exact {
                    // The exact path's dual, on the same unit rows as the oracle's: a row
                    // written at another scale would scale its multiplier.
                    let lambda = qp.exact_multiplier_sum();
                    assert!(
                        (lambda - exact.multipliers).abs() <= 1e-6 * (1.0 + exact.multipliers),
                        "problem {done}: multipliers {lambda} vs {}",
                        exact.multipliers
                    );
                }
                batch.errors.push(err);
                batch.inaccurate += (sol.status == QpStatus::Inaccurate) as usize;
            }
            done += 1;
        }
    }
    batch
}

#[test]
fn brute_force_solves_a_hand_problem() {
    // Guard for the oracle itself: min 1/2 |u - (2, 0)|^2 s.t. u1 <= 1 (avoid) and a reach
    // row u2 >= 1 with slack cost p = 1: u* = (1, 1/2), s* = 1/2.
    let p = Problem {
        cost: Matrix2::identity(),
        slack_penalty: 1.0,
        speed_limit: None,
        avoid: vec![Constraint {
            coef: Vector2::new(-1.0, 0.0),
            offset: 1.0,
        }],
        reach: Constraint {
            coef: Vector2::new(0.0, 1.0),
            offset: -1.0,
        },
        nominal: Vector2::new(2.0, 0.0),
    };
    let e = brute_force(&p).expect("feasible");
    assert!((e.u - Vector2::new(1.0, 0.5)).norm() < 1e-12, "{e:?}");
    assert!((e.s - 0.5).abs() < 1e-12, "{e:?}");
    // Multipliers: 1 on the avoid row, 1/2 on the reach row (times sqrt 2 for its norm).
    assert!(
        (e.multipliers - (1.0 + 0.5 * 2f64.sqrt())).abs() < 1e-12,
        "{e:?}"
    );
    // Contradictory avoid rows: no candidate.
    let mut q = p.clone();
    q.avoid.push(Constraint {
        coef: Vector2::new(1.0, 0.0),
        offset: -2.0,
    });
    assert!(brute_force(&q).is_none());
}

#[test]
fn matches_brute_force_on_planted_problems() {
    // 600 problems, 3 per reused solver, 1-10 obstacles, half with a speed limit.
    for solver in SOLVERS {
        let batch = run_planted(0x5eed_0001, 600, 3, solver);
        eprintln!(
            "planted ({solver:?}): {} solved ({} only almost solved), max |u - u*| = {:.3e}, refused {:?}",
            batch.errors.len(),
            batch.inaccurate,
            batch.errors.iter().cloned().fold(0.0, f64::max),
            batch.refused
        );
        // An "almost solved" answer meets only the reduced tolerances: counted, and capped at
        // 1 % of the problems, so a solver that stops early everywhere cannot pass.
        assert!(
            batch.inaccurate * 100 <= batch.errors.len(),
            "{} of {} only almost solved",
            batch.inaccurate,
            batch.errors.len()
        );
        assert!(
            batch.refused.is_empty(),
            "feasible problems refused: {:?}",
            batch.refused
        );
    }
}

#[test]
fn typical_error_is_small() {
    // The guarantee above is loose; away from degeneracy an interior-point method ends far
    // closer, with an error of about the tolerance times the problem's scale (1e-8 x a few).
    // The median must be well below the guarantee's typical 1e-4.
    let batch = run_planted(0x5eed_0002, 200, 4, QpSolver::Clarabel);
    let mut errors = batch.errors;
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    eprintln!(
        "median |u - u*| = {median:.3e}, worst {:.3e}",
        errors[errors.len() - 1]
    );
    assert!(median < 1e-7, "median |u - u*| = {median:.3e}");
}

#[test]
fn matches_brute_force_near_the_target() {
    // The loop's own regime where the slack is used, on one reused solver per size.
    for solver in SOLVERS {
        near_target_batch(solver);
    }
}

fn near_target_batch(solver: QpSolver) {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0004);
    let mut solvers: Vec<Option<CbfQp>> = (0..=4).map(|_| None).collect();
    let (mut refused, mut with_slack) = (Vec::new(), 0);
    for i in 0..400 {
        let p = near_target_problem(&mut rng);
        let qp = solvers[p.avoid.len()]
            .get_or_insert_with(|| CbfQp::new(p.avoid.len(), p.config(solver)).expect("solver"));
        let exact = brute_force(&p).expect("avoid rows at a few metres are feasible");
        let sol = qp.solve(&p.avoid, &p.reach, p.nominal, Vector2::zeros());
        if sol.status.is_failure() {
            refused.push((i, sol.status));
            continue;
        }
        assert_matches(&p, &sol, &exact, &format!("near-target problem {i}"));
        with_slack += (exact.s > 1e-3) as usize;
    }
    eprintln!("near target ({solver:?}): {with_slack} with slack, refused {refused:?}");
    assert!(
        with_slack >= 100,
        "only {with_slack} problems used the slack"
    );
    assert!(refused.is_empty(), "feasible problems refused: {refused:?}");
}

/// Without equilibration the reused clarabel solver stalls (MaxIterations,
/// InsufficientProgress) on about 1 in 1500 of these problems; a solver failure on a feasible
/// QP would use the fallback and void the run's certificate, so none is allowed.
#[test]
fn feasible_problems_are_never_refused() {
    for solver in SOLVERS {
        never_refused(solver);
    }
}

fn never_refused(solver: QpSolver) {
    let batch = run_planted(0x5eed_0005, 3000, 3, solver);
    assert!(
        batch.refused.is_empty(),
        "planted problems refused: {:?}",
        batch.refused
    );
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0006);
    let mut refused = Vec::new();
    for i in 0..3000 {
        let p = near_target_problem(&mut rng);
        let mut qp = CbfQp::new(p.avoid.len(), p.config(solver)).expect("solver");
        let sol = qp.solve(&p.avoid, &p.reach, p.nominal, Vector2::zeros());
        if sol.status.is_failure() {
            refused.push((i, sol.status, p));
        }
    }
    assert!(
        refused.is_empty(),
        "near-target problems refused: {refused:?}"
    );
}

#[test]
fn feasible_and_infeasible_random_problems_are_told_apart() {
    for solver in SOLVERS {
        told_apart(solver);
    }
}

fn told_apart(solver: QpSolver) {
    // Random half-planes without a planted point. A problem counts as clearly feasible when
    // it stays feasible with every avoid row tightened by 1e-4 |a_j|, and as clearly
    // infeasible when it stays infeasible with every row relaxed by as much; the thin band in
    // between is where an interior-point method at 1e-8 may legitimately go either way.
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0003);
    let (mut feasible, mut infeasible, mut borderline) = (0, 0, 0);
    let mut refused = Vec::new();
    for i in 0..400 {
        let n = rng.random_range(1..=10);
        let config = random_config(&mut rng);
        let p = wild_problem(&mut rng, n, config);
        let mut qp = CbfQp::new(n, p.config(solver)).expect("solver builds");
        let fallback = Vector2::new(rng.random_range(-9.0..9.0), rng.random_range(-9.0..9.0));
        let sol = qp.solve(&p.avoid, &p.reach, p.nominal, fallback);
        if brute_force(&p.shifted(-1e-4)).is_some() {
            feasible += 1;
            let exact = brute_force(&p).expect("tightened feasible implies feasible");
            if sol.status.is_failure() {
                refused.push(i);
                continue;
            }
            assert_matches(&p, &sol, &exact, &format!("wild problem {i}"));
        } else if brute_force(&p.shifted(1e-4)).is_none() {
            infeasible += 1;
            assert_eq!(sol.status, QpStatus::Infeasible, "wild problem {i}\n{p:?}");
            assert_eq!(
                sol.input, fallback,
                "wild problem {i}: fallback not returned"
            );
            assert_eq!(sol.slack, 0.0);
        } else {
            borderline += 1;
        }
    }
    eprintln!(
        "feasible {feasible}, infeasible {infeasible}, borderline {borderline}, refused {refused:?}"
    );
    assert!(
        feasible >= 50 && infeasible >= 50,
        "too few of one class: {feasible} / {infeasible}"
    );
    assert!(
        borderline <= 20,
        "{borderline} borderline problems: the generator is off"
    );
    assert!(refused.is_empty(), "feasible problems refused: {refused:?}");
}

#[test]
fn contradictory_avoid_rows_give_infeasible_and_the_solver_recovers() {
    for (speed_limit, solver) in [None, Some(3.0)]
        .into_iter()
        .flat_map(|m| SOLVERS.map(|s| (m, s)))
    {
        let config = QpConfig {
            cost: Matrix2::new(2.0, 0.3, 0.3, 1.0),
            slack_penalty: 1e4,
            speed_limit,
            solver,
        };
        let mut qp = CbfQp::new(2, config).expect("solver builds");
        let reach = Constraint {
            coef: Vector2::new(-3.0, -4.0),
            offset: 2.0,
        };
        let nominal = Vector2::new(1.0, 1.0);
        let fallback = Vector2::new(-0.25, 0.75);
        // u1 >= 1 and u1 <= -1: the hard rows exclude each other.
        let bad = [
            Constraint {
                coef: Vector2::new(1.0, 0.0),
                offset: -1.0,
            },
            Constraint {
                coef: Vector2::new(-2.0, 0.0),
                offset: -2.0,
            },
        ];
        let sol = qp.solve(&bad, &reach, nominal, fallback);
        assert_eq!(sol.status, QpStatus::Infeasible, "{speed_limit:?}");
        assert!(sol.status.is_failure());
        assert_eq!(sol.input, fallback);
        assert_eq!(sol.slack, 0.0);

        // The same solver, a feasible problem: solved again, and right.
        let good = [
            Constraint {
                coef: Vector2::new(1.0, 0.0),
                offset: -0.5,
            },
            Constraint {
                coef: Vector2::new(-1.0, 1.0),
                offset: 0.0,
            },
        ];
        let p = Problem {
            cost: config.cost,
            slack_penalty: config.slack_penalty,
            speed_limit,
            avoid: good.to_vec(),
            reach,
            nominal,
        };
        let exact = brute_force(&p).expect("feasible");
        let sol = qp.solve(&good, &reach, nominal, fallback);
        assert_eq!(sol.status, QpStatus::Solved, "{speed_limit:?}");
        assert_matches(&p, &sol, &exact, "after infeasible");
        assert!(sol.input != fallback);
    }
}

#[test]
fn avoid_rows_beyond_the_speed_limit_are_infeasible() {
    // u1 >= 2 is satisfiable alone, but not under |u_i| <= 1: the box is hard too.
    let config = QpConfig {
        cost: Matrix2::identity(),
        slack_penalty: 100.0,
        speed_limit: Some(1.0),
        solver: QpSolver::Auto,
    };
    let mut qp = CbfQp::new(1, config).expect("solver builds");
    let row = [Constraint {
        coef: Vector2::new(1.0, 0.0),
        offset: -2.0,
    }];
    let fallback = Vector2::new(0.0, -1.0);
    let sol = qp.solve(&row, &Constraint::vacuous(), Vector2::zeros(), fallback);
    assert_eq!(sol.status, QpStatus::Infeasible);
    assert_eq!(sol.input, fallback);
    // Without the box the same row is solved at its boundary.
    let mut free = CbfQp::new(
        1,
        QpConfig {
            speed_limit: None,
            ..config
        },
    )
    .expect("solver builds");
    let sol = free.solve(&row, &Constraint::vacuous(), Vector2::zeros(), fallback);
    assert_eq!(sol.status, QpStatus::Solved);
    assert!(
        (sol.input - Vector2::new(2.0, 0.0)).norm() < 1e-6,
        "{:?}",
        sol.input
    );
}

/// A nominal input that meets every row is the QP's answer as it stands, on either solver: the
/// unconstrained path returns it bit for bit with no slack and no solver run. Moved just past
/// the avoid row, it is not: a solver runs and the answer lands on the row.
#[test]
fn a_nominal_inside_every_row_is_returned_unchanged() {
    let avoid = [Constraint {
        coef: Vector2::new(-1.0, 0.0),
        offset: 1.0,
    }]; // u1 <= 1
    let reach = Constraint {
        coef: Vector2::new(0.0, 1.0),
        offset: -1.0,
    }; // u2 >= 1
    for solver in [QpSolver::Auto, QpSolver::Clarabel] {
        let config = QpConfig {
            cost: Matrix2::identity(),
            slack_penalty: 1.0,
            speed_limit: None,
            solver,
        };
        let mut qp = CbfQp::new(1, config).expect("solver");
        let nominal = Vector2::new(0.3, 1.7);
        let sol = qp.solve(&avoid, &reach, nominal, Vector2::zeros());
        assert_eq!(
            (sol.path, sol.input, sol.slack),
            (QpPath::Unconstrained, nominal, 0.0)
        );
        assert_eq!((qp.fast_path_count(), qp.iterations()), (1, 0));
        let sol = qp.solve(&avoid, &reach, Vector2::new(1.5, 1.7), Vector2::zeros());
        assert_ne!(sol.path, QpPath::Unconstrained, "{solver:?}");
        assert!(
            (sol.input - Vector2::new(1.0, 1.7)).norm() < 1e-6,
            "{solver:?}: {sol:?}"
        );
        assert_eq!(qp.fast_path_count(), 1);
    }
}

/// The reported slack is the returned input's reach shortfall, zeroed below the solver's
/// residue `SLACK_TOLERANCE (1 + |a_r| + |b_r|)`: with the reach row `u2 >= 1` (so 3e-6 here)
/// and an avoid row holding `u2` at `1 - delta`, a shortfall of 2.5e-6 reads as no slack and
/// one of 3.5e-6 as itself.
#[test]
fn slack_below_the_residue_threshold_reads_as_zero() {
    assert_eq!(SLACK_TOLERANCE, 1e-6);
    let reach = Constraint {
        coef: Vector2::new(0.0, 1.0),
        offset: -1.0,
    };
    for (delta, slack) in [(2.5e-6, 0.0), (3.5e-6, 3.5e-6)] {
        let avoid = [Constraint {
            coef: Vector2::new(0.0, -1.0),
            offset: 1.0 - delta,
        }];
        let config = QpConfig {
            cost: Matrix2::identity(),
            slack_penalty: 1.0,
            speed_limit: None,
            solver: QpSolver::Auto,
        };
        let mut qp = CbfQp::new(1, config).expect("solver");
        let sol = qp.solve(&avoid, &reach, Vector2::new(0.0, 5.0), Vector2::zeros());
        assert_eq!(sol.path, QpPath::Exact);
        assert!((sol.input.y - (1.0 - delta)).abs() < 1e-15, "{sol:?}");
        assert!((sol.slack - slack).abs() < 1e-12, "delta {delta}: {sol:?}");
    }
}
