//! The referee on screened problems: 64 and 256 avoid rows (past the exact path's row budget,
//! so the auto path solves a working set and checks every dropped row), and every QP of the
//! 150-obstacle `debris_field` run.

use super::{Counts, captured, draw, judge, referee_parallel, report};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use vcz::control::qp::{CbfQp, Constraint, QpConfig, QpSolver, ScreenStats};
use vcz::sim;
use vcz::world::World;

/// [`referee`] on `n` problems with `rows` avoid rows, printing what screening kept.
fn screened_suite(seed: u64, n: usize, rows: usize) -> Counts {
    let problems = draw::suite_rows(&mut ChaCha8Rng::seed_from_u64(seed), n, rows);
    let mut counts = Counts::default();
    let mut stats = ScreenStats::default();
    for p in &problems {
        let build = |solver| CbfQp::new(rows, QpConfig { solver, ..p.config }).expect("solver");
        let (mut auto, mut reference) = (build(QpSolver::Auto), build(QpSolver::Clarabel));
        judge(p, &mut auto, &mut reference, &mut counts);
        let s = auto.screen_stats();
        stats.samples += s.samples;
        stats.rows += s.rows;
        stats.kept += s.kept;
        stats.max_kept = stats.max_kept.max(s.max_kept);
        stats.handed_on += s.handed_on;
        stats.infeasible_subsets += s.infeasible_subsets;
        stats.plane_infeasible += s.plane_infeasible;
        stats.plane_feasible += s.plane_feasible;
        stats.rounds += s.rounds;
        stats.box_dropped += s.box_dropped;
    }
    eprintln!(
        "screened, {rows} avoid rows: {} screened samples kept {:.1} rows on average (max {}), \
         {} exact solves, {} box-dropped rows, {} proved infeasible on the working set ({} in the input plane, the others by clarabel on it), \
         {} undecided working sets proved feasible in the plane, {} handed to clarabel; \
         screening rate {:.3}",
        stats.samples,
        stats.mean_kept(),
        stats.max_kept,
        stats.rounds,
        stats.box_dropped,
        stats.infeasible_subsets,
        stats.plane_infeasible,
        stats.plane_feasible,
        stats.handed_on,
        stats.rate()
    );
    report(&format!("screened suite, {rows} avoid rows"), &counts);
    assert!(
        stats.samples > n / 4 && stats.handed_on < stats.samples,
        "{stats:?}"
    );
    assert!(stats.plane_infeasible > 0, "{stats:?}");
    counts
}

#[test]
fn screened_exact_path_agrees_with_clarabel_on_64_and_256_rows() {
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| screened_suite(0x5c7e_0064, 2_000, 64));
        (
            a.join().expect("thread"),
            screened_suite(0x5c7e_0256, 600, 256),
        )
    });
    for c in [a, b] {
        assert!(c.exact > c.total() / 4, "{c:?}");
        assert!(c.infeasible_agreed > 0, "{c:?}");
    }
}

#[test]
fn screened_exact_path_agrees_with_clarabel_on_the_debris_field_run() {
    let problems = captured("debris_field.toml");
    assert!(problems.len() > 3000, "{} samples", problems.len());
    let counts = referee_parallel(&problems);
    report("debris_field.toml", &counts);
    assert!(counts.exact > 1000 && counts.clarabel == 0, "{counts:?}");
}

#[test]
fn screening_keeps_few_rows_on_the_debris_field_run() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/debris_field.toml");
    let world = World::load(&path).expect("world loads");
    let mut ctrl = sim::vcz_controller(&world).expect("controller");
    sim::run_with(&world, &mut ctrl, "vcz", &Default::default()).expect("run");
    let s = ctrl.qp().screen_stats();
    eprintln!(
        "debris_field screening: {s:?}, mean kept {:.2}",
        s.mean_kept()
    );
    assert!(s.samples > 1000 && s.handed_on == 0, "{s:?}");
    assert!(
        s.max_kept <= 16 && s.mean_kept() < 16.0 && s.rate() > 0.85,
        "{s:?}"
    );
    assert!(s.box_dropped > 100 * s.samples as u64, "{s:?}");
}

/// `kept` and its neighbours by hand, on 20 avoid rows (22 in all: past the exact path's 16, so
/// screening runs). `u_nom = (1, 0)`; the rows are row 0, `u1 <= 0.5` (the only one violated
/// at `u_nom`), rows 1 to 5, `u1 <= 1 + 0.02 j`, rows 6 to 18, `u1 <= 10 + j`, and row 19,
/// `20 u1 + 10 u2 >= 11`. The QP scales each row to a unit normal, so at `u_nom` row 19 reads
/// `9 / sqrt(500) = 0.40`, behind rows 0 to 5 (-0.5, then 0.02 to 0.1), but at `(0.5, 0)` it
/// reads -0.045. The optimum is `(0.5, 0.1)`: rows 0 and 19 active, multipliers 0.7 and 0.01.
///
/// Sample 1 starts from the two fixed rows (reach, slack) and the `SCREEN_START = 6` rows
/// closest to violation at `u_nom` (rows 0 to 5): 8 rows, whose optimum `(0.5, 0)` breaks row
/// 19, so a second round adds it: 9 kept, 2 rounds. Sample 2 (the same data) starts from the
/// fixed rows, the active rows 0 and 19 carried over, and the 6 closest others (rows 1 to 6):
/// 10 kept in 1 round. So `kept = 19` over 2 samples of 22 rows, `max_kept = 10`.
#[test]
fn screening_counts_the_rows_it_kept_as_computed_by_hand() {
    assert_eq!(
        vcz::control::qp::SCREEN_START,
        6,
        "the counts below assume 6"
    );
    let config = QpConfig {
        cost: nalgebra::Matrix2::identity(),
        slack_penalty: 1e4,
        speed_limit: None,
        solver: QpSolver::Auto,
    };
    let mut qp = CbfQp::new(20, config).expect("solver builds");
    let row = |x: f64, y: f64, offset: f64| Constraint {
        coef: nalgebra::Vector2::new(x, y),
        offset,
    };
    let mut avoid = vec![row(-1.0, 0.0, 0.5)];
    avoid.extend((1..6).map(|j| row(-1.0, 0.0, 1.0 + 0.02 * f64::from(j))));
    avoid.extend((6..19).map(|j| row(-1.0, 0.0, 10.0 + f64::from(j))));
    avoid.push(row(20.0, 10.0, -11.0));
    let nominal = nalgebra::Vector2::new(1.0, 0.0);
    let mut answers = Vec::new();
    for _ in 0..2 {
        let sol = qp.solve(&avoid, &Constraint::vacuous(), nominal, nominal);
        assert_eq!(sol.path, vcz::control::QpPath::Exact, "{sol:?}");
        assert!(
            (sol.input - nalgebra::Vector2::new(0.5, 0.1)).norm() < 1e-12,
            "{sol:?}"
        );
        answers.push(sol.rows);
    }
    assert_eq!(answers, [9, 10], "rows each answer saw");
    let s = qp.screen_stats();
    let expected = ScreenStats {
        samples: 2,
        rows: 44,
        kept: 19,
        max_kept: 10,
        box_dropped: 0,
        rounds: 3,
        handed_on: 0,
        infeasible_subsets: 0,
        plane_infeasible: 0,
        plane_feasible: 0,
    };
    assert_eq!(s, expected);
    assert!((s.mean_kept() - 9.5).abs() < 1e-15 && (s.rate() - 25.0 / 44.0).abs() < 1e-15);
}

/// Mutation survivor (issue #23, `screen.rs` `add_violated`): when more dropped rows are
/// violated than the working set has room for, the most violated go in first. 22 avoid rows,
/// `u_nom = (1, 0)`: rows 0 to 5, `u1 <= 0.9 + 0.01 j`, are the 6 closest to violation at
/// `u_nom` and start with the two fixed rows; rows 6 to 21, `2 u1 + u2 >= 1.9 + 0.001 k`
/// (`k = 0..15`), read about +0.04 at `u_nom` but are all violated at round 1's answer
/// `(0.9, 0)`. 8 + 16 rows do not fit in 16, so the rows round 1 left inactive leave (3 stay:
/// the fixed ones and row 0), and 16 violated rows compete for 13 places: the 13 most violated
/// (`k = 3..15`) include the one active at the optimum `(0.9, 0.115)` (rows 0 and `k = 15`), so
/// round 2 answers on 16 rows. The first 13 in row order (`k = 0..12`) would need a third round.
#[test]
fn screening_adds_the_most_violated_rows_first() {
    assert_eq!(
        (
            vcz::control::qp::SCREEN_START,
            vcz::control::qp::EXACT_ROW_BUDGET
        ),
        (6, 16),
        "the rounds below assume 6 start rows and a budget of 16"
    );
    let config = QpConfig {
        cost: nalgebra::Matrix2::identity(),
        slack_penalty: 1e4,
        speed_limit: None,
        solver: QpSolver::Auto,
    };
    let mut qp = CbfQp::new(22, config).expect("solver builds");
    let row = |x: f64, y: f64, offset: f64| Constraint {
        coef: nalgebra::Vector2::new(x, y),
        offset,
    };
    let mut avoid: Vec<_> = (0..6)
        .map(|j| row(-1.0, 0.0, 0.9 + 0.01 * f64::from(j)))
        .collect();
    avoid.extend((0..16).map(|k| row(2.0, 1.0, -(1.9 + 1e-3 * f64::from(k)))));
    let nominal = nalgebra::Vector2::new(1.0, 0.0);
    let sol = qp.solve(&avoid, &Constraint::vacuous(), nominal, nominal);
    assert_eq!(sol.path, vcz::control::QpPath::Exact, "{sol:?}");
    assert!(
        (sol.input - nalgebra::Vector2::new(0.9, 0.115)).norm() < 1e-9,
        "{sol:?}"
    );
    let s = qp.screen_stats();
    assert_eq!((sol.rows, s.rounds, s.kept), (16, 2, 16), "{s:?}");
}
