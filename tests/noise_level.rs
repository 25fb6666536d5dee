//! The obstacle sensor's noise level over time (`world::noise_level`, issue #27 item 2: a
//! sensor-noise level as an input signal): a level of 1 throughout is the constant noise bit
//! for bit; a level changes the measurements; a level past 1 puts the noise past the bound
//! the estimator is told and voids the run, in words; a drawn level replays bit for bit from
//! `(seed, episode)`; bad levels are refused with their place.

use crate::support::cli::{code, json, root, s, stderr, tmp, vcz, vcz_done};
use serde_json::Value;
use std::path::{Path, PathBuf};

const SENSED: &str = "worlds/orbits_sensed.toml";

/// `orbits_sensed` with `level` after its position noise and `stress` appended, in `dir`.
fn world_with(dir: &Path, name: &str, level: &str, stress: &str) -> PathBuf {
    let text = std::fs::read_to_string(root().join(SENSED)).expect("orbits_sensed");
    let noise = "obstacle_position_noise = 0.05";
    assert!(text.contains(noise), "orbits_sensed states its noise");
    let mut text = text.replacen(noise, &format!("{noise}\n{level}"), 1);
    text.push_str(stress);
    let file = dir.join(name);
    std::fs::write(&file, text).expect("write");
    file
}

/// `vcz run FILE --out DIR` (a void run exits 1), its trace's bytes and summary.
fn run(file: &Path, out: &Path, extra: &[&str]) -> (Vec<u8>, Value) {
    let mut args = vec!["run", s(file), "--out", s(out)];
    args.extend(extra);
    let o = vcz(&args);
    assert!(matches!(code(&o), 0 | 1), "{}", stderr(&o));
    let trace = std::fs::read(out.join("trace.csv")).expect("trace");
    (trace, json(&out.join("summary.json")))
}

#[test]
fn a_level_of_one_is_the_constant_noise_and_a_level_changes_the_run() {
    let dir = tmp("noise-level");
    let plain = world_with(&dir, "plain.toml", "", "");
    let one = world_with(
        &dir,
        "one.toml",
        "obstacle_noise_level = { signal = \"piecewise_constant\", values = [1.0, 1.0] }",
        "",
    );
    let ramp = world_with(
        &dir,
        "ramp.toml",
        "obstacle_noise_level = { signal = \"piecewise_linear\", values = [0.0, 1.0, 0.2] }",
        "",
    );
    let (a, sa) = run(&plain, &dir.join("a"), &[]);
    let (b, sb) = run(&one, &dir.join("b"), &[]);
    assert!(a == b, "a level of 1 throughout is the constant noise");
    assert_eq!(sa["min_clearance"], sb["min_clearance"]);
    let (c, sc) = run(&ramp, &dir.join("c"), &[]);
    assert!(a != c, "the ramp changed the measurements");
    assert_eq!(sc["guarantee"]["status"], "intact", "{sc}");
    // The replayed world holds the level, and runs to the same bytes.
    let world = std::fs::read_to_string(dir.join("c/world.toml")).expect("world.toml");
    assert!(world.contains("obstacle_noise_level"), "{world}");
    let (d, _) = run(&dir.join("c/world.toml"), &dir.join("d"), &[]);
    assert!(c == d, "world.toml replays the level");
}

#[test]
fn a_level_past_one_voids_the_run_in_words() {
    let dir = tmp("noise-level-past");
    let past = world_with(
        &dir,
        "past.toml",
        "obstacle_noise_level = { signal = \"piecewise_constant\", values = [1.0, 2.0] }",
        "",
    );
    let (_, summary) = run(&past, &dir.join("o"), &[]);
    assert_eq!(summary["guarantee"]["status"], "void", "{summary}");
    assert_eq!(
        summary["guarantee"]["reasons"][0], "perception",
        "{summary}"
    );
    let notes = summary["notes"].to_string();
    assert!(
        notes.contains("past the bound") && notes.contains("level 2"),
        "{notes}"
    );
    // Its twin told the peak as its bound keeps the promise.
    let told = world_with(
        &dir,
        "told.toml",
        "obstacle_noise_level = { signal = \"piecewise_constant\", values = [1.0, 2.0] }\n\
         obstacle_noise_bound = 0.1",
        "",
    );
    let (_, summary) = run(&told, &dir.join("t"), &[]);
    assert_eq!(summary["guarantee"]["status"], "intact", "{summary}");
}

#[test]
fn a_drawn_level_replays_bit_for_bit() {
    let dir = tmp("noise-level-drawn");
    let stress = "\n[stress]\nobstacle_noise_level = { signal = \"piecewise_linear\", \
                  points = 3, range = [0.0, 1.0] }\n";
    let file = world_with(&dir, "drawn.toml", "", stress);
    let out = dir.join("campaign");
    vcz_done(&[
        "stress",
        s(&file),
        "--runs",
        "3",
        "--seed",
        "5",
        "--out",
        s(&out),
        "--quiet",
    ]);
    let lines = crate::support::cli::episode_lines(&out.join("episodes.jsonl"));
    let line: Value = serde_json::from_str(&lines[2]).expect("a line");
    assert!(
        line["params"]
            .as_object()
            .is_some_and(|p| p.contains_key("obstacle_noise_level.2")),
        "{line}"
    );
    let (_, replayed) = run(&file, &dir.join("r"), &["--seed", "5", "--episode", "2"]);
    for key in ["min_clearance", "final_distance", "max_zone_error"] {
        assert_eq!(replayed[key], line["summary"][key], "{key}");
    }
    let world = std::fs::read_to_string(dir.join("r/world.toml")).expect("world.toml");
    assert!(world.contains("obstacle_noise_level"), "{world}");
}

#[test]
fn a_level_that_cannot_be_one_is_refused_with_its_place() {
    let dir = tmp("noise-level-bad");
    let cases = [
        (
            world_with(
                &dir,
                "empty.toml",
                "obstacle_noise_level = { signal = \"piecewise_constant\", values = [] }",
                "",
            ),
            "obstacle_noise_level",
        ),
        (
            world_with(
                &dir,
                "negative.toml",
                "obstacle_noise_level = { signal = \"piecewise_linear\", values = [1.0, -1.0] }",
                "",
            ),
            "not a level",
        ),
        (
            world_with(
                &dir,
                "many.toml",
                "",
                "\n[stress]\nobstacle_noise_level = { signal = \"piecewise_constant\", \
                 points = 17, range = [0.0, 1.0] }\n",
            ),
            "past 16",
        ),
    ];
    for (file, needle) in &cases {
        let o = vcz(&["stress", s(file), "--runs", "2", "--out", s(&dir.join("o"))]);
        assert_eq!(code(&o), 2, "{}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(needle) && e.contains(".toml:"), "{e}");
    }
    // No position noise to scale.
    let text = std::fs::read_to_string(root().join("worlds/orbits.toml")).expect("orbits");
    let bare = dir.join("bare.toml");
    std::fs::write(
        &bare,
        format!(
            "{text}\n[stress]\nobstacle_noise_level = {{ signal = \"piecewise_constant\", \
             points = 2, range = [0.0, 1.0] }}\n"
        ),
    )
    .expect("write");
    let o = vcz(&[
        "stress",
        s(&bare),
        "--runs",
        "2",
        "--out",
        s(&dir.join("o")),
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("has none"), "{}", stderr(&o));
}
