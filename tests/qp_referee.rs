//! The referee: the exact active-set path (`QpSolver::Auto`) against clarabel alone
//! (`QpSolver::Clarabel`) on the same problems, many of them hard on purpose.
//!
//! Categories: planted feasible problems with duplicate, parallel, nearly parallel and thin
//! wedge rows; near-infeasible strips (feasible or infeasible by a known margin); huge and tiny
//! scales of input, coefficients and cost; sustained reach slack at `p = 1e4` and `1e6`; and
//! every QP of the `paper` and `paper_rigid` runs, captured from the controller.
//!
//! On each problem: the same status class (feasible or infeasible), and when the exact path
//! answered, the same optimum within clarabel's own guarantee (see [`Verdict::compare`]), with
//! every hard row met by the exact answer to 1e-9 relative.

use nalgebra::{Matrix2, Vector2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use vcz::control::qp::{CapturedQp, CbfQp, Constraint, QpConfig, QpSolution, QpSolver};
use vcz::control::{QpPath, QpStatus};
use vcz::sim::{self, RunOptions};
use vcz::world::World;

/// One problem: the solver's fixed part and one sample's data.
#[derive(Clone, Debug)]
struct Problem {
    config: QpConfig,
    qp: CapturedQp,
    /// The class the generator built it in, when it knows (`Some(true)`: feasible).
    feasible: Option<bool>,
}

/// What the referee counted.
#[derive(Default, Debug)]
struct Counts {
    unconstrained: usize,
    exact: usize,
    /// Of `exact`, the samples the plane test proved infeasible (no clarabel on them).
    exact_infeasible: usize,
    clarabel: usize,
    infeasible_agreed: usize,
    /// The exact path answered and clarabel (with its retry) failed: nothing to compare.
    referee_failed: usize,
    /// Problems clarabel refused at their own scale and was asked again rescaled.
    rescaled: usize,
    /// Problems of known class the exact path left to clarabel, which got the class wrong.
    clarabel_wrong_class: usize,
    disagreements: Vec<String>,
}

impl Counts {
    fn add(&mut self, o: Counts) {
        self.unconstrained += o.unconstrained;
        self.exact += o.exact;
        self.exact_infeasible += o.exact_infeasible;
        self.clarabel += o.clarabel;
        self.infeasible_agreed += o.infeasible_agreed;
        self.referee_failed += o.referee_failed;
        self.rescaled += o.rescaled;
        self.clarabel_wrong_class += o.clarabel_wrong_class;
        self.disagreements.extend(o.disagreements);
    }

    fn total(&self) -> usize {
        self.unconstrained + self.exact + self.clarabel
    }
}

/// The objective with the best slack for `u`, `s = max(0, shortfall)`.
fn objective(p: &Problem, u: Vector2<f64>) -> (f64, f64) {
    let h = p.config.cost;
    let f = -(h * p.qp.nominal);
    let s = (-(p.qp.reach.coef.dot(&u) + p.qp.reach.offset)).max(0.0);
    (
        0.5 * u.dot(&(h * u)) + f.dot(&u) + 0.5 * p.config.slack_penalty * s * s,
        s,
    )
}

/// The exact answer meets every hard row to 1e-9 relative: a unit row's value is at least
/// `-1e-9 (|offset| + |u| + |u_nom|)`, the sizes the value is a difference of.
fn rows_hold(p: &Problem, u: Vector2<f64>) -> Result<(), String> {
    let scale = u.norm() + p.qp.nominal.norm();
    for (j, c) in p.qp.avoid.iter().enumerate() {
        let n = c.coef.norm();
        let v = (c.coef.dot(&u) + c.offset) / n;
        if v.is_nan() || v < -1e-9 * (c.offset.abs() / n + scale) {
            return Err(format!("avoid row {j} violated by {v:e}"));
        }
    }
    if let Some(m) = p.config.speed_limit
        && u.amax() > m + 1e-9 * (m + scale)
    {
        return Err(format!("speed limit {m} exceeded: {u:?}"));
    }
    Ok(())
}

/// How far clarabel's answer may sit from the exact optimum.
///
/// clarabel stops with a duality gap below `1e-8 max(1, |f|)` and a primal residual `r` below
/// `1e-8 max(1, |b| + |x| + |z|)` on unit rows (reduced tolerances 5e-5 and 1e-4 when "almost
/// solved"). With `lambda` the exact optimum's multipliers, a point violating rows by `r` can
/// undercut `f*` by at most `r sum(lambda)`, and its cost exceeds `f*` by at most the gap plus as
/// much; a reach shortfall off by `r` moves the slack term by `p s* r`. So
/// `|f_c - f*| <= gap + 2 r sum(lambda) + 2 p s* r`, and strong convexity (`mu` the smallest
/// eigenvalue of `diag(H, p)`) gives `|u_c - u*| <= sqrt(2 |f_c - f*| / mu)`. The exact answer's
/// own error (its rows to 1e-11 relative) adds `1e-10 (1 + |f*|)`. The floors of 1 scale with
/// `sigma` when clarabel saw the problem rescaled by `1 / sigma` (see [`rescaled`]).
fn compare(
    p: &Problem,
    exact: &QpSolution,
    (referee, sigma): (&QpSolution, f64),
    lambda: f64,
) -> Result<(), String> {
    let (gap_tol, feas_tol) = match referee.status {
        QpStatus::Inaccurate => (5e-5, 1e-4),
        _ => (1e-8, 1e-8),
    };
    let (fe, se) = objective(p, exact.input);
    let (fc, _) = objective(p, referee.input);
    let b_inf =
        p.qp.avoid
            .iter()
            .map(|c| c.offset.abs() / c.coef.norm().max(1e-300))
            .chain([p.qp.reach.offset.abs(), p.config.speed_limit.unwrap_or(0.0)])
            .fold(0.0, f64::max);
    let z_inf =
        p.qp.avoid
            .iter()
            .map(|c| (c.coef.dot(&exact.input) + c.offset) / c.coef.norm().max(1e-300))
            .fold(0.0, f64::max);
    // clarabel's floors `max(1, .)` are absolute in the units it was given: a problem handed
    // over scaled by `1 / sigma` has them at `sigma` (rows) and `sigma^2` (cost).
    let r = feas_tol * (b_inf + exact.input.amax() + se + z_inf).max(sigma);
    let df = gap_tol * fe.abs().max(sigma * sigma)
        + 2.0 * r * lambda
        + 2.0 * p.config.slack_penalty * se * r
        + 1e-10 * (1.0 + fe.abs());
    if fe > fc + df || fc > fe + df {
        return Err(format!(
            "cost: exact {fe:e} vs clarabel {fc:e} (tol {df:e})"
        ));
    }
    let mu = p
        .config
        .cost
        .symmetric_eigenvalues()
        .min()
        .min(p.config.slack_penalty);
    let du = (2.0 * df / mu).sqrt() + 1e-9 * (1.0 + exact.input.norm());
    let err = (exact.input - referee.input).norm();
    if err > du {
        return Err(format!("|u_e - u_c| = {err:e} > {du:e}"));
    }
    Ok(())
}

/// Judges one problem on a pair of solvers sized for it.
fn judge(p: &Problem, auto: &mut CbfQp, reference: &mut CbfQp, counts: &mut Counts) {
    let fallback = Vector2::new(12345.0, -6789.0);
    let q = &p.qp;
    let a = auto.solve(&q.avoid, &q.reach, q.nominal, fallback);
    let lambda = auto.exact_multiplier_sum();
    let feasible = |s: &QpSolution| !s.status.is_failure();
    let mut c = reference.solve(&q.avoid, &q.reach, q.nominal, fallback);
    let mut sigma = 1.0;
    // clarabel's absolute tolerances fail at extreme scales (stalls, "infeasible" on feasible
    // problems at huge scales, "solved" on infeasible ones at tiny scales): where its class
    // disagrees with the exact path's or the generator's, ask it again rescaled to unit size.
    let expected = if a.path == QpPath::Exact {
        Some(feasible(&a))
    } else {
        p.feasible
    };
    if c.status == QpStatus::Failed || expected.is_some_and(|k| feasible(&c) != k) {
        (c, sigma) = rescaled(p);
        counts.rescaled += 1;
    }
    let mut fail = |why: String| {
        counts
            .disagreements
            .push(format!("{why}\n{a:?}\n{c:?}\n{p:?}"))
    };
    let proved_infeasible = a.path == QpPath::Exact && a.status == QpStatus::Infeasible;
    if let Some(class) = p.feasible
        && (a.path != QpPath::Exact || (proved_infeasible && !class))
        && c.status != QpStatus::Failed
        && feasible(&c) != class
    {
        // clarabel alone got the class wrong (an "almost solved" infeasible strip): a finding
        // about clarabel, not a disagreement with the exact path, which did not answer or
        // proved in the input plane the infeasibility the generator built.
        counts.clarabel_wrong_class += 1;
        if proved_infeasible {
            counts.exact += 1;
            counts.exact_infeasible += 1;
        } else {
            counts.clarabel += 1;
        }
        return;
    }
    if let Some(class) = p.feasible
        && ((a.path == QpPath::Exact && feasible(&a) != class)
            || (c.status != QpStatus::Failed && feasible(&c) != class))
    {
        fail(format!(
            "built {class}, auto {:?} ({:?}), clarabel {:?}",
            a.status, a.path, c.status
        ));
        return;
    }
    match a.path {
        QpPath::Unconstrained => {
            counts.unconstrained += 1;
            if c.path != QpPath::Unconstrained || c.input != a.input {
                fail("unconstrained minimum not shared".into());
            }
        }
        QpPath::Clarabel | QpPath::None => {
            counts.clarabel += 1;
            if a.status == QpStatus::Infeasible && c.status == QpStatus::Infeasible {
                counts.infeasible_agreed += 1;
            } else if sigma == 1.0 && feasible(&a) != feasible(&c) {
                fail("clarabel twice, two classes".into());
            }
        }
        QpPath::Exact if a.status == QpStatus::Infeasible => {
            // The plane test proved a working set empty (`control::qp::plane`).
            counts.exact += 1;
            counts.exact_infeasible += 1;
            match c.status {
                QpStatus::Infeasible => counts.infeasible_agreed += 1,
                QpStatus::Failed => counts.referee_failed += 1,
                other => fail(format!("exact proved infeasible, clarabel {other:?}")),
            }
        }
        QpPath::Exact => {
            counts.exact += 1;
            if let Err(e) = rows_hold(p, a.input) {
                fail(e);
            } else if c.status == QpStatus::Failed {
                counts.referee_failed += 1;
            } else if c.status.is_failure() {
                fail(format!("exact solved, clarabel {:?}", c.status));
            } else if let Err(e) = compare(p, &a, (&c, sigma), lambda) {
                // Unequilibrated at extreme scales, clarabel can stop short of its own
                // tolerance; the rescaled problem is the second opinion, and must agree.
                let (c2, sigma) = rescaled(p);
                match compare(p, &a, (&c2, sigma), lambda) {
                    Ok(()) => counts.rescaled += 1,
                    Err(e2) => fail(format!("{e}; rescaled: {e2}")),
                }
            }
        }
    }
}

/// Solves `problems` in order, reusing a solver pair while the configuration and size hold.
fn referee(problems: &[Problem]) -> Counts {
    let mut counts = Counts::default();
    let mut pair: Option<(QpConfig, usize, CbfQp, CbfQp)> = None;
    for p in problems {
        let n = p.qp.avoid.len();
        if !pair
            .as_ref()
            .is_some_and(|(c, m, _, _)| *c == p.config && *m == n)
        {
            let build = |solver| CbfQp::new(n, QpConfig { solver, ..p.config }).expect("solver");
            pair = Some((
                p.config,
                n,
                build(QpSolver::Auto),
                build(QpSolver::Clarabel),
            ));
        }
        let (_, _, auto, reference) = pair.as_mut().expect("built above");
        judge(p, auto, reference, &mut counts);
    }
    counts
}

/// [`referee`] on both cores.
fn referee_parallel(problems: &[Problem]) -> Counts {
    let (lo, hi) = problems.split_at(problems.len() / 2);
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| referee(lo));
        let b = referee(hi);
        (a.join().expect("referee thread"), b)
    });
    let mut counts = a;
    counts.add(b);
    counts
}

mod draw;
mod rescale;
mod screened;
use rescale::rescaled;

fn report(what: &str, counts: &Counts) {
    eprintln!(
        "{what}: {} problems: {} unconstrained, {} exact ({} of them proved infeasible in the \
         input plane), {} clarabel, {} infeasible agreed, \
         {} referee failures, {} rescaled for clarabel, {} misclassified by clarabel (left to it, \
         or proved infeasible in the plane as built), {} disagreements",
        counts.total(),
        counts.unconstrained,
        counts.exact,
        counts.exact_infeasible,
        counts.clarabel,
        counts.infeasible_agreed,
        counts.referee_failed,
        counts.rescaled,
        counts.clarabel_wrong_class,
        counts.disagreements.len()
    );
    assert!(
        counts.disagreements.is_empty(),
        "{} disagreements, first:\n{}",
        counts.disagreements.len(),
        counts.disagreements[0]
    );
}

fn random_suite(seed: u64, n: usize) -> Counts {
    let problems = draw::suite(&mut ChaCha8Rng::seed_from_u64(seed), n);
    let counts = referee_parallel(&problems);
    report(&format!("random suite (seed {seed:#x})"), &counts);
    counts
}

#[test]
fn exact_path_agrees_with_clarabel_on_100k_random_problems() {
    let c = random_suite(0x7e7e_0001, 100_000);
    // Each class must be exercised, or the test proves nothing.
    assert!(c.exact >= 50_000, "{c:?}");
    assert!(c.clarabel >= 2_000 && c.infeasible_agreed >= 1_000, "{c:?}");
    assert!(c.referee_failed <= c.exact / 1000, "{c:?}");
    assert!(c.clarabel_wrong_class <= 20, "{c:?}");
}

#[test]
#[ignore = "a million problems: minutes; run with --ignored"]
fn exact_path_agrees_with_clarabel_on_a_million_random_problems() {
    let c = random_suite(0x7e7e_0002, 1_000_000);
    assert!(c.referee_failed <= c.exact / 1000, "{c:?}");
}

/// Every QP a world's run solved, captured from its controller.
fn captured(world: &str) -> Vec<Problem> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("worlds")
        .join(world);
    let world = World::load(&path).expect("world loads");
    let mut ctrl = sim::vcz_controller(&world).expect("controller");
    ctrl.qp_mut().capture(true);
    sim::run_with(&world, &mut ctrl, "vcz", &RunOptions::default()).expect("run");
    let config = *ctrl.qp().config();
    ctrl.qp_mut()
        .take_captured()
        .into_iter()
        .map(|qp| Problem {
            config,
            qp,
            feasible: None,
        })
        .collect()
}

#[test]
fn exact_path_agrees_with_clarabel_on_real_traces() {
    for world in ["paper.toml", "paper_rigid.toml"] {
        let problems = captured(world);
        assert!(problems.len() > 2000, "{world}: {} samples", problems.len());
        let counts = referee_parallel(&problems);
        report(world, &counts);
        assert!(counts.exact > 0, "{world}: the exact path never ran");
        assert_eq!(counts.referee_failed, 0);
    }
}

#[test]
fn the_referee_catches_a_wrong_answer() {
    // Guard for the referee itself: a perturbed answer must be flagged.
    let p = Problem {
        config: QpConfig {
            cost: Matrix2::identity(),
            slack_penalty: 1e4,
            speed_limit: None,
            solver: QpSolver::Auto,
        },
        qp: CapturedQp {
            avoid: vec![Constraint {
                coef: Vector2::new(-1.0, 0.0),
                offset: 1.0,
            }],
            reach: Constraint::vacuous(),
            nominal: Vector2::new(2.0, 0.0),
        },
        feasible: Some(true),
    };
    let mut auto = CbfQp::new(1, p.config).expect("solver");
    let q = &p.qp;
    let a = auto.solve(&q.avoid, &q.reach, q.nominal, Vector2::zeros());
    assert_eq!(a.path, QpPath::Exact);
    assert!((a.input - Vector2::new(1.0, 0.0)).norm() < 1e-12, "{a:?}");
    let lambda = auto.exact_multiplier_sum();
    assert!((lambda - 1.0).abs() < 1e-12, "{lambda}");
    let mut wrong = a;
    wrong.input.y += 1e-3;
    assert!(compare(&p, &a, (&wrong, 1.0), lambda).is_err());
    assert!(compare(&p, &a, (&a, 1.0), lambda).is_ok());
    wrong = a;
    wrong.input.x += 1e-6;
    assert!(rows_hold(&p, wrong.input).is_err());
}
