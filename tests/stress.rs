//! Stress campaigns end to end, through the binary: replay, determinism across `--jobs`,
//! shard merge, Ctrl-C, and falsification against random search.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const RIGID: &str = "tests/fixtures/stress/rigid_crossing.toml";
const ODE: &str = "tests/fixtures/stress/crossing.toml";

use crate::support::cli::{
    episode_lines as lines, json, root, s, tmp_path as tmp, vcz_done as vcz,
};

/// Runs a printed replay command into `out` and returns its summary.json.
fn replay(command: &str, out: &Path) -> Value {
    let words: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(words[..2], ["vcz", "run"], "{command}");
    let mut args = words[1..].to_vec();
    args.extend(["--out", s(out)]);
    vcz(&args);
    // The result folder's stamp is not part of the episode's outcome.
    let mut summary = json(&out.join("summary.json"));
    summary.as_object_mut().map(|m| m.remove("run_id"));
    summary
}

/// `vcz stress WORLD --runs R --seed S --out OUT --quiet EXTRA...`, finished (0 or 1).
fn stress(world: &str, runs: u64, seed: u64, out: &Path, extra: &[&str]) {
    let (runs, seed) = (runs.to_string(), seed.to_string());
    let mut args = vec!["stress", world, "--runs", &runs, "--seed", &seed];
    args.extend(["--out", s(out), "--quiet"]);
    args.extend(extra);
    vcz(&args);
}

fn episode_summary(lines: &[String], episode: u64) -> Value {
    lines
        .iter()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .find(|v| v["episode"] == episode)
        .expect("episode present")["summary"]
        .clone()
}

#[test]
fn worst_episode_replays_exactly() {
    let dir = tmp("replay");
    stress(RIGID, 6, 1, &dir, &["--jobs", "2", "--keep-traces"]);
    let campaign = json(&dir.join("campaign.json"));
    let all = lines(&dir.join("episodes.jsonl"));
    assert_eq!(all.len(), 6);
    let worst = campaign["stats"]["worst"].as_array().unwrap();
    assert_eq!(worst.len(), 5);
    for w in &worst[..2] {
        let i = w["episode"].as_u64().unwrap();
        let command = w["command"].as_str().unwrap();
        assert_eq!(command, format!("vcz run {RIGID} --seed 1 --episode {i}"));
        let replayed = replay(command, &dir.join(format!("replay-{i}")));
        assert_eq!(
            replayed,
            episode_summary(&all, i),
            "episode {i} replays differently"
        );
        let read = |p: PathBuf| std::fs::read(p).expect("a trace");
        assert!(
            read(dir.join(format!("replay-{i}/trace.csv")))
                == read(dir.join(format!("traces/episode-{i}.csv"))),
            "episode {i}'s replayed trace is not bit-identical to the campaign's"
        );
    }
}

#[test]
fn jobs_do_not_change_episodes() {
    let one = tmp("jobs1");
    let two = tmp("jobs2");
    stress(RIGID, 8, 7, &one, &["--jobs", "1"]);
    stress(RIGID, 8, 7, &two, &["--jobs", "2"]);
    let (a, b) = (
        lines(&one.join("episodes.jsonl")),
        lines(&two.join("episodes.jsonl")),
    );
    assert_eq!(a.len(), 8);
    assert_eq!(a, b, "--jobs 1 and --jobs 2 gave different episodes");
    let (ca, cb) = (
        json(&one.join("campaign.json")),
        json(&two.join("campaign.json")),
    );
    assert_eq!(ca["stats"], cb["stats"]);
}

#[test]
fn merged_shards_equal_one_run() {
    let single = tmp("single");
    stress(ODE, 9, 3, &single, &[]);
    let mut dirs = Vec::new();
    for k in 0..3 {
        let d = tmp(&format!("shard{k}"));
        stress(ODE, 9, 3, &d, &["--shard", &format!("{k}/3")]);
        let c = json(&d.join("campaign.json"));
        assert_eq!(c["shard"], format!("{k}/3"));
        assert_eq!(c["finished"], 3);
        dirs.push(d);
    }
    let merged = tmp("merged");
    let mut args = vec!["merge", "--out", s(&merged)];
    args.extend(dirs.iter().map(|d| s(d)));
    vcz(&args);
    let (mut a, mut b) = (
        json(&single.join("campaign.json")),
        json(&merged.join("campaign.json")),
    );
    for v in [&mut a, &mut b] {
        v.as_object_mut().unwrap().remove("run");
    }
    assert_eq!(a, b, "the merged summary differs from the single run's");
    assert_eq!(
        lines(&single.join("episodes.jsonl")),
        lines(&merged.join("episodes.jsonl"))
    );
    // Both summaries come from the same `summarize`, so also hold the merged one against
    // numbers recounted here from its own lines, by another route.
    let parsed: Vec<Value> = lines(&merged.join("episodes.jsonl"))
        .iter()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let mut episodes: Vec<u64> = parsed
        .iter()
        .map(|v| v["episode"].as_u64().unwrap())
        .collect();
    episodes.sort_unstable();
    assert_eq!(episodes, (0..9).collect::<Vec<u64>>(), "every episode once");
    let st = &b["stats"];
    assert_eq!(st["episodes"], 9);
    let verdict = |v: &str| {
        parsed
            .iter()
            .filter(|l| l["summary"]["verdict"] == v)
            .count() as u64
    };
    assert_eq!(st["counts"]["verdict_certified"], verdict("certified"));
    assert_eq!(st["counts"]["violated"], verdict("violated"));
    assert_eq!(st["counts"]["inconclusive"], verdict("inconclusive"));
    let min = parsed
        .iter()
        .filter_map(|l| l["summary"]["min_clearance"].as_f64())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(st["min_clearance"]["min"].as_f64(), Some(min));

    // Two shards of three are a partial merge that says so (and is refused without --partial;
    // see tests/results.rs).
    let partial = tmp("partial");
    vcz(&[
        "merge",
        "--partial",
        "--out",
        s(&partial),
        s(&dirs[0]),
        s(&dirs[2]),
    ]);
    let p = json(&partial.join("campaign.json"));
    assert_eq!(p["shard"], "0/3+2/3");
    assert_eq!(p["planned"], 6);
    assert_eq!(p["stats"]["episodes"], 6);
}

#[test]
fn merge_refuses_another_campaign() {
    let a = tmp("other-a");
    let b = tmp("other-b");
    stress(ODE, 2, 1, &a, &["--shard", "0/2"]);
    stress(ODE, 2, 2, &b, &["--shard", "1/2"]);
    let out = Command::new(env!("CARGO_BIN_EXE_vcz"))
        .args(["merge", "--out", s(&tmp("other-m")), s(&a), s(&b)])
        .current_dir(root())
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("another campaign"));
}

#[cfg(unix)]
#[test]
fn ctrl_c_keeps_whole_lines_and_a_summary() {
    let dir = tmp("interrupt");
    let mut child = Command::new(env!("CARGO_BIN_EXE_vcz"))
        .args([
            "stress",
            ODE,
            "--runs",
            "100000",
            "--jobs",
            "2",
            "--quiet",
            "--out",
            s(&dir),
        ])
        .current_dir(root())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let file = dir.join("episodes.jsonl");
    let start = std::time::Instant::now();
    while std::fs::read_to_string(&file).map_or(0, |t| t.lines().count()) < 3 {
        assert!(start.elapsed().as_secs() < 120, "no episodes finished");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.ends_with('\n'));
    let n = text
        .lines()
        .inspect(|l| drop(serde_json::from_str::<Value>(l).expect("whole line")))
        .count();
    let c = json(&dir.join("campaign.json"));
    assert_eq!(c["interrupted"], true);
    assert_eq!(c["finished"], n as u64);
    assert_eq!(c["stats"]["episodes"], n as u64);
    assert!(n < 100000);
}

#[test]
fn ranges_past_the_limit_fail_and_the_worst_replays() {
    let dir = tmp("past-limit");
    stress(RIGID, 20, 1, &dir, &[]);
    let c = json(&dir.join("campaign.json"));
    let certified = c["stats"]["success"]["count"].as_u64().unwrap();
    assert!(
        certified < 20,
        "a campaign past the force limit should show failures"
    );
    assert!(c["stats"]["counts"]["confinement_lost"].as_u64().unwrap() > 0);
    // A success is a certified verdict with the guarantee intact in an admissible world,
    // counted from the lines themselves: saturated or inadmissible episodes never count.
    let honest = std::fs::read_to_string(dir.join("episodes.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .filter(|v| {
            v["summary"]["verdict"] == "certified"
                && v["summary"]["guarantee"]["status"] == "intact"
                && v["inadmissible"].as_array().is_some_and(|a| a.is_empty())
        })
        .count() as u64;
    assert_eq!(certified, honest);
    let o = &c["stats"]["outcomes"];
    let split: u64 = [
        "certified",
        "certified_void",
        "inadmissible",
        "violated",
        "inconclusive",
        "error",
    ]
    .iter()
    .map(|k| o[*k].as_u64().unwrap())
    .sum();
    assert_eq!(split, 20, "the outcome classes split the campaign");

    let f = tmp("falsify");
    vcz(&[
        "falsify",
        RIGID,
        "--budget",
        "40",
        "--seed",
        "1",
        "--out",
        s(&f),
        "--quiet",
    ]);
    let r = json(&f.join("falsify.json"));
    // Which method wins is measured over ten seeds in `cem_against_random_over_ten_seeds`;
    // one seed shows only that both searches ran and found failures past the limit.
    let cem = &r["cem"]["worst"];
    assert!(r["cem"]["failures"].as_u64() > Some(0));
    assert!(r["random"]["failures"].as_u64() > Some(0));

    // The worst case replays exactly from its printed command.
    let k = cem["eval"].as_u64().unwrap();
    let evals: Vec<Value> = std::fs::read_to_string(f.join("evaluations.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let method = if k < r["population"].as_u64().unwrap() {
        "random"
    } else {
        "cem"
    };
    let found = evals
        .iter()
        .find(|v| v["method"] == method && v["episode"] == k)
        .expect("the worst evaluation is logged");
    let replayed = replay(cem["command"].as_str().unwrap(), &f.join("replay"));
    assert_eq!(replayed, found["summary"]);
}

/// CEM's worst clearance, random's, CEM found the worse case, evaluations to the first
/// failure for CEM and random.
type SeedResult = (f64, f64, bool, Option<u64>, Option<u64>);

/// One falsification per seed.
fn falsify_seed(seed: u64) -> SeedResult {
    let f = tmp(&format!("falsify-seed{seed}"));
    let seed_text = seed.to_string();
    vcz(&[
        "falsify",
        RIGID,
        "--budget",
        "24",
        "--seed",
        &seed_text,
        "--out",
        s(&f),
        "--quiet",
    ]);
    let r = json(&f.join("falsify.json"));
    let clearance = |m: &str| {
        r[m]["worst"]["min_clearance"]
            .as_f64()
            .unwrap_or(f64::INFINITY)
    };
    let evals: Vec<Value> = lines(&f.join("evaluations.jsonl"))
        .iter()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // A failure: anything but a certified verdict with the guarantee intact.
    let first_failure = |m: &str| {
        evals
            .iter()
            .filter(|e| e["method"] == m)
            .position(|e| {
                !(e["summary"]["verdict"] == "certified"
                    && e["summary"]["guarantee"]["status"] == "intact")
            })
            .map(|i| i as u64 + 1)
    };
    (
        clearance("cem"),
        clearance("random"),
        r["worse"] == "cem",
        first_failure("cem"),
        first_failure("random"),
    )
}

/// The falsifier against random search over ten seeds, each search with its own episodes:
/// an ARCH-style table (runs to the first failure, success rate of finding one, the worst
/// clearances), printed. The claim pinned is the median: CEM's worst clearance is no larger
/// than random search's. (Its win count is reported, not asserted: at this budget it is about
/// even.)
#[test]
fn cem_against_random_over_ten_seeds() {
    let rows: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = (1..=10u64)
            .map(|seed| scope.spawn(move || (seed, falsify_seed(seed))))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut table = String::from(
        "falsify vs random, rigid_crossing, budget 24 per method\n  seed  cem clearance  random clearance  worse  cem runs to 1st failure  random runs to 1st failure\n",
    );
    let show = |n: Option<u64>| n.map_or("-".to_string(), |n| n.to_string());
    for (seed, (c, r, cem_worse, fc, fr)) in &rows {
        table += &format!(
            "  {seed:>4}  {c:>13.4}  {r:>16.4}  {:>5}  {:>23}  {:>26}\n",
            if *cem_worse { "cem" } else { "rand" },
            show(*fc),
            show(*fr)
        );
    }
    let wins = rows.iter().filter(|r| r.1.2).count();
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[4] + v[5]) / 2.0
    };
    let (mc, mr) = (
        median(rows.iter().map(|r| r.1.0).collect()),
        median(rows.iter().map(|r| r.1.1).collect()),
    );
    let found =
        |pick: fn(&SeedResult) -> Option<u64>| rows.iter().filter(|r| pick(&r.1).is_some()).count();
    table += &format!(
        "  cem wins {wins}/10; median worst clearance cem {mc:.4}, random {mr:.4}; \
         a failure found: cem {}/10, random {}/10\n",
        found(|r| r.3),
        found(|r| r.4)
    );
    eprintln!("{table}");
    assert!(mc <= mr, "{table}");
}
