//! Result folders that do not lie (issue #11), through the binary: one whole set per folder,
//! stale temporaries cleaned, mixed or cut sets refused, merge checks, episode folders.
//! Names, exit codes and plant errors are in tests/exit_codes.rs.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::support::cli::{code, fnv, json, root, s, stderr, tmp, vcz, vcz_in, xxh3};

const PAPER: &str = "worlds/paper.toml";
const CROSSING: &str = "tests/fixtures/stress/crossing.toml";

/// Runs `world` into `dir` and checks it ran to a verdict.
fn run_into(world: &str, dir: &Path) {
    let o = vcz(&["run", world, "--out", s(dir)]);
    assert!([0, 1].contains(&code(&o)), "{}", stderr(&o));
}

#[test]
fn two_runs_at_once_into_one_folder_leave_one_whole_set() {
    let base = tmp("race");
    let dir = base.join("shared");
    for round in 0..3 {
        let spawn = |w: &str| {
            Command::new(env!("CARGO_BIN_EXE_vcz"))
                .args(["run", w, "--out", s(&dir)])
                .current_dir(root())
                .output()
        };
        let (a, b) = std::thread::scope(|sc| {
            let a = sc.spawn(|| spawn(PAPER));
            let b = sc.spawn(|| spawn(CROSSING));
            (a.join().unwrap(), b.join().unwrap())
        });
        // One writer at a time (issue #25): a run that finds the other writing is refused
        // with exit 2, naming it (its pid, or, caught between taking the lock and writing its
        // pid there, that it has not yet); at least one runs to a verdict.
        let (a, b) = (a.expect("ran"), b.expect("ran"));
        let mut ran = 0;
        for o in [&a, &b] {
            let named = |e: &str| {
                e.contains("another vcz is writing this folder (pid ")
                    || e.contains(
                        "another vcz is writing this folder (a process that has not yet \
                         written its pid)",
                    )
            };
            match code(o) {
                0 | 1 => ran += 1,
                2 => assert!(named(&stderr(o)), "round {round}: {}", stderr(o)),
                _ => panic!("round {round}: {}", stderr(o)),
            }
        }
        assert!(ran >= 1, "round {round}: neither ran");
        // Whichever won, the folder is one run: its summary, world and manifest agree.
        let summary = json(&dir.join("summary.json"));
        let manifest = json(&dir.join("manifest.json"));
        assert_eq!(summary["run_id"], manifest["run_id"], "round {round}");
        let world = std::fs::read_to_string(dir.join("world.toml")).expect("world");
        let name = summary["world"].as_str().unwrap();
        assert!(
            world.contains(&format!("name = \"{name}\"")),
            "round {round}"
        );
        let o = vcz(&["replay", s(&dir)]);
        assert_eq!(code(&o), 0, "round {round}: {}", stderr(&o));
        let left: Vec<_> = std::fs::read_dir(&base)
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .filter(|n| n.to_string_lossy().contains(".tmp-"))
            .collect();
        assert!(left.is_empty(), "round {round}: temporaries left: {left:?}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_killed_runs_temporaries_are_cleaned_by_the_next_run() {
    let base = tmp("stale");
    let dir = base.join("run");
    run_into(PAPER, &dir);
    // What a killed run leaves: a folder being built, and an old-style hidden temporary file.
    let dead = base.join("run.tmp-0123456789abcdef-999999999");
    std::fs::create_dir_all(&dead).unwrap();
    std::fs::write(dead.join("trace.csv"), "t,x1\n0,0\n").unwrap();
    let hidden = dir.join(".trace.csv.tmp-999999999");
    std::fs::write(&hidden, "partial").unwrap();
    // A temporary of a writer still alive (this test process) is left alone.
    let live = base.join(format!("run.tmp-0123456789abcdef-{}", std::process::id()));
    std::fs::create_dir_all(&live).unwrap();
    run_into(PAPER, &dir);
    assert!(!dead.exists(), "a dead run's folder is left");
    assert!(!hidden.exists(), "a dead run's temporary file is left");
    assert!(live.exists(), "a live writer's folder was removed");
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_folder_that_is_not_a_result_set_is_not_replaced() {
    let base = tmp("user");
    let dir = base.join("mine");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "keep me").unwrap();
    let o = vcz(&["run", PAPER, "--out", s(&dir)]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(dir.join("notes.txt").exists());
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn replacing_a_run_keeps_the_folders_inside_it() {
    let base = tmp("nested");
    let dir = base.join("w");
    run_into(PAPER, &dir);
    std::fs::create_dir_all(dir.join("stress")).unwrap();
    std::fs::write(dir.join("stress/campaign.json"), "{}").unwrap();
    std::fs::write(dir.join("trajectory.png"), "old figure").unwrap();
    run_into(PAPER, &dir);
    assert!(
        dir.join("stress/campaign.json").exists(),
        "a campaign inside was lost"
    );
    assert!(
        !dir.join("trajectory.png").exists(),
        "an old run's figure survived"
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn plot_and_replay_refuse_a_mixed_set() {
    let base = tmp("mixed");
    let (a, b) = (base.join("a"), base.join("b"));
    run_into(PAPER, &a);
    run_into(CROSSING, &b);
    std::fs::copy(b.join("world.toml"), a.join("world.toml")).unwrap();
    for cmd in ["plot", "replay"] {
        let o = vcz(&[cmd, s(&a)]);
        assert_eq!(code(&o), 2, "{cmd} accepted another run's world");
        assert!(stderr(&o).contains("world.toml"), "{cmd}: {}", stderr(&o));
    }
    // Another run's summary under this run's manifest.
    run_into(PAPER, &a);
    std::fs::copy(b.join("summary.json"), a.join("summary.json")).unwrap();
    let o = vcz(&["replay", s(&a)]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("summary.json"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}

/// Cuts `trace.csv` at a line boundary, leaving `keep` lines.
fn cut_trace(dir: &Path, keep: usize) -> String {
    let text = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let cut: String = text.lines().take(keep).map(|l| format!("{l}\n")).collect();
    std::fs::write(dir.join("trace.csv"), &cut).unwrap();
    cut
}

#[test]
fn plot_and_replay_refuse_a_cut_trace() {
    let base = tmp("cut");
    let dir = base.join("a");
    run_into(PAPER, &dir);
    let cut = cut_trace(&dir, 50);
    for cmd in ["plot", "replay"] {
        let o = vcz(&[cmd, s(&dir)]);
        assert_eq!(code(&o), 2, "{cmd} accepted a cut trace");
        assert!(stderr(&o).contains("trace.csv"), "{}", stderr(&o));
    }
    // Even with a manifest that agrees with the cut file, the row count gives it away.
    let mut m = json(&dir.join("manifest.json"));
    for f in m["files"].as_array_mut().unwrap() {
        if f["name"] == "trace.csv" {
            f["bytes"] = cut.len().into();
            f["xxh3_64"] = xxh3(cut.as_bytes()).into();
        }
    }
    std::fs::write(dir.join("manifest.json"), m.to_string()).unwrap();
    let o = vcz(&["replay", s(&dir)]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("rows"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}

/// Rewrites the manifest's entries as manifests listed them before XXH3 (FNV-1a 64 only).
fn as_fnv_manifest(dir: &Path) {
    let mut m = json(&dir.join("manifest.json"));
    for f in m["files"].as_array_mut().unwrap() {
        let bytes = std::fs::read(dir.join(f["name"].as_str().unwrap())).unwrap();
        let entry = f.as_object_mut().unwrap();
        entry.remove("xxh3_64");
        entry.insert("fnv1a64".into(), fnv(&bytes).into());
    }
    std::fs::write(dir.join("manifest.json"), m.to_string()).unwrap();
}

#[test]
fn manifests_list_xxh3_and_older_fnv_manifests_still_verify() {
    // XXH3-64's published value for no bytes: the manifest's hash is the standard one.
    assert_eq!(xxh3(b""), "2d06800538d394c2");
    let base = tmp("hashes");
    let dir = base.join("a");
    run_into(PAPER, &dir);
    let m = json(&dir.join("manifest.json"));
    for f in m["files"].as_array().unwrap() {
        let bytes = std::fs::read(dir.join(f["name"].as_str().unwrap())).unwrap();
        assert_eq!(f["xxh3_64"], xxh3(&bytes).as_str(), "{f}");
        assert!(f.get("fnv1a64").is_none(), "{f}");
    }
    as_fnv_manifest(&dir);
    let o = vcz(&["replay", s(&dir)]);
    assert_eq!(code(&o), 0, "an older manifest refused: {}", stderr(&o));
    // Its negative twin: the older hash is checked, not just accepted.
    let mut m = json(&dir.join("manifest.json"));
    m["files"][1]["fnv1a64"] = "0000000000000000".into();
    std::fs::write(dir.join("manifest.json"), m.to_string()).unwrap();
    let o = vcz(&["replay", s(&dir)]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("is not the file of run"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&base);
}

fn shard(world: &Path, k: &str, out: &Path) {
    let o = vcz(&[
        "stress",
        s(world),
        "--runs",
        "6",
        "--shard",
        k,
        "--quiet",
        "--out",
        s(out),
    ]);
    assert!([0, 1].contains(&code(&o)), "{}", stderr(&o));
}

#[test]
fn merge_refuses_foreign_stray_and_missing_shards() {
    let base = tmp("merge");
    let world = root().join(CROSSING);
    // The same name, another world: one more word in its description.
    let other = base.join("crossing.toml");
    let text = std::fs::read_to_string(&world).unwrap();
    std::fs::write(
        &other,
        text.replace("Stress fixture:", "Stress fixture, edited:"),
    )
    .unwrap();
    let (a, b, c) = (base.join("a"), base.join("b"), base.join("c"));
    shard(&world, "0/2", &a);
    shard(&world, "1/2", &b);
    shard(&other, "1/2", &c);
    let merge = |dirs: &[&Path], extra: &[&str]| {
        let mut args = vec!["merge"];
        args.extend(dirs.iter().map(|d| s(d)));
        let out = base.join("merged");
        args.extend(["--out", s(&out)]);
        args.extend(extra);
        vcz(&args)
    };
    let o = merge(&[&a, &b], &[]);
    assert!([0, 1].contains(&code(&o)), "a whole set: {}", stderr(&o));
    let o = merge(&[&a, &c], &[]);
    assert_eq!(code(&o), 2, "merged another world's shard");
    assert!(stderr(&o).contains("another campaign"), "{}", stderr(&o));
    let o = merge(&[&a], &[]);
    assert_eq!(code(&o), 2, "merged an incomplete set");
    assert!(stderr(&o).contains("--partial"), "{}", stderr(&o));
    let o = merge(&[&a], &["--partial"]);
    assert!([0, 1].contains(&code(&o)), "--partial: {}", stderr(&o));
    let merged = json(&base.join("merged/campaign.json"));
    // Marked as covering only its shard.
    assert_eq!(merged["shard"], "0/2", "{merged}");
    assert_eq!(merged["finished"], 3, "{merged}");
    // An episode past `runs`, and one outside the folder's shard.
    let lines = std::fs::read_to_string(b.join("episodes.jsonl")).unwrap();
    for (from, to, why) in [
        ("\"episode\":1,", "\"episode\":21,", "past"),
        ("\"episode\":1,", "\"episode\":2,", "not in"),
    ] {
        assert!(lines.contains(from));
        std::fs::write(b.join("episodes.jsonl"), lines.replacen(from, to, 1)).unwrap();
        let o = merge(&[&a, &b], &["--partial"]);
        assert_eq!(code(&o), 2, "merged a stray episode");
        assert!(stderr(&o).contains(why), "{}", stderr(&o));
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn episode_folders_reproduce_their_episode_and_kinds_do_not_share() {
    let base = tmp("episode");
    std::fs::copy(root().join(CROSSING), base.join("crossing.toml")).unwrap();
    for flag in ["--episode", "--eval"] {
        let o = vcz_in(&base, &["run", "crossing.toml", "--seed", "3", flag, "2"]);
        assert!([0, 1].contains(&code(&o)), "{}", stderr(&o));
    }
    let (ep, ev) = (
        base.join("out/crossing/stress-episode-2"),
        base.join("out/crossing/falsify-eval-2"),
    );
    assert!(ep.join("episode.json").is_file() && ev.join("episode.json").is_file());
    assert_ne!(
        json(&ep.join("manifest.json"))["run_id"],
        json(&ev.join("manifest.json"))["run_id"]
    );
    // The folder's world file alone gives the same trace.
    let again = base.join("again");
    let o = vcz_in(
        &base,
        &[
            "run",
            s(&ep.join("world.toml")),
            "--unchecked",
            "--out",
            s(&again),
        ],
    );
    assert!([0, 1].contains(&code(&o)), "{}", stderr(&o));
    let read = |p: PathBuf| std::fs::read(p).unwrap();
    assert!(
        read(again.join("trace.csv")) == read(ep.join("trace.csv")),
        "not reproduced"
    );
    assert!(
        std::fs::read_to_string(ep.join("world.toml"))
            .unwrap()
            .contains("[imperfections]")
    );
    let _ = std::fs::remove_dir_all(&base);
}
