//! Issue #23: every tool a one-body world has, a world of several bodies has: `vcz falsify`,
//! `vcz tune` and `vcz calibrate` on `worlds/swap4.toml` (its `[stress]` drawn per body), each
//! with its negative twin, and the falsifier's counterexample replayed bit for bit.

use crate::support::cli::{code, json, root, s, stderr, tmp, vcz};
use std::path::Path;

const SWAP4: &str = "worlds/swap4.toml";

/// swap4 with communication off, written into `dir`: every run voids the guarantee.
fn swap4_off(dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(root().join(SWAP4)).expect("swap4");
    assert!(text.contains("communication = \"on\""));
    let path = dir.join("swap4_off.toml");
    std::fs::write(
        &path,
        text.replace("communication = \"on\"", "communication = \"off\""),
    )
    .expect("write");
    path
}

fn falsify(world: &str, out: &Path) -> std::process::Output {
    let args = [
        "falsify",
        world,
        "--budget",
        "4",
        "--population",
        "2",
        "--jobs",
        "2",
        "--quiet",
        "--out",
        s(out),
        "--unchecked",
    ];
    vcz(&args)
}

#[test]
fn falsify_searches_every_body_s_ranges_and_its_worst_case_replays() {
    let dir = tmp("falsify");
    let out = dir.join("f");
    let o = falsify(SWAP4, &out);
    assert_eq!(code(&o), 0, "swap4 holds: {}", stderr(&o));
    let report = json(&out.join("falsify.json"));
    let params: Vec<&str> = report["campaign"]["parameters"]
        .as_array()
        .expect("parameters")
        .iter()
        .filter_map(|p| p.as_str())
        .collect();
    for body in ["sw", "se", "ne", "nw"] {
        assert!(
            params.iter().any(|p| p.starts_with(&format!("{body}."))),
            "{body}: {params:?}"
        );
    }
    let lines = std::fs::read_to_string(out.join("evaluations.jsonl")).expect("log");
    assert_eq!(
        lines.lines().count(),
        4 + 4 - 2,
        "both methods' evaluations"
    );
    // The CEM worst case replays from its command, with the logged clearance, bit for bit.
    let worst = &report["cem"]["worst"];
    let command = worst["command"].as_str().expect("command");
    let words: Vec<&str> = command.split_whitespace().skip(1).collect();
    let replay = dir.join("replay");
    let mut args = words.clone();
    args.extend(["--out", s(&replay), "--json"]);
    let o = vcz(&args);
    assert!(matches!(code(&o), 0 | 1), "{command}: {}", stderr(&o));
    let replayed: serde_json::Value =
        serde_json::from_slice(&o.stdout).expect("replay prints JSON");
    assert_eq!(
        replayed["summary"]["min_clearance"].as_f64(),
        worst["min_clearance"].as_f64(),
        "{command}"
    );
    assert_eq!(
        replayed["summary"]["bodies"].as_array().map(Vec::len),
        Some(4),
        "the replay runs every body"
    );
}

#[test]
fn falsify_on_a_fleet_without_communication_finds_failures() {
    let dir = tmp("falsify-off");
    let world = swap4_off(&dir);
    let out = dir.join("f");
    let o = falsify(s(&world), &out);
    assert_eq!(code(&o), 1, "a counterexample: {}", stderr(&o));
    let report = json(&out.join("falsify.json"));
    let failures = report["random"]["failures"].as_u64().expect("failures");
    assert_eq!(
        failures, 4,
        "no evaluation keeps the guarantee without communication"
    );
}

#[test]
fn tune_writes_the_one_set_of_gains_into_every_body() {
    let dir = tmp("tune");
    let out = dir.join("tuned.toml");
    let o = vcz(&[
        "tune",
        SWAP4,
        "--budget",
        "3",
        "--runs",
        "2",
        "--eval-runs",
        "2",
        "--out",
        s(&out),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let printed = String::from_utf8_lossy(&o.stdout).into_owned();
    let tuned = printed
        .lines()
        .find(|l| l.starts_with("tuned "))
        .expect("the tuned gains are printed")
        .to_string();
    let fleet = vcz::world::bodies::Fleet::load(&out).expect("the tuned file loads");
    assert_eq!(fleet.body_count(), 4);
    for w in &fleet.bodies {
        let c = w.controller.cascade.as_ref().expect("a cascade");
        assert!(
            tuned.contains(&format!("k1 = {:.4}", c.k1.0))
                && tuned.contains(&format!("k2 = {:.4}", c.k2.0)),
            "{tuned} vs {c:?}"
        );
    }
    let before = std::fs::read_to_string(root().join(SWAP4)).expect("swap4");
    let after = std::fs::read_to_string(&out).expect("tuned");
    assert_eq!(
        before.lines().count(),
        after.lines().count(),
        "only numbers change"
    );
}

#[test]
fn tune_refuses_bodies_that_state_different_gains() {
    let dir = tmp("tune-mixed");
    let text = std::fs::read_to_string(root().join(SWAP4)).expect("swap4");
    let mixed = text.replacen("k1 = 2.0", "k1 = 3.0", 1);
    assert_ne!(mixed, text);
    let world = dir.join("mixed.toml");
    std::fs::write(&world, mixed).expect("write");
    let out = dir.join("tuned.toml");
    let o = vcz(&[
        "tune",
        s(&world),
        "--budget",
        "2",
        "--runs",
        "1",
        "--out",
        s(&out),
    ]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("one set for every body"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}

#[test]
fn calibrate_counts_a_fleet_and_its_sampled_episodes_as_cases() {
    let o = vcz(&["calibrate", SWAP4, "--campaign", SWAP4, "--runs", "3"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        table.contains("(4 cases)"),
        "one world and three episodes: {table}"
    );
    // Without communication every case fails: the table says so in its last column's twin.
    let dir = tmp("calibrate-off");
    let world = swap4_off(&dir);
    let o = vcz(&["calibrate", s(&world), "--gaps"]);
    let table = String::from_utf8_lossy(&o.stdout).into_owned();
    // An inadmissible world predicts nothing: the run is left out with words, and nothing
    // remains to tabulate.
    assert_eq!(code(&o), 2, "{table}{}", stderr(&o));
    assert!(stderr(&o).contains("ran no case"), "{}", stderr(&o));
}

#[test]
fn compare_obstacles_is_the_one_body_tool_and_says_so() {
    let o = vcz(&["compare", SWAP4, "--obstacles", "ball,shape"]);
    assert_eq!(code(&o), 2);
    let e = stderr(&o);
    assert!(e.contains("on one body") && e.contains("has 4"), "{e}");
    let o = vcz(&[
        "compare",
        "worlds/paper_rigid.toml",
        "--obstacles",
        "ball,shape",
    ]);
    assert!(matches!(code(&o), 0 | 1), "{}", stderr(&o));
}
