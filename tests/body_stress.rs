//! `vcz stress` on a multi-body world, through the binary: each body's draws, determinism
//! across `--jobs`, shards merged into the one-piece summary, a worst episode replayed bit
//! for bit, a fleet counted a failure when a pair touches, refused keys; and `vcz run --json`
//! on a fleet.

use serde_json::Value;
use std::path::{Path, PathBuf};

use crate::support::cli::{
    code, episode_lines as lines, json, s, stderr, tmp, tmp_path, vcz, vcz_done,
};

const SWAP4: &str = "worlds/swap4.toml";

fn stress(world: &str, extra: &[&str], out: &Path) -> std::process::Output {
    let mut args = vec!["stress", world, "--quiet", "--out", s(out)];
    args.extend(extra);
    vcz_done(&args)
}

#[test]
fn every_body_draws_its_own_and_jobs_change_nothing() {
    let (one, two) = (tmp_path("jobs1"), tmp_path("jobs2"));
    stress(SWAP4, &["--runs", "6", "--seed", "3", "--jobs", "1"], &one);
    stress(SWAP4, &["--runs", "6", "--seed", "3", "--jobs", "2"], &two);
    let (a, b) = (
        lines(&one.join("episodes.jsonl")),
        lines(&two.join("episodes.jsonl")),
    );
    assert_eq!(a.len(), 6);
    assert_eq!(a, b, "--jobs 1 and --jobs 2 gave different episodes");
    let c = json(&one.join("campaign.json"));
    assert_eq!(c["stats"], json(&two.join("campaign.json"))["stats"]);
    let names: Vec<&str> = c["campaign"]["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap())
        .collect();
    for body in ["sw", "se", "ne", "nw"] {
        assert!(
            names.contains(&format!("{body}.mass").as_str()),
            "{names:?}"
        );
    }
    // Bodies draw independently: no two bodies' masses agree in an episode.
    let first: Value = serde_json::from_str(&a[0]).unwrap();
    let masses: Vec<f64> = ["sw", "se", "ne", "nw"]
        .iter()
        .map(|b| first["params"][format!("{b}.mass")].as_f64().unwrap())
        .collect();
    for (i, m) in masses.iter().enumerate() {
        assert!(!masses[..i].contains(m), "masses {masses:?}");
    }
}

#[test]
fn merged_shards_equal_one_piece() {
    let whole = tmp_path("whole");
    stress(
        SWAP4,
        &["--runs", "5", "--seed", "9", "--jobs", "2"],
        &whole,
    );
    let shards: Vec<PathBuf> = (0..2).map(|k| tmp_path(&format!("shard{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        let shard = format!("{k}/2");
        stress(SWAP4, &["--runs", "5", "--seed", "9", "--shard", &shard], d);
    }
    let merged = tmp_path("merged");
    let out = vcz(&["merge", "--out", s(&merged), s(&shards[0]), s(&shards[1])]);
    assert!(matches!(code(&out), 0 | 1), "{}", stderr(&out));
    assert_eq!(
        lines(&merged.join("episodes.jsonl")),
        lines(&whole.join("episodes.jsonl"))
    );
    assert_eq!(
        json(&merged.join("campaign.json"))["stats"],
        json(&whole.join("campaign.json"))["stats"]
    );
}

#[test]
fn worst_episode_replays_bit_for_bit() {
    let dir = tmp_path("replay");
    stress(
        SWAP4,
        &["--runs", "4", "--seed", "1", "--keep-traces"],
        &dir,
    );
    let c = json(&dir.join("campaign.json"));
    let worst = &c["stats"]["worst"][0];
    let i = worst["episode"].as_u64().unwrap();
    let command = worst["command"].as_str().unwrap();
    assert_eq!(command, format!("vcz run {SWAP4} --seed 1 --episode {i}"));
    let out = dir.join("replayed");
    let mut args: Vec<&str> = command.split_whitespace().skip(1).collect();
    args.extend(["--out", s(&out)]);
    vcz_done(&args);
    let read = |p: PathBuf| std::fs::read(p).expect("a trace");
    assert!(
        read(out.join("trace.csv")) == read(dir.join(format!("traces/episode-{i}.csv"))),
        "episode {i}'s replayed trace differs from the campaign's"
    );
    // The sampled world file alone replays it too.
    let again = dir.join("again");
    vcz_done(&["run", s(&out.join("world.toml")), "--out", s(&again)]);
    assert!(read(again.join("trace.csv")) == read(out.join("trace.csv")));
    let line: Value = lines(&dir.join("episodes.jsonl"))
        .iter()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .find(|v| v["episode"] == i)
        .unwrap();
    assert_eq!(
        json(&out.join("summary.json"))["verdict"],
        line["summary"]["verdict"]
    );
}

/// `text` with its `[stress]` table (if any) replaced by `table`, written under `dir`.
fn with_stress(world: &str, table: &str, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(world).unwrap();
    let base = text.split("\n[stress]").next().unwrap();
    let path = dir.join("world.toml");
    std::fs::write(&path, format!("{base}\n[stress]\n{table}\n")).unwrap();
    path
}

#[test]
fn a_fleet_failing_as_a_whole_is_a_failed_episode() {
    let dir = tmp("touch");
    let world = with_stress(
        "tests/fixtures/fleet/swap4_no_communication.toml",
        "mass = [0.9, 1.1]",
        &dir,
    );
    let out = dir.join("out");
    let o = vcz(&[
        "stress",
        s(&world),
        "--runs",
        "3",
        "--quiet",
        "--unchecked",
        "--json",
        "--out",
        s(&out),
    ]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["claim"], "fails");
    let c = json(&out.join("campaign.json"));
    let all = &c["stats"];
    assert_eq!(all["admissible_success"]["count"], 0, "{all:#}");
    for l in lines(&out.join("episodes.jsonl")) {
        let l: Value = serde_json::from_str(&l).unwrap();
        // Every body of the twin is on its own, but the fleet is not: its pair judge's (or
        // the lost confinement's) reason is the line's verdict.
        assert_ne!(l["summary"]["verdict"], "certified", "{l}");
        let notes = l["summary"]["notes"].to_string();
        assert!(notes.contains("body against body"), "{l}");
    }
}

#[test]
fn a_true_body_body_touch_is_a_collision() {
    // Head on with communication off: the pair judge finds a true touch in every episode.
    let dir = tmp("headon");
    let world = with_stress(
        "tests/fixtures/fleet/headon_no_communication.toml",
        "mass = [0.9, 1.1]",
        &dir,
    );
    let out = dir.join("out");
    let args = ["--runs", "3", "--unchecked"];
    assert_eq!(code(&stress(s(&world), &args, &out)), 1);
    for l in lines(&out.join("episodes.jsonl")) {
        let l: Value = serde_json::from_str(&l).unwrap();
        let touch = &l["summary"]["pairs"]["first_violation"];
        assert!(touch["depth"].as_f64().unwrap() > 0.0, "{l}");
        assert_eq!(l["summary"]["verdict"], "violated", "{l}");
    }
    let counts = &json(&out.join("campaign.json"))["stats"]["counts"];
    assert_eq!(counts["collided"], 3, "{counts}");
    assert_eq!(counts["certified"], 0, "{counts}");
}

#[test]
fn shared_keys_are_refused_in_words() {
    for (key, table) in [
        ("dt", "dt = [0.004, 0.005]"),
        ("obstacle_speed", "obstacle_speed = [0.9, 1.1]"),
        ("pin", "mass = [0.9, 1.1]\npin = { \"mass\" = 1.0 }"),
    ] {
        let dir = tmp(&format!("refused-{key}"));
        let world = with_stress(SWAP4, table, &dir);
        let o = vcz(&["stress", s(&world), "--runs", "2", "--quiet"]);
        assert_eq!(code(&o), 2, "{key}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("stress.{key}")),
            "{key}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn run_json_on_a_fleet_carries_claim_and_exit() {
    for (world, want) in [
        (SWAP4, 0),
        ("tests/fixtures/fleet/swap4_no_communication.toml", 1),
    ] {
        let out = tmp_path("json");
        let o = vcz(&["run", world, "--json", "--unchecked", "--out", s(&out)]);
        assert_eq!(code(&o), want, "{world}: {}", stderr(&o));
        let v: Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
        assert_eq!(v["command"], "run");
        assert_eq!(v["exit"], want);
        assert_eq!(v["claim"], if want == 0 { "holds" } else { "fails" });
        assert_eq!(v["bodies"], 4);
        assert_eq!(v["summary"]["verdict"], v["verdict"]);
    }
}

/// Issue #23: a fleet campaign draws each body's sensor noise and actuation delay on its own
/// (`sw.position_noise`, `sw.control_delay`, ...), and runs, resumes, merges and replays like
/// a one-body campaign: `--jobs` changes nothing, two shards merged equal the whole, a
/// campaign cut after three lines and resumed gives the whole's lines, and the worst
/// episode's sampled `world.toml` (its bodies' `[bodies.imperfections]`) replays it bit for
/// bit.
#[test]
fn noise_and_delay_per_body_run_resume_merge_and_replay() {
    let dir = tmp("noisy");
    let table = "mass = [0.9, 1.1]\nposition_noise = [0.0, 0.005]\nvelocity_noise = [0.0, 0.01]\ncontrol_delay = [0, 2]";
    let world = with_stress(SWAP4, table, &dir);
    let whole = dir.join("whole");
    stress(
        s(&world),
        &["--runs", "6", "--seed", "4", "--jobs", "2", "--keep-traces"],
        &whole,
    );
    let c = json(&whole.join("campaign.json"));
    let names: Vec<&str> = c["campaign"]["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p.as_str())
        .collect();
    for key in ["sw.position_noise", "ne.velocity_noise", "nw.control_delay"] {
        assert!(names.contains(&key), "{names:?}");
    }
    let a = lines(&whole.join("episodes.jsonl"));
    let one = dir.join("jobs1");
    stress(
        s(&world),
        &["--runs", "6", "--seed", "4", "--jobs", "1"],
        &one,
    );
    assert_eq!(
        lines(&one.join("episodes.jsonl")),
        a,
        "--jobs changed the lines"
    );
    // Shards merged.
    let shards: Vec<PathBuf> = (0..2).map(|k| dir.join(format!("shard{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        let shard = format!("{k}/2");
        stress(
            s(&world),
            &["--runs", "6", "--seed", "4", "--shard", &shard],
            d,
        );
    }
    let merged = dir.join("merged");
    let out = vcz(&["merge", "--out", s(&merged), s(&shards[0]), s(&shards[1])]);
    assert!(matches!(code(&out), 0 | 1), "{}", stderr(&out));
    assert_eq!(lines(&merged.join("episodes.jsonl")), a);
    // Cut after three lines, then resumed.
    let cut = dir.join("cut");
    stress(s(&world), &["--runs", "6", "--seed", "4"], &cut);
    let kept: Vec<String> = std::fs::read_to_string(cut.join("episodes.jsonl"))
        .unwrap()
        .lines()
        .take(3)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(cut.join("episodes.jsonl"), kept.concat()).unwrap();
    stress(s(&world), &["--runs", "6", "--seed", "4", "--resume"], &cut);
    assert_eq!(
        lines(&cut.join("episodes.jsonl")),
        a,
        "resumed lines differ"
    );
    assert_eq!(json(&cut.join("campaign.json"))["run"]["resumed"], 3);
    // The worst episode's sampled world replays its trace bit for bit, noise and delay
    // included.
    let worst = &c["stats"]["worst"][0];
    let i = worst["episode"].as_u64().unwrap();
    let replayed = dir.join("replayed");
    let command = worst["command"].as_str().unwrap();
    let mut args: Vec<&str> = command.split_whitespace().skip(1).collect();
    args.extend(["--out", s(&replayed)]);
    vcz_done(&args);
    let sampled = std::fs::read_to_string(replayed.join("world.toml")).unwrap();
    assert!(sampled.contains("[bodies.imperfections]"), "{sampled}");
    let again = dir.join("again");
    vcz_done(&["run", s(&replayed.join("world.toml")), "--out", s(&again)]);
    let read = |p: PathBuf| std::fs::read(p).expect("a trace");
    assert!(read(again.join("trace.csv")) == read(whole.join(format!("traces/episode-{i}.csv"))));
    // The noise and delay act: the same sampled world without them runs differently.
    let quiet: String = sampled
        .lines()
        .map(|l| match l.split_once(" = ") {
            Some(("position_noise" | "velocity_noise", _)) => {
                format!("{} = 0.0\n", l.split_once(" = ").unwrap().0)
            }
            Some(("control_delay", _)) => "control_delay = 0\n".to_string(),
            _ => format!("{l}\n"),
        })
        .collect();
    assert_ne!(quiet, sampled, "the sampled world states its imperfections");
    let file = dir.join("quiet.toml");
    std::fs::write(&file, quiet).unwrap();
    let silent = dir.join("silent");
    vcz_done(&["run", s(&file), "--out", s(&silent)]);
    assert!(read(silent.join("trace.csv")) != read(again.join("trace.csv")));
}
