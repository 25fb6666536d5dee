//! One run of a world on a chosen QP path, for instruction counts under callgrind:
//! `valgrind --tool=callgrind target/release/examples/episode worlds/debris_field.toml auto`.
//! Prints the QP path counts and the screening counts (BENCHMARKS.md).

use std::process::ExitCode;
use vcz::control::qp::QpSolver;
use vcz::sim::{self, RunOptions};
use vcz::world::World;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: episode WORLD [auto|clarabel]");
        return ExitCode::from(2);
    };
    let solver = match args.next().as_deref() {
        Some("clarabel") => QpSolver::Clarabel,
        _ => QpSolver::Auto,
    };
    match report(&path, solver) {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            // In words (`Display`), as the `vcz` binary prints its errors.
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The line `main` prints (the test calls it too).
fn report(path: &str, solver: QpSolver) -> Result<String, Box<dyn std::error::Error>> {
    let world = World::load(path)?;
    let mut ctrl = sim::vcz_controller_with(&world, None, solver)?;
    let options = RunOptions {
        record_trace: false,
        qp_solver: solver,
        ..RunOptions::default()
    };
    let run = sim::run_with(&world, &mut ctrl, "vcz", &options)?;
    let s = ctrl.qp().screen_stats();
    Ok(format!(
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
    ))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_example_reports_the_paper_worlds_qp_paths() {
        let line = super::report("worlds/paper.toml", vcz::control::qp::QpSolver::Auto)
            .expect("the paper world runs");
        assert!(line.starts_with("worlds/paper.toml (Auto): "), "{line}");
        assert!(line.contains("handed to clarabel"), "{line}");
    }
}
