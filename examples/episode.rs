//! One run of a world on a chosen QP path, for instruction counts under callgrind:
//! `valgrind --tool=callgrind target/release/examples/episode worlds/debris_field.toml auto`.
//! Prints the QP path counts and the screening counts (BENCHMARKS.md).

use vcz::control::qp::QpSolver;
use vcz::sim::{self, RunOptions};
use vcz::world::World;

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("usage: episode WORLD [auto|clarabel]");
    let solver = match args.next().as_deref() {
        Some("clarabel") => QpSolver::Clarabel,
        _ => QpSolver::Auto,
    };
    println!("{}", report(&path, solver));
}

/// The line `main` prints (the test calls it too).
fn report(path: &str, solver: QpSolver) -> String {
    let world = World::load(path).expect("world loads");
    let mut ctrl = sim::vcz_controller_with(&world, None, solver).expect("controller");
    let options = RunOptions {
        record_trace: false,
        qp_solver: solver,
        ..RunOptions::default()
    };
    let run = sim::run_with(&world, &mut ctrl, "vcz", &options).expect("run");
    let s = ctrl.qp().screen_stats();
    format!(
        "{path} ({solver:?}): {:?}; screened {} samples, {:.1} of {} rows kept on average \
         (max {}), {} box-dropped rows, {} exact solves, {} handed to clarabel, rate {:.3}",
        run.summary.qp_paths,
        s.samples,
        s.mean_kept(),
        s.rows / s.samples.max(1) as u64,
        s.max_kept,
        s.box_dropped,
        s.rounds,
        s.handed_on,
        s.rate()
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_example_reports_the_paper_worlds_qp_paths() {
        let line = super::report("worlds/paper.toml", vcz::control::qp::QpSolver::Auto);
        assert!(line.starts_with("worlds/paper.toml (Auto): "), "{line}");
        assert!(line.contains("handed to clarabel"), "{line}");
    }
}
