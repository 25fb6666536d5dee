//! `[stress] obstacle_heading`: a piecewise-constant turn of each linearly moving obstacle's
//! velocity, one search coordinate per control point. A sampled episode and a searched
//! counterexample replay bit for bit; the heading changes the run (its twin without one,
//! same pace and gust, does not give the same clearance); a heading with nothing to turn,
//! or a piecewise-linear one, is refused in words.

use crate::support::cli::{code, json, s, stderr, tmp, vcz, vcz_done};
use serde_json::Value;
use std::path::{Path, PathBuf};
use vcz::stress::falsify::objective::Objective;

const WINDOW: &str = "tests/fixtures/falsify/crossing_window.toml";
const HEADING: &str =
    "obstacle_heading = { signal = \"piecewise_constant\", points = 3, range = [-0.6, 0.6] }";

/// `crossing_window` with `line` added to its `[stress]` table (after its pace), in `dir`.
fn world_with(dir: &Path, name: &str, line: &str, from_to: (&str, &str)) -> PathBuf {
    let text = std::fs::read_to_string(crate::support::cli::root().join(WINDOW)).expect("fixture");
    let pace = text
        .lines()
        .find(|l| l.starts_with("obstacle_pace"))
        .expect("a pace");
    let text = text
        .replace(pace, &format!("{pace}\n{line}"))
        .replace(from_to.0, from_to.1);
    let file = dir.join(name);
    std::fs::write(&file, text).expect("write");
    file
}

/// Episode `i`'s line of a campaign run into `out`.
fn episode(file: &Path, out: &Path, i: usize) -> Value {
    vcz_done(&[
        "stress",
        s(file),
        "--runs",
        "6",
        "--seed",
        "4",
        "--out",
        s(out),
        "--quiet",
    ]);
    let lines = crate::support::cli::episode_lines(&out.join("episodes.jsonl"));
    serde_json::from_str(&lines[i]).expect("a line")
}

fn bits(v: &Value) -> u64 {
    v.as_f64().expect("a number").to_bits()
}

#[test]
fn a_heading_episode_and_counterexample_replay_bit_for_bit() {
    let dir = tmp("heading");
    let file = world_with(&dir, "heading.toml", HEADING, ("", ""));
    let line = episode(&file, &dir.join("campaign"), 3);
    let params = line["params"].as_object().expect("params");
    assert!(
        params.contains_key("obstacle_heading.crosser.2"),
        "{params:?}"
    );
    let run = dir.join("replay");
    vcz_done(&[
        "run",
        s(&file),
        "--seed",
        "4",
        "--episode",
        "3",
        "--out",
        s(&run),
    ]);
    let replayed = json(&run.join("summary.json"));
    for key in ["min_clearance", "final_distance", "max_zone_error"] {
        assert_eq!(bits(&replayed[key]), bits(&line["summary"][key]), "{key}");
    }
    // The twin without a heading draws the same pace and gust, and runs otherwise.
    let plain = world_with(&dir, "plain.toml", "", ("", ""));
    let twin = episode(&plain, &dir.join("plain-campaign"), 3);
    for (k, v) in twin["params"].as_object().expect("params") {
        assert_eq!(v, &line["params"][k], "{k}");
    }
    assert_ne!(
        bits(&twin["summary"]["min_clearance"]),
        bits(&line["summary"]["min_clearance"]),
        "the heading turned the crosser"
    );
    // A searched counterexample with a heading: pinned, replayed, the same robustness.
    let out = dir.join("trials");
    vcz_done(&[
        "falsify",
        s(&file),
        "--trials",
        "1",
        "--methods",
        "cmaes",
        "--budget",
        "200",
        "--out",
        s(&out),
        "--quiet",
    ]);
    let r = json(&out.join("trials.json"));
    let t = &r["runs"][0];
    let command = t["command"].as_str().expect("CMA-ES falsifies this world");
    let words: Vec<&str> = command.split_whitespace().collect();
    let again = dir.join("counterexample");
    let mut args = words[1..].to_vec();
    args.extend(["--out", s(&again)]);
    let o = vcz(&args);
    assert!(matches!(code(&o), 0 | 1), "{command}: {}", stderr(&o));
    let summary: vcz::Summary = serde_json::from_str(
        &std::fs::read_to_string(again.join("summary.json")).expect("summary"),
    )
    .expect("a summary");
    let rho = Objective::Certified.robustness(Some(&summary));
    assert_eq!(rho.to_bits(), bits(&t["best_robustness"]), "{command}");
    assert!(rho <= 0.0, "{command} falsifies: {rho}");
}

#[test]
fn a_heading_with_nothing_to_turn_or_not_piecewise_constant_is_refused_in_words() {
    let dir = tmp("heading-bad");
    let circling = world_with(
        &dir,
        "circling.toml",
        HEADING,
        (
            "motion = { type = \"linear\", start = [5.0, -9.5], velocity = [0.0, 1.0] }",
            "motion = { type = \"circular\", center = [5.0, -4.0], radius = 2.0, \
             angular_speed = 0.5, phase = 0.0 }",
        ),
    );
    let linear = world_with(
        &dir,
        "linear.toml",
        &HEADING.replace("piecewise_constant", "piecewise_linear"),
        ("", ""),
    );
    for (file, needle) in [
        (&circling, "linearly moving obstacle's velocity"),
        (&linear, "piecewise_constant"),
    ] {
        let o = vcz(&["stress", s(file), "--runs", "2", "--out", s(&dir.join("o"))]);
        assert_eq!(code(&o), 2, "{}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("obstacle_heading") && e.contains(needle), "{e}");
    }
}
