//! Limits on what a run may do, and commands that ran nothing (issue #25): work per step and
//! trace bytes are bounded before a run starts, `check` applies `run`'s limits, and `tune`,
//! `calibrate` and `stress --shard` refuse to "succeed" having run nothing.

use crate::support::cli::{code, root, s, stderr, tmp, vcz};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `worlds/paper.toml` with `extra` appended (more `[[obstacles]]`), written into `dir`.
fn paper_with(dir: &Path, name: &str, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(root().join("worlds/paper.toml")).expect("paper");
    let p = dir.join(name);
    std::fs::write(&p, format!("{text}\n{extra}")).expect("world written");
    p
}

/// 10,000 one-segment walls in a row far below the paper world's path: 10,000 convex parts
/// and 10,000 obstacles, so 50,022 numeric columns a trace row.
fn ten_thousand_walls() -> String {
    (0..10_000)
        .map(|i| {
            let x = -50.0 + 0.01 * f64::from(i);
            format!(
                "[[obstacles]]\nshape = {{ type = \"wall\", points = [[{x}, -40.0], [{x}, -40.005]], \
                 thickness = 0.002 }}\nmotion = {{ type = \"static\", position = [0.0, 0.0] }}\n"
            )
        })
        .collect()
}

#[test]
fn a_ten_thousand_wall_world_is_refused_before_it_starts() {
    let base = tmp("walls");
    let world = paper_with(&base, "walls.toml", &ten_thousand_walls());
    let out = base.join("out");
    let t0 = Instant::now();
    let o = vcz(&["run", s(&world), "--unchecked", "--out", s(&out)]);
    let err = stderr(&o);
    assert_eq!(code(&o), 2, "{err}");
    for needle in [
        "the trace would be about 6.504810416e9 bytes",
        "10001 rows of 50032 columns",
        "limit of 1000000000 bytes",
        "--max-trace-bytes",
    ] {
        assert!(err.contains(needle), "no `{needle}` in: {err}");
    }
    assert!(!out.exists(), "a refused run made its folder");
    assert!(t0.elapsed() < Duration::from_secs(60), "{:?}", t0.elapsed());
    // `check` says the same, and `stress`-style work is bounded too.
    let o = vcz(&["check", s(&world)]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    assert!(stdout(&o).contains("--max-trace-bytes"), "{}", stdout(&o));
    let o = vcz(&["run", s(&world), "--unchecked", "--max-work", "1000000"]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("10002 convex obstacle parts") && stderr(&o).contains("--max-work"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn check_applies_the_limits_run_applies() {
    let paper = root().join("worlds/paper.toml");
    let o = vcz(&["check", s(&paper), "--max-steps", "100"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(
        stdout(&o).contains("10000 steps, more than the limit of 100 "),
        "{}",
        stdout(&o)
    );
    let o = vcz(&["check", s(&paper), "--max-trace-bytes", "1000"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stdout(&o).contains("--max-trace-bytes"), "{}", stdout(&o));
    // What check passes at the defaults, run takes.
    let o = vcz(&["check", s(&paper)]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
    // A horizon that `run` refuses on the step limit is no longer "ok".
    let base = tmp("check");
    let text = std::fs::read_to_string(&paper).unwrap();
    let long = base.join("long.toml");
    std::fs::write(&long, text.replacen("horizon = 10.0", "horizon = 1e6", 1)).unwrap();
    let o = vcz(&["check", s(&long)]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    assert!(stdout(&o).contains("--max-steps"), "{}", stdout(&o));
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn tune_and_calibrate_that_run_nothing_exit_2_and_say_why() {
    let base = tmp("nothing");
    let crossing = root().join("tests/fixtures/stress/crossing.toml");
    let few = ["--budget", "1", "--runs", "1", "--eval-runs", "1"];
    let out = base.join("tuned.toml");
    let mut args = vec!["tune", s(&crossing), "--max-steps", "1", "--out", s(&out)];
    args.extend(few);
    let o = vcz(&args);
    assert_eq!(code(&o), 2, "{}", stdout(&o));
    assert!(stderr(&o).contains("--max-steps"), "{}", stderr(&o));
    assert!(!out.exists(), "an untuned world was written");
    let paper = root().join("worlds/paper.toml");
    let o = vcz(&["calibrate", s(&paper), "--max-steps", "1"]);
    assert_eq!(code(&o), 2, "{}", stdout(&o));
    assert!(
        stderr(&o).contains("ran no case") && stderr(&o).contains("--max-steps"),
        "{}",
        stderr(&o)
    );
    // An output folder that does not exist is found before the search, not after it.
    let missing = base.join("no/such/folder/tuned.toml");
    let mut args = vec!["tune", s(&crossing), "--out", s(&missing)];
    args.extend(["--budget", "48", "--runs", "100", "--eval-runs", "400"]);
    let t0 = Instant::now();
    let o = vcz(&args);
    assert_eq!(code(&o), 2, "{}", stdout(&o));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
    assert!(t0.elapsed() < Duration::from_secs(20), "tuned first");
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_shard_that_selects_no_episode_is_refused() {
    let base = tmp("shard");
    let crossing = root().join("tests/fixtures/stress/crossing.toml");
    let out = base.join("out");
    let o = vcz(&[
        "stress",
        s(&crossing),
        "--runs",
        "2",
        "--shard",
        "2/3",
        "--quiet",
        "--out",
        s(&out),
    ]);
    assert_eq!(code(&o), 2, "{}", stdout(&o));
    assert!(stderr(&o).contains("--shard 2/3 selects no episode of 0..2"));
    let o = vcz(&[
        "stress",
        s(&crossing),
        "--runs",
        "2",
        "--shard",
        "1/3",
        "--quiet",
        "--out",
        s(&out),
    ]);
    assert!([0, 1].contains(&code(&o)), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}

/// `x1*0.001 + ...` of `terms` terms (about 9 bytes a term).
fn long_sum(terms: usize) -> String {
    vec!["x1*0.001"; terms].join("+")
}

/// Parse, validate, the assumptions and the pre-flight warnings (what `vcz check` does) of
/// the paper world with a `terms`-term drift; returns the time taken.
fn check_time(terms: usize) -> Duration {
    let text = std::fs::read_to_string(root().join("worlds/paper.toml")).unwrap();
    let text = text.replacen("\"5*sin(x1*x2)\"", &format!("\"{}\"", long_sum(terms)), 1);
    assert!(text.len() > 9 * terms, "the drift line moved");
    let t0 = Instant::now();
    let w = vcz::World::parse(&text, Path::new("long.toml")).expect("parses");
    let _ = vcz::world::assumptions::check(&w);
    let _ = vcz::world::preflight::warnings(&w);
    t0.elapsed()
}

#[test]
fn a_hundred_thousand_term_expression_checks_in_linear_time_under_a_second() {
    let _warm = check_time(1_000);
    let small = check_time(10_000);
    let big = check_time(100_000);
    // Ten times the terms: about ten times the time when linear, a hundred when quadratic.
    let ratio = big.as_secs_f64() / small.as_secs_f64().max(1e-4);
    eprintln!("check: 10k terms {small:?}, 100k terms {big:?}, ratio {ratio:.1}");
    assert!(ratio < 40.0, "10k terms {small:?}, 100k terms {big:?}");
    assert!(big < Duration::from_secs(1), "100k terms took {big:?}");
}

#[test]
fn an_expression_past_the_length_limit_is_refused_at_its_line() {
    let base = tmp("longest");
    let text = std::fs::read_to_string(root().join("worlds/paper.toml")).unwrap();
    let terms = 120_000;
    let at = text.find("\"5*sin(x1*x2)\"").unwrap();
    let line = text[..at].matches('\n').count() + 1;
    let world = base.join("huge.toml");
    let long = text.replacen("\"5*sin(x1*x2)\"", &format!("\"{}\"", long_sum(terms)), 1);
    std::fs::write(&world, long).unwrap();
    let o = vcz(&["check", s(&world)]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    let out = stdout(&o);
    let length = 9 * terms - 1;
    for needle in [
        format!("huge.toml:{line}:"),
        format!("is {length} bytes long, more than the limit of 1000000 bytes"),
    ] {
        assert!(
            out.contains(&needle),
            "no `{needle}` in {}",
            &out[..out.len().min(600)]
        );
    }
    assert!(out.len() < 2_000, "the message holds the whole expression");
    let _ = std::fs::remove_dir_all(&base);
}

/// A 100-disc grid (`support::grid`), each body's steps well within `--max-work 1000` but the
/// fleet's not: refused before it starts, with the numbers, the peer rows and the flag.
#[test]
fn a_fleet_past_the_work_limit_is_refused_with_its_bodies_peers_and_the_flag() {
    use vcz::sim::{Limits, RunOptions, SimError, limits::peer_rows};
    let text = crate::support::grid::grid_text(100, 6);
    let fleet = vcz::world::bodies::Fleet::parse(&text, Path::new("grid.toml")).expect("parses");
    let peers: u64 = (0..100).map(|i| peer_rows(&fleet.bodies, i)).sum();
    assert!(
        peers > 0 && peers < 100 * 99 / 2,
        "a bound below every pair: {peers}"
    );
    let options = |max_work| RunOptions {
        limits: Limits {
            max_work,
            ..Limits::default()
        },
        ..RunOptions::default()
    };
    let e = vcz::sim::run_fleet(&fleet, &options(1000), None).expect_err("refused");
    let msg = e.to_string();
    assert!(matches!(e, SimError::Limit(_)), "{msg}");
    assert!(
        msg.contains("100 bodies over 6 steps")
            && msg.contains(&format!("{peers} peer rows"))
            && msg.contains("--max-work"),
        "{msg}"
    );
    let units = 6 * (100 + peers);
    assert!(vcz::sim::run_fleet(&fleet, &options(units), None).is_ok());
    assert!(vcz::sim::run_fleet(&fleet, &options(units - 1), None).is_err());
    // Without a zone speed limit, any row may bind: every other zone is counted.
    let free = text.replace("zone_speed_limit = 1.5\n", "");
    let fleet = vcz::world::bodies::Fleet::parse(&free, Path::new("grid.toml")).expect("parses");
    assert_eq!(peer_rows(&fleet.bodies, 0), 99);
}

/// `vcz check` and `vcz stress` apply the fleet's work limit as `vcz run` does: a grid past
/// `--max-work` is refused by both before anything runs, and passes at the defaults.
#[test]
fn check_and_stress_apply_the_fleet_work_limit() {
    let dir = tmp("fleet-work");
    let text = crate::support::grid::grid_text(100, 6);
    let world = dir.join("grid.toml");
    std::fs::write(&world, &text).expect("write");
    let o = vcz(&["check", s(&world), "--max-work", "1000"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stdout(&o).contains("--max-work"), "{}", stdout(&o));
    let o = vcz(&["check", s(&world)]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    let stressed = dir.join("grid_stress.toml");
    std::fs::write(&stressed, format!("{text}\n[stress]\nmass = [0.9, 1.1]\n")).expect("write");
    let out = dir.join("c");
    let o = vcz(&[
        "stress",
        s(&stressed),
        "--runs",
        "2",
        "--max-work",
        "1000",
        "--quiet",
        "--out",
        s(&out),
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("--max-work"), "{}", stderr(&o));
    assert!(!out.join("episodes.jsonl").exists(), "nothing ran");
}
