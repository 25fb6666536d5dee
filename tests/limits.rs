//! Work limits known before the work starts (issue #11): each world or argument below passed
//! `vcz check` (or clap) and then panicked, hung or ran out of memory. Each must now be refused
//! with exit code 2 and a message naming the number and the limit, within seconds.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use vcz::report::trace::{INITIAL_ROWS, Trace};
use vcz::sim::{Imperfections, LimitError, Limits, RunOptions, SimError};
use vcz::stress::falsify;

/// Longer than any refusal takes, far shorter than any of the old runs.
const PATIENCE: Duration = Duration::from_secs(30);

use crate::support::cli::root;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vcz-limits-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).expect("a scratch folder");
    d
}

/// `worlds/<base>` with each `(prefix, line)` replacing the first line that starts with it.
fn world(name: &str, base: &str, edits: &[(&str, &str)]) -> PathBuf {
    let text = std::fs::read_to_string(root().join("worlds").join(base)).expect("a world");
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for (prefix, line) in edits {
        let at = lines
            .iter()
            .position(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("{base} has no line starting with {prefix}"));
        lines[at] = line.to_string();
    }
    let path = scratch(name).join("world.toml");
    std::fs::write(&path, lines.join("\n") + "\n").expect("write the world");
    path
}

/// Runs the binary (writing into `out` for commands that write), killing it (and failing)
/// if it takes longer than [`PATIENCE`].
fn vcz(args: &[&str], out: &Path) -> (Option<i32>, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_vcz"));
    cmd.args(args);
    if ["run", "stress", "falsify"].contains(&args[0]) {
        cmd.arg("--out").arg(out);
    }
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vcz");
    let started = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait for vcz") {
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                use std::io::Read;
                let _ = e.read_to_string(&mut err);
            }
            return (status.code(), err);
        }
        if started.elapsed() > PATIENCE {
            let _ = child.kill();
            let _ = child.wait();
            panic!("vcz {args:?} still running after {PATIENCE:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Asserts a clean refusal: exit code 2, no panic, and every `needle` in the message.
fn refused(name: &str, args: &[&str], needles: &[&str]) {
    let out = scratch(name).join("out");
    let (code, err) = vcz(args, &out);
    assert!(!err.contains("panicked"), "vcz {args:?} panicked:\n{err}");
    assert_eq!(code, Some(2), "vcz {args:?}:\n{err}");
    for n in needles {
        assert!(err.contains(n), "vcz {args:?}: no `{n}` in:\n{err}");
    }
}

fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

/// Horizons and steps inside their ranges can still ask for more steps than the limit: the
/// run is refused before it starts. Past their ranges they are refused where written.
#[test]
fn huge_horizons_and_tiny_steps_are_refused_before_the_run() {
    for (name, edits, needles) in [
        (
            "h6",
            vec![("horizon", "horizon = 1e6")],
            vec!["1e9 steps", "limit of 10000000", "--max-steps"],
        ),
        (
            "h6dt6",
            vec![("horizon", "horizon = 1e6"), ("dt", "dt = 1e-6")],
            vec!["1e12 steps", "limit of 10000000", "--max-steps"],
        ),
        (
            "h16",
            vec![("horizon", "horizon = 1e16")],
            vec!["within [1e-6, 1e6] s, found 1e16"],
        ),
        (
            "h308",
            vec![("horizon", "horizon = 1e308")],
            vec!["within [1e-6, 1e6] s, found 1e308"],
        ),
        (
            "dt9",
            vec![("dt", "dt = 1e-9")],
            vec!["within [1e-6, 1] s, found 1e-9"],
        ),
        (
            "dt320",
            vec![("dt", "dt = 1e-320")],
            vec!["within [1e-6, 1] s"],
        ),
    ] {
        let w = world(name, "paper.toml", &edits);
        refused(name, &["run", s(&w)], &needles);
    }
}

#[test]
fn max_steps_is_the_limit_and_has_a_range() {
    let paper = root().join("worlds/paper.toml");
    refused(
        "ms100",
        &["run", s(&paper), "--max-steps", "100"],
        &["10000 steps", "limit of 100 "],
    );
    refused("ms0", &["run", s(&paper), "--max-steps", "0"], &["1..="]);
    let w = world("cmp", "paper.toml", &[("horizon", "horizon = 1e6")]);
    refused("cmp", &["compare", s(&w)], &["1e9 steps", "--max-steps"]);
}

#[test]
fn rigid_worlds_with_long_horizons_or_dense_gusts_are_refused() {
    let w = world("g6", "gusts.toml", &[("horizon", "horizon = 1e6")]);
    refused("g6", &["run", s(&w)], &["240000000 steps", "--max-steps"]);
    let w = world("g9", "gusts.toml", &[("horizon", "horizon = 1e9")]);
    refused("g9", &["run", s(&w)], &["within [1e-6, 1e6] s, found 1e9"]);
    let rate = "gusts = { strength = 12.0, rate = 1e6, duration = 0.4 }";
    let w = world("rate", "gusts.toml", &[("gusts", rate)]);
    refused(
        "rate",
        &["run", s(&w)],
        &["rate 1000000 per s", "limit of 1000000"],
    );
    // Calm in the base world, but the campaign draws a strength for every episode.
    let calm = "gusts = { strength = 0.0, rate = 1e6, duration = 0.4 }";
    let w = world("calm", "gusts.toml", &[("gusts", calm)]);
    refused(
        "calm",
        &["stress", s(&w), "--runs", "2", "--quiet"],
        &["rate 1000000 per s", "limit of 1000000"],
    );
}

#[test]
fn campaigns_whose_ranges_pass_a_limit_are_refused_whole() {
    for (name, line, needle, past_a_limit) in [
        (
            "d15",
            "control_delay = [0, 1e15]",
            "reaches [0, 1e15], outside the allowed [0, 1e6]",
            false,
        ),
        (
            "dmax",
            "control_delay = 9223372036854775807",
            "outside the allowed [0, 1e6]",
            false,
        ),
        (
            "sdt",
            "dt = [1e-320, 0.01]",
            "reaches [1e-320, 0.01], outside the allowed [1e-6, 1]",
            false,
        ),
        ("sdt6", "dt = [1e-6, 0.01]", "is 12000000", true),
    ] {
        let w = world(name, "gusts.toml", &[("control_delay", line)]);
        // A range the schema refuses is an error at its line; one it allows but that would
        // pass a work limit names the limit and how to raise it.
        let needles: &[&str] = if past_a_limit {
            &[needle, "--max-steps"]
        } else {
            &[needle]
        };
        refused(name, &["stress", s(&w), "--runs", "2", "--quiet"], needles);
        refused(
            &format!("{name}-f"),
            &["falsify", s(&w), "--budget", "2", "--quiet"],
            &[needle],
        );
    }
}

#[test]
fn search_and_campaign_counts_are_refused_outside_their_ranges() {
    let g = root().join("worlds/gusts.toml");
    let g = s(&g);
    for (name, args, needle) in [
        ("b0", vec!["falsify", g, "--budget", "0"], "1..=1000000"),
        ("b4e9", vec!["falsify", g, "--budget", "4000000000"], "1..="),
        (
            "bmax",
            vec!["falsify", g, "--budget", "18446744073709551615"],
            "1..=",
        ),
        ("p0", vec!["falsify", g, "--population", "0"], "1..="),
        (
            "pgtb",
            vec!["falsify", g, "--budget", "3", "--population", "4"],
            "--population 4 is outside 1..=3",
        ),
        ("j1000", vec!["falsify", g, "--jobs", "1000"], "1..=256"),
        ("j0", vec!["stress", g, "--jobs", "0"], "1..=256"),
        ("r0", vec!["stress", g, "--runs", "0"], "1..="),
    ] {
        refused(name, &args, &[needle]);
    }
    // A count from the world file is held to the same range as the flag.
    let w = world("runs", "gusts.toml", &[("runs", "runs = 100000000000")]);
    refused(
        "runs",
        &["stress", s(&w), "--quiet"],
        &["100000000000 episodes", "1..=10000000"],
    );
}

#[test]
fn the_library_refuses_before_running_and_never_preallocates() {
    // `Trace::new` once reserved `rows * width` floats: a capacity overflow for huge counts.
    let t = Trace::new(3, 2, usize::MAX / 2);
    assert!(t.capacity() <= INITIAL_ROWS, "{}", t.capacity());
    let w = vcz::World::load(root().join("worlds/paper.toml")).expect("paper world");
    let delayed = RunOptions {
        imperfections: Imperfections {
            control_delay: 1 << 50,
            ..Imperfections::default()
        },
        ..RunOptions::default()
    };
    assert!(matches!(
        vcz::sim::run(&w, &delayed),
        Err(SimError::Limit(LimitError::Delay { .. }))
    ));
    let tight = RunOptions {
        limits: Limits {
            max_steps: 9_999,
            ..Limits::default()
        },
        ..RunOptions::default()
    };
    assert!(matches!(
        vcz::sim::run(&w, &tight),
        Err(SimError::Limit(LimitError::Steps { max: 9_999, .. }))
    ));
    let exact = RunOptions {
        limits: Limits {
            max_steps: 10_000,
            ..Limits::default()
        },
        ..RunOptions::default()
    };
    assert!(
        vcz::sim::run(&w, &exact).is_ok(),
        "10 000 steps fit a limit of 10 000"
    );
}

#[test]
fn the_library_refuses_bad_counts_with_plain_messages() {
    let opts = |budget, population| falsify::Options {
        budget,
        seed: 1,
        jobs: None,
        out: PathBuf::new(),
        progress: false,
        world_file: String::new(),
        unchecked: false,
        population,
        admissible_only: false,
        limits: Limits::default(),
        controller: None,
    };
    // Each refusal names the number and the range it must be in (`falsify --help` says the
    // same); a population's bound is the budget, so raising the budget raises it.
    let refused = |budget, population| match falsify::sizes(&opts(budget, population)) {
        Ok(sizes) => panic!("budget {budget}, population {population:?} ran as {sizes:?}"),
        Err(e) => e.to_string(),
    };
    assert_eq!(refused(0, None), "--budget 0 is outside 1..=1000000");
    assert_eq!(
        refused(u64::MAX, None),
        "--budget 18446744073709551615 is outside 1..=1000000"
    );
    assert_eq!(
        refused(10, Some(0)),
        "--population 0 is outside 1..=10 (at most the budget)"
    );
    assert_eq!(
        refused(10, Some(11)),
        "--population 11 is outside 1..=10 (at most the budget)"
    );
    assert_eq!(falsify::sizes(&opts(10, Some(7))).ok(), Some((10, 7)));
    assert_eq!(falsify::sizes(&opts(200, None)).ok(), Some((200, 40)));
    let e = vcz::stress::campaign::pool(Some(1000)).expect_err("1000 jobs refused");
    assert_eq!(e.to_string(), "--jobs 1000 is outside 1..=256");
}

/// Mutation survivor (issue #23, `sim/mod.rs` `Imperfections::of`): a delay the world file
/// states (`[imperfections]`) is the run's, and refused before running like the option's.
#[test]
fn a_world_files_own_delay_is_refused_like_the_options() {
    let text = std::fs::read_to_string(root().join("worlds/paper.toml")).expect("paper world");
    let text = format!("{text}\n[imperfections]\ncontrol_delay = {}\n", 1u64 << 50);
    let w = vcz::World::parse(&text, std::path::Path::new("delayed.toml")).expect("parses");
    assert_eq!(
        RunOptions::default().imperfections_for(&w).control_delay,
        1 << 50
    );
    assert!(matches!(
        vcz::sim::run(&w, &RunOptions::default()),
        Err(SimError::Limit(LimitError::Delay { .. }))
    ));
}
