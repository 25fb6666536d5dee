//! The referee on screened problems: 64 and 256 avoid rows (past the exact path's row budget,
//! so the auto path solves a working set and checks every dropped row), and every QP of the
//! 150-obstacle `debris_field` run.

use super::{Counts, captured, draw, judge, referee_parallel, report};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use vcz::control::qp::{CbfQp, QpConfig, QpSolver, ScreenStats};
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
