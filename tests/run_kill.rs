//! `vcz run` killed at random moments (issue #11): the output folder is then either one whole
//! verified set or holds no result files, and the next run cleans what the killed one left
//! (its `NAME.tmp-RUNID-PID` folder with a half-streamed trace) and writes the whole set.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use vcz::report::set;

const RESULTS: [&str; 4] = ["trace.csv", "summary.json", "world.toml", "manifest.json"];

use crate::support::cli::root;

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("run-kill")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch");
    d
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// The paper world with a longer horizon (30,000 steps, a trace of about 13 MB), so that a
/// kill often lands while the trace streams.
fn long_world(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("worlds/paper.toml")).expect("paper");
    let text = text.replacen("horizon = 10.0", "horizon = 30.0", 1);
    assert!(
        text.contains("horizon = 30.0"),
        "the paper world's horizon line moved"
    );
    let p = dir.join("paper_long.toml");
    std::fs::write(&p, text).expect("world written");
    p
}

fn run(world: &Path, out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vcz"));
    c.args(["run", s(world), "--out", s(out)])
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    c
}

fn finished(world: &Path, out: &Path) {
    let status = run(world, out).status().expect("vcz runs");
    assert!(matches!(status.code(), Some(0 | 1)), "vcz run: {status:?}");
}

/// A small deterministic generator for the kill moments.
fn next(state: &mut u64) -> u64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    *state >> 33
}

/// The folder is a whole set equal to the reference, or holds no result file at all.
fn whole_or_empty(dir: &Path, reference: &[u8]) -> bool {
    if dir.join("manifest.json").exists() {
        set::verify(dir, &RESULTS[..3]).expect("a listed set is whole");
        let trace = std::fs::read(dir.join("trace.csv")).expect("trace.csv");
        assert!(trace == reference, "a whole set with another trace");
        return true;
    }
    for r in RESULTS {
        assert!(
            !dir.join(r).exists(),
            "{r} without a manifest in {}",
            dir.display()
        );
    }
    false
}

fn temporaries(parent: &Path, dir: &Path) -> Vec<String> {
    let names = |d: &Path| -> Vec<String> {
        std::fs::read_dir(d).map_or_else(
            |_| Vec::new(),
            |es| {
                es.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .filter(|n| n.contains(".tmp-"))
                    .collect()
            },
        )
    };
    let mut v = names(parent);
    v.extend(names(dir));
    v
}

fn kill_loop(tries: u64, seed: u64) {
    let base = tmp(&format!("loop-{seed}"));
    let world = long_world(&base);
    let whole = base.join("whole");
    let start = Instant::now();
    finished(&world, &whole);
    let span = start.elapsed().as_millis() as u64 + 50;
    let reference = std::fs::read(whole.join("trace.csv")).expect("reference trace");
    let (mut sets, mut empties, mut left) = (0, 0, 0);
    let mut state = seed;
    for t in 0..tries {
        let parent = base.join(format!("try-{t}"));
        let dir = parent.join("paper");
        // Every other try replaces an older whole set.
        if t % 2 == 1 {
            finished(&world, &dir);
        }
        let wait = next(&mut state) % span;
        let mut child = run(&world, &dir).spawn().expect("vcz starts");
        std::thread::sleep(Duration::from_millis(wait));
        let _ = child.kill();
        let _ = child.wait();
        if whole_or_empty(&dir, &reference) {
            sets += 1;
        } else {
            empties += 1;
        }
        left += usize::from(!temporaries(&parent, &dir).is_empty());
        // The next run cleans up after the killed one and writes the whole set.
        finished(&world, &dir);
        assert!(
            whole_or_empty(&dir, &reference),
            "try {t}: no set after a full run"
        );
        let stale = temporaries(&parent, &dir);
        assert!(stale.is_empty(), "try {t}: left behind {stale:?}");
        let _ = std::fs::remove_dir_all(&parent);
    }
    eprintln!(
        "{tries} kills: {sets} whole sets, {empties} without results, {left} left temporaries"
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn sigkill_of_run_at_random_moments_leaves_a_whole_set_or_none() {
    kill_loop(4, 21);
}

#[test]
#[ignore = "50 kills, about a minute"]
fn sigkill_of_run_fifty_times() {
    kill_loop(50, 22);
}

/// `vcz run` has a signal handler (issue #25; it once ended with 143, the shell's code for a
/// SIGTERM): SIGTERM while the trace streams ends it with 130, the partial trace removed, the
/// folder's older set kept whole, and no temporary or lock file left.
#[test]
fn sigterm_of_run_exits_130_and_keeps_the_folder_whole() {
    let base = tmp("sigterm");
    let world = long_world(&base);
    let reference = base.join("whole");
    finished(&world, &reference);
    let reference = std::fs::read(reference.join("trace.csv")).expect("reference trace");
    for with_old_set in [false, true] {
        let parent = base.join(format!("old-{with_old_set}"));
        let dir = parent.join("paper");
        if with_old_set {
            finished(&world, &dir);
        }
        let mut child = run(&world, &dir).spawn().expect("vcz starts");
        // Signalled once the trace streams: its temporary folder is there.
        let started = Instant::now();
        while temporaries(&parent, &dir).is_empty() {
            assert!(
                started.elapsed() < Duration::from_secs(30),
                "never streamed"
            );
            std::thread::sleep(Duration::from_millis(1));
        }
        // SAFETY: `kill` with the id of a child this test spawned and has not yet waited on.
        let sent = unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
        assert_eq!(sent, 0, "SIGTERM sent");
        let status = child.wait().expect("vcz ends");
        assert_eq!(status.code(), Some(130), "{status:?}");
        assert_eq!(whole_or_empty(&dir, &reference), with_old_set);
        let left = temporaries(&parent, &dir);
        assert!(left.is_empty(), "left behind {left:?}");
        let lock = vcz::report::lock::lock_path(&dir).expect("a lock path");
        assert!(!lock.exists(), "left its lock file");
    }
    let _ = std::fs::remove_dir_all(&base);
}
