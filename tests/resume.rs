//! Campaigns that stop quickly and resume, through the binary: SIGTERM stops within a second
//! at any `--runs`, `--resume` completes an interrupted campaign to the uninterrupted result,
//! a fresh start never mixes two campaigns, and SIGKILL at random moments leaves a folder that
//! is a consistent partial set (or holds no results) and that `--resume` completes.
#![cfg(unix)]

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const ODE: &str = "tests/fixtures/stress/crossing.toml";

use crate::support::cli::{root, s, tmp_path as tmp, vcz};

fn args<'a>(runs: &'a str, seed: &'a str, out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["stress", ODE, "--runs", runs, "--seed", seed, "--jobs", "2"];
    v.extend(["--quiet", "--out", s(out)]);
    v.extend(extra);
    v
}

fn finished(args: &[&str]) {
    let o = vcz(args);
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "vcz {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_vcz"))
        .args(args)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("vcz starts")
}

fn whole_lines(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("episodes.jsonl")).map_or(0, |t| t.matches('\n').count())
}

fn wait_for_lines(dir: &Path, n: usize) {
    let start = Instant::now();
    while whole_lines(dir) < n {
        assert!(start.elapsed().as_secs() < 120, "no episodes finished");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Sends `signal` and returns how long the campaign took to exit, and its code.
fn signal(child: &mut Child, signal: i32) -> (Duration, Option<i32>) {
    let pid = libc::pid_t::try_from(child.id()).expect("a pid");
    let sent = Instant::now();
    // SAFETY: `kill` only sends a signal to our own child process.
    assert_eq!(unsafe { libc::kill(pid, signal) }, 0);
    let status = child.wait().expect("vcz exits");
    (sent.elapsed(), status.code())
}

fn summary(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("campaign.json")).expect("campaign.json");
    serde_json::from_str(&text).expect("campaign.json is whole")
}

/// The summary without its run timing fields.
fn result(dir: &Path) -> Value {
    let mut v = summary(dir);
    v.as_object_mut().expect("an object").remove("run");
    v
}

fn line_set(dir: &Path) -> BTreeSet<String> {
    let text = std::fs::read_to_string(dir.join("episodes.jsonl")).expect("episodes.jsonl");
    let set: BTreeSet<String> = text.lines().map(str::to_string).collect();
    assert_eq!(set.len(), text.lines().count(), "a line appears twice");
    set
}

#[test]
fn sigterm_stops_within_a_second_and_resume_completes_the_campaign() {
    let (whole, cut) = (tmp("whole"), tmp("cut"));
    finished(&args("3000", "5", &whole, &[]));
    let mut child = spawn(&args("3000", "5", &cut, &[]));
    wait_for_lines(&cut, 20);
    let (took, code) = signal(&mut child, libc::SIGTERM);
    assert_eq!(code, Some(130), "an interrupted campaign exits 130");
    assert!(took < Duration::from_millis(1500), "stopping took {took:?}");
    let part = summary(&cut);
    assert_eq!(part["interrupted"], true);
    assert_eq!(part["planned"], 3000);
    let n = whole_lines(&cut) as u64;
    assert!(n < 3000, "the campaign finished before the signal");
    assert_eq!(part["finished"], n, "the partial summary counts the lines");
    assert_eq!(part["stats"]["episodes"], n);
    assert!(line_set(&cut).is_subset(&line_set(&whole)));
    // A torn last line (a write cut by SIGKILL) is dropped, not counted.
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(cut.join("episodes.jsonl"))
        .unwrap();
    std::io::Write::write_all(&mut f, b"{\"episode\": 2999, \"se").unwrap();
    drop(f);
    finished(&args("3000", "5", &cut, &["--resume"]));
    assert_eq!(summary(&cut)["run"]["resumed"], n);
    assert_eq!(line_set(&cut), line_set(&whole));
    assert_eq!(result(&cut), result(&whole));
    assert_eq!(result(&whole)["interrupted"], false);
}

#[test]
fn stopping_and_a_small_shard_do_not_grow_with_runs() {
    // One episode of ten million: its shard is computed, not searched for.
    let one = tmp("one");
    let start = Instant::now();
    finished(&args(
        "10000000",
        "1",
        &one,
        &["--shard", "9999999/10000000"],
    ));
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "{:?}",
        start.elapsed()
    );
    assert_eq!(whole_lines(&one), 1);
    assert_eq!(summary(&one)["finished"], 1);
    let big = tmp("big");
    let mut child = spawn(&args("10000000", "1", &big, &[]));
    wait_for_lines(&big, 5);
    let (took, code) = signal(&mut child, libc::SIGINT);
    assert_eq!(code, Some(130));
    assert!(took < Duration::from_millis(1500), "stopping took {took:?}");
    assert_eq!(summary(&big)["finished"], whole_lines(&big) as u64);
}

#[test]
fn a_fresh_campaign_never_mixes_with_another() {
    let dir = tmp("mix");
    finished(&args("4", "1", &dir, &[]));
    let before = (line_set(&dir), summary(&dir));
    let o = vcz(&args("4", "2", &dir, &[]));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--resume") && err.contains("--force"), "{err}");
    assert_eq!(
        (line_set(&dir), summary(&dir)),
        before,
        "a refusal changed files"
    );
    // Resuming it as another campaign is refused with what differs.
    for (extra, word) in [
        (vec!["--resume"], "seed 1 there, 2 here"),
        (
            vec!["--resume", "--shard", "0/2"],
            "shard none there, 0/2 here",
        ),
    ] {
        let o = vcz(&args("4", "2", &dir, &extra));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(word), "{err}");
    }
    // `--force` replaces it as a whole: the same folder now equals a fresh run of seed 2.
    let fresh = tmp("mix-fresh");
    finished(&args("4", "2", &fresh, &[]));
    std::fs::write(dir.join("episodes.jsonl.extra"), "kept").unwrap();
    finished(&args("4", "2", &dir, &["--force"]));
    assert_eq!(line_set(&dir), line_set(&fresh));
    assert_eq!(result(&dir), result(&fresh));
    assert!(
        dir.join("episodes.jsonl.extra").exists(),
        "a user file was removed"
    );
}

/// A small deterministic generator for the kill moments.
fn next(state: &mut u64) -> u64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    *state >> 33
}

/// Checks `dir` after a SIGKILL: no results, or a summary of this campaign and whole lines of
/// the uninterrupted run (the last may be torn); then completes it and compares.
fn check_killed(dir: &Path, runs: &str, whole: &Path) {
    let text = std::fs::read_to_string(dir.join("episodes.jsonl")).unwrap_or_default();
    if !dir.join("campaign.json").exists() {
        assert!(text.is_empty(), "lines without a summary");
        finished(&args(runs, "7", dir, &[]));
    } else {
        let part = summary(dir);
        assert_eq!(part["campaign"]["seed"], 7);
        assert_eq!(part["campaign"]["runs"].to_string(), runs);
        let reference = line_set(whole);
        let mut lines: Vec<&str> = text.split_inclusive('\n').collect();
        if lines.last().is_some_and(|l| !l.ends_with('\n')) {
            lines.pop();
        }
        for l in &lines {
            assert!(reference.contains(l.trim_end()), "a foreign line: {l}");
        }
        assert!(part["finished"].as_u64() <= Some(lines.len() as u64));
        finished(&args(runs, "7", dir, &["--resume"]));
    }
    assert_eq!(line_set(dir), line_set(whole));
    assert_eq!(result(dir), result(whole));
}

fn kill_loop(tries: u64, seed: u64) {
    let runs = "400";
    let whole = tmp(&format!("kill-whole-{seed}"));
    let start = Instant::now();
    finished(&args(runs, "7", &whole, &[]));
    let span = start.elapsed().as_millis() as u64 + 50;
    let mut state = seed;
    for t in 0..tries {
        let dir = tmp(&format!("kill-{seed}-{t}"));
        let wait = next(&mut state) % span;
        let mut child = spawn(&args(runs, "7", &dir, &[]));
        std::thread::sleep(Duration::from_millis(wait));
        let _ = child.kill();
        let _ = child.wait();
        check_killed(&dir, runs, &whole);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn sigkill_at_random_moments_leaves_a_set_that_resumes() {
    kill_loop(5, 11);
}

#[test]
#[ignore = "50 kills, about a minute"]
fn sigkill_fifty_times() {
    kill_loop(50, 12);
}
