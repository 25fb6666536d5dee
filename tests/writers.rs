//! One writer per result folder (issue #25): two campaigns into one `--out` once mixed their
//! lines under one `campaign.json`, and a `--force` deleted the other's lines. Now a folder's
//! writer holds an OS lock beside it (`.NAME.lock`, naming its pid and command); a second
//! writer exits 2 naming the holder; a killed holder blocks nobody; and every reader refuses a
//! folder whose lines are not all its `campaign.json`'s.
#![cfg(unix)]

use crate::support::cli::{code, root, s, stderr, tmp, vcz};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use vcz::report::lock::{FolderLock, lock_path};

const CROSSING: &str = "tests/fixtures/stress/crossing.toml";

/// `vcz stress` of the crossing fixture with `seed`, long enough (`--runs` far past what runs
/// before the test stops it) that the winner is still writing when the loser is refused.
fn campaign(seed: &str, runs: &str, out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vcz"));
    c.args(["stress", CROSSING, "--seed", seed, "--runs", runs])
        .args(["--jobs", "1", "--quiet", "--out", s(out)])
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

fn stderr_of(child: &mut Child) -> String {
    use std::io::Read;
    let mut e = String::new();
    if let Some(mut p) = child.stderr.take() {
        let _ = p.read_to_string(&mut e);
    }
    e
}

/// Waits for the first of `children` to exit; returns its index and code.
fn first_exit(children: &mut [Child]) -> (usize, Option<i32>) {
    let started = Instant::now();
    loop {
        for (i, c) in children.iter_mut().enumerate() {
            if let Some(status) = c.try_wait().expect("wait") {
                return (i, status.code());
            }
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "neither campaign ended"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn two_campaigns_into_one_folder_twenty_times_one_runs_the_other_is_refused() {
    let base = tmp("two");
    for round in 0..20 {
        let out = base.join(format!("round-{round}"));
        let mut children = vec![
            campaign("1", "1000000", &out).spawn().expect("a"),
            campaign("2", "1000000", &out).spawn().expect("b"),
        ];
        let (loser, code) = first_exit(&mut children);
        let winner = 1 - loser;
        let err = stderr_of(&mut children[loser]);
        let holder = format!("pid {}", children[winner].id());
        assert_eq!(code, Some(2), "round {round}: the loser ran:\n{err}");
        assert!(
            err.contains("another vcz is writing this folder") && err.contains(&holder),
            "round {round}: the refusal does not name {holder}:\n{err}"
        );
        // The winner is still writing; killed (once it has named its campaign), it leaves a
        // folder of its own lines only.
        let named = Instant::now();
        while !out.join("campaign.json").exists() {
            assert!(named.elapsed() < Duration::from_secs(30), "round {round}");
            std::thread::sleep(Duration::from_millis(2));
        }
        assert!(children[winner].try_wait().expect("wait").is_none());
        let _ = children[winner].kill();
        let _ = children[winner].wait();
        let summary = crate::support::cli::json(&out.join("campaign.json"));
        assert_eq!(
            summary["campaign"]["seed"],
            [1, 2][winner],
            "round {round}: campaign.json is not the winner's"
        );
    }
    // A killed holder's lock dies with it: the next campaign takes the folder at once.
    let out = base.join("round-0");
    assert!(lock_path(&out).unwrap().exists(), "a killed holder's file");
    let o = campaign("3", "2", &out)
        .arg("--force")
        .output()
        .expect("ran");
    assert!([0, 1].contains(&code(&o)), "{}", stderr(&o));
    assert!(
        !lock_path(&out).unwrap().exists(),
        "a finished writer's lock"
    );
    let o = vcz(&["plot", s(&out)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}

/// A folder this test process holds: each writing command is refused with exit 2 naming this
/// process; released, the same command writes.
#[test]
fn run_falsify_stress_and_merge_refuse_a_held_folder() {
    let base = tmp("held");
    let out = base.join("out");
    let me = format!("pid {}", std::process::id());
    let commands: [&[&str]; 4] = [
        &["run", "worlds/paper.toml"],
        &["falsify", CROSSING, "--budget", "4", "--quiet"],
        &["stress", CROSSING, "--runs", "2", "--quiet"],
        &["run", CROSSING, "--episode", "1"],
    ];
    for args in commands {
        let lock = FolderLock::acquire(&out).expect("the test takes the folder");
        let mut full: Vec<&str> = args.to_vec();
        full.extend(["--out", s(&out)]);
        let o = vcz(&full);
        assert_eq!(code(&o), 2, "{args:?} wrote a held folder: {}", stderr(&o));
        assert!(stderr(&o).contains(&me), "{args:?}: {}", stderr(&o));
        drop(lock);
        let o = vcz(&full);
        assert!([0, 1].contains(&code(&o)), "{args:?}: {}", stderr(&o));
        let _ = std::fs::remove_dir_all(&out);
    }
    // `vcz merge` writes its folder under the same rule.
    let shard = base.join("shard");
    let o = vcz(&[
        "stress",
        CROSSING,
        "--runs",
        "2",
        "--quiet",
        "--out",
        s(&shard),
    ]);
    assert!([0, 1].contains(&code(&o)), "{}", stderr(&o));
    let lock = FolderLock::acquire(&out).expect("the test takes the folder");
    let o = vcz(&["merge", s(&shard), "--out", s(&out)]);
    assert_eq!(code(&o), 2, "merged into a held folder: {}", stderr(&o));
    drop(lock);
    let _ = std::fs::remove_dir_all(&base);
}

/// A campaign folder of `seed`, `runs` episodes.
fn folder(base: &Path, name: &str, seed: &str, runs: &str) -> PathBuf {
    let out = base.join(name);
    let o = campaign(seed, runs, &out).output().expect("ran");
    assert!([0, 1].contains(&code(&o)), "{}", stderr(&o));
    out
}

/// Every reader of a campaign folder, with a word its refusal must hold.
fn readers_refuse(dir: &Path, why: &str) {
    let scratch = dir.with_extension("merged");
    let plot = vcz(&["plot", s(dir)]);
    let replay = vcz(&["replay", s(dir)]);
    let merge = vcz(&["merge", s(dir), "--partial", "--out", s(&scratch)]);
    let resume = campaign("1", "6", dir)
        .arg("--resume")
        .output()
        .expect("ran");
    for (name, o) in [
        ("plot", plot),
        ("replay", replay),
        ("merge", merge),
        ("--resume", resume),
    ] {
        assert_eq!(
            code(&o),
            2,
            "{name} accepted a mixed folder: {}",
            stderr(&o)
        );
        assert!(stderr(&o).contains(why), "{name}: {}", stderr(&o));
    }
}

#[test]
fn no_reader_accepts_a_folder_with_foreign_lines() {
    let base = tmp("foreign");
    let mine = folder(&base, "mine", "1", "6");
    let other = folder(&base, "other", "2", "6");
    // The honest folder reads.
    let o = vcz(&["plot", s(&mine)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let lines = std::fs::read_to_string(mine.join("episodes.jsonl")).unwrap();
    let theirs = std::fs::read_to_string(other.join("episodes.jsonl")).unwrap();
    // Built by hand as the race built it: seed 2's lines under seed 1's campaign.json.
    std::fs::write(mine.join("episodes.jsonl"), format!("{lines}{theirs}")).unwrap();
    readers_refuse(&mine, "another campaign");
    // One of seed 2's lines in place of seed 1's own: as many lines as counted.
    let first = theirs.lines().next().unwrap();
    // `{"episode":I,`: the keys are sorted, the episode first.
    let episode = &first[..=first.find(',').expect("a line of fields")];
    let keep: Vec<&str> = lines.lines().filter(|l| !l.starts_with(episode)).collect();
    assert_eq!(keep.len() + 1, lines.lines().count(), "{episode}");
    std::fs::write(
        mine.join("episodes.jsonl"),
        format!("{}\n{first}\n", keep.join("\n")),
    )
    .unwrap();
    readers_refuse(&mine, "another campaign");
    // The same line twice.
    let one = lines.lines().next().unwrap();
    std::fs::write(mine.join("episodes.jsonl"), format!("{lines}{one}\n")).unwrap();
    let o = vcz(&["plot", s(&mine)]);
    assert_eq!(code(&o), 2, "plotted a repeated line: {}", stderr(&o));
    assert!(stderr(&o).contains("appears twice"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}
