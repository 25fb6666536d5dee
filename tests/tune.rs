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
    assert_eq!(tune::subject_gains(&r.world).expect("gains"), r.tuned);
    let run = vcz::sim::run(r.world.first(), &vcz::sim::RunOptions::default()).expect("runs");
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

/// Two worlds whose own gains certify every tuning episode: the old search kept the first
/// candidate at the top fraction, here the original, so both got the multipliers 1 (and two
/// worlds tuned from one seed always got the same multipliers). The margins now tell the
/// tied candidates apart: `room`'s own gains keep the widest funnel margin, `heavy` (a 4 kg
/// body) gets new ones, and each reports its tie.
#[test]
fn two_worlds_get_their_own_gains_and_ties_are_reported() {
    let stop = AtomicBool::new(false);
    let o = Options {
        budget: 8,
        runs: 1,
        seed: 5,
        eval_seed: 6,
        eval_runs: 1,
        limits: vcz::sim::Limits::default(),
    };
    let tuned = |name: &str| {
        let w = World::load(cli::root().join(format!("worlds/{name}.toml"))).expect("world");
        tune::tune(&w, &o, &stop).expect("tunes")
    };
    let (room, heavy) = (tuned("room"), tuned("heavy"));
    let multipliers = |r: &tune::Report| -> Vec<f64> {
        r.tuned
            .values
            .iter()
            .zip(&r.original.values)
            .map(|(t, o)| t / o)
            .collect()
    };
    assert_ne!(
        multipliers(&room),
        multipliers(&heavy),
        "each world its own gains"
    );
    for r in [&room, &heavy] {
        assert!(r.tied >= 2 && r.tied <= r.candidates, "tied {}", r.tied);
        assert_eq!(r.tuned_tuning.rate.rate, Some(1.0));
        assert!(r.tuned_tuning.xi_margin.is_some() && r.tuned_tuning.clearance.is_some());
    }
    assert_ne!(
        heavy.tuned, heavy.original,
        "the margin, not the draw order, chose"
    );
}

/// `worlds/heavy.toml` with comments of the user's own (its gains are retuned at this seed,
/// as above): the tuned file is the source line for line, but for the numbers of the tuned
/// keys (each line's key, layout and comment kept).
#[test]
fn a_tuned_file_differs_from_its_source_only_in_the_tuned_numbers() {
    let dir = cli::tmp("tune-diff");
    let source = std::fs::read_to_string(cli::root().join("worlds/heavy.toml"))
        .expect("world")
        .replace(
            "[controller.cascade]\n",
            "# my gains\n[controller.cascade]\n",
        )
        .replace("k1 = 2.0", "k1   =  2.0 # the outer gain");
    assert!(source.contains("# the outer gain"), "{source}");
    let (src, out) = (dir.join("heavy.toml"), dir.join("heavy.tuned.toml"));
    std::fs::write(&src, &source).expect("written");
    let args = [
        "tune",
        cli::s(&src),
        "--budget",
        "6",
        "--runs",
        "1",
        "--eval-runs",
        "1",
        "--out",
        cli::s(&out),
    ];
    let run = cli::vcz(&args);
    assert_eq!(cli::code(&run), 0, "{}", cli::stderr(&run));
    let tuned = std::fs::read_to_string(&out).expect("tuned");
    let printed = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(printed.contains("tied "), "{printed}");
    let (a, b): (Vec<&str>, Vec<&str>) = (source.lines().collect(), tuned.lines().collect());
    assert_eq!(b.len(), a.len(), "{tuned}");
    let keys = ["k1", "k2", "rho0", "rho_inf", "decay"];
    let mut changed = Vec::new();
    for (x, y) in a.iter().zip(&b) {
        if x == y {
            continue;
        }
        // The same line but for one number: what precedes and follows it is kept.
        let number = |l: &str| {
            let i = l.find('=').expect("a key line") + 1;
            let rest = &l[i..];
            let start = rest.len() - rest.trim_start().len();
            let len = rest[start..]
                .find(|c: char| !(c.is_ascii_digit() || ".-+eE".contains(c)))
                .unwrap_or(rest.len() - start);
            (l[..i + start].to_string(), l[i + start + len..].to_string())
        };
        assert_eq!(number(x), number(y), "`{x}` -> `{y}`");
        let key = x.split('=').next().expect("key").trim();
        assert!(keys.contains(&key), "`{x}` -> `{y}` is not a tuned key");
        changed.push(key.to_string());
    }
    assert!(
        !changed.is_empty(),
        "the failing gains were changed:\n{tuned}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
