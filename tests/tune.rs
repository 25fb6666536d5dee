//! `vcz tune`: the search finds gains that work where the world's own fail, on a seed it did
//! not tune on; it refuses to evaluate on its tuning seed and never writes over a file.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use vcz::World;
use vcz::stress::tune::{self, Options};

use crate::support::cli;

/// `worlds/misaligned.toml` with its actuator rotated by 80 degrees: at 240 Hz the world's
/// `k2 = 40` overshoots the velocity funnel at once (the pre-flight says so).
fn rotated80() -> World {
    World::parse(&cli::rotated_misaligned(80.0), Path::new("rotated80.toml")).expect("parses")
}

fn options(seed: u64) -> Options {
    Options {
        budget: 16,
        runs: 2,
        seed,
        eval_seed: seed + 100,
        eval_runs: 4,
        limits: vcz::sim::Limits::default(),
    }
}

#[test]
fn tuning_lifts_the_gusts_campaign_on_seeds_it_did_not_tune_on() {
    let stop = AtomicBool::new(false);
    let world = World::load(cli::root().join("worlds/gusts.toml")).expect("gusts");
    let o = Options {
        budget: 12,
        runs: 12,
        seed: 21,
        eval_seed: 22,
        eval_runs: 24,
        limits: vcz::sim::Limits::default(),
    };
    let r = tune::tune(&world, &o, &stop).expect("tunes");
    let (before, after) = (r.before.rate.unwrap_or(0.0), r.after.rate.unwrap_or(0.0));
    assert!(
        after > before + 0.2,
        "{:?} -> {:?}: before {:?}, after {:?}",
        r.original,
        r.tuned,
        r.before,
        r.after
    );
    // The tuned world is what the report says, and it runs certified as written.
    assert_eq!(tune::gains_of(&r.world).expect("gains"), r.tuned);
    let run = vcz::sim::run(&r.world, &vcz::sim::RunOptions::default()).expect("runs");
    vcz::check_certified(&run.summary).expect("the tuned world is certified");
}

#[test]
fn tuning_is_deterministic_in_its_seed() {
    let stop = AtomicBool::new(false);
    let mut o = options(9);
    o.budget = 5;
    let a = tune::tune(&rotated80(), &o, &stop).expect("tunes");
    let b = tune::tune(&rotated80(), &o, &stop).expect("tunes");
    assert_eq!(a.tuned, b.tuned);
    assert_eq!(a.after, b.after);
}

#[test]
fn the_evaluation_seed_must_differ_from_the_tuning_seed() {
    let stop = AtomicBool::new(false);
    let mut o = options(3);
    o.eval_seed = 3;
    let e = tune::tune(&rotated80(), &o, &stop).expect_err("refused");
    assert!(e.to_string().contains("evaluation seed"), "{e}");
}

#[test]
fn the_cli_writes_a_new_file_and_never_over_one() {
    let dir = cli::tmp("tune-cli");
    let out = dir.join("paper.tuned.toml");
    let args = [
        "tune",
        "worlds/paper.toml",
        "--budget",
        "2",
        "--runs",
        "1",
        "--eval-runs",
        "1",
        "--out",
        cli::s(&out),
    ];
    let first = cli::vcz(&args);
    assert_eq!(cli::code(&first), 0, "{}", cli::stderr(&first));
    let text = std::fs::read_to_string(&out).expect("tuned world written");
    World::parse(&text, &out).expect("the tuned world is a world file");
    let printed = String::from_utf8_lossy(&first.stdout).into_owned();
    assert!(printed.contains("Wilson 95 %"), "{printed}");
    let second = cli::vcz(&args);
    assert_eq!(cli::code(&second), 2);
    assert!(cli::stderr(&second).contains("never writes over"));
    assert_eq!(std::fs::read_to_string(&out).expect("kept"), text);
    let _ = std::fs::remove_dir_all(&dir);
}
