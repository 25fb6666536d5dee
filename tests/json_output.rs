//! `--json` on `run`, `compare`, `stress`, `falsify` and `certify` (issue #11): one JSON object
//! on stdout that carries the same facts as the exit code, for each row of the README's table.

use crate::support::cli::{code, s, stderr, tmp, vcz};
use serde_json::Value;

const PAPER: &str = "worlds/paper.toml";
const RIGID: &str = "worlds/paper_rigid.toml";
const CROSSING: &str = "tests/fixtures/stress/crossing.toml";

/// Runs `vcz ARGS --json`; stdout must be exactly one JSON object whose `exit` is the code.
fn json_of(args: &[&str]) -> (i32, Value) {
    let mut all = args.to_vec();
    all.push("--json");
    let o = vcz(&all);
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let v: Value = serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("{args:?}: stdout is not one JSON object ({e}):\n{text}"));
    let c = code(&o);
    assert_eq!(
        v["exit"],
        c,
        "{args:?}: exit field vs code; stderr {}",
        stderr(&o)
    );
    let claim = match c {
        0 => "holds",
        1 => "fails",
        2 => "bad-input",
        _ => "interrupted",
    };
    assert_eq!(v["claim"], claim, "{args:?}");
    assert_eq!(v["command"], args[0], "{args:?}");
    (c, v)
}

#[test]
fn run_json_carries_the_verdict_guarantee_and_folder() {
    let base = tmp("json-run");
    let out = base.join("r0");
    let (c, v) = json_of(&["run", PAPER, "--out", s(&out)]);
    assert_eq!(c, 0);
    assert_eq!(v["verdict"], "certified");
    assert_eq!(v["guarantee"]["status"], "intact");
    assert_eq!(v["out"], s(&out));
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["summary"], written);
    assert_eq!(v["run_id"], written["run_id"]);
    vcz::report::set::verify(&out, &["trace.csv", "summary.json"]).expect("a whole set");

    let out = base.join("r1");
    let (c, v) = json_of(&["run", RIGID, "--controller", "nominal", "--out", s(&out)]);
    assert_eq!(c, 1);
    assert_ne!(v["verdict"], "certified");
    assert_eq!(v["guarantee"]["status"], "none");

    let (c, v) = json_of(&["run", "no/such/world.toml"]);
    assert_eq!(c, 2);
    assert!(
        v["error"].as_str().is_some_and(|e| e.contains("no/such")),
        "{v}"
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_replayed_episode_says_which_episode() {
    let base = tmp("json-episode");
    let out = base.join("e3");
    let (c, v) = json_of(&["run", CROSSING, "--episode", "3", "--out", s(&out)]);
    assert!(c <= 1);
    assert_eq!(v["episode"]["episode"], 3);
    assert_eq!(v["summary"]["episode"], 3);
    assert_eq!(v["out"], s(&out));
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn compare_and_certify_json_carry_their_claims() {
    let (c, v) = json_of(&["compare", PAPER]);
    assert_eq!(c, 0);
    assert_eq!(v["verdict"], "certified");
    assert_eq!(v["rows"].as_array().map(Vec::len), Some(3));
    let (c, _) = json_of(&["compare", "no/such/world.toml"]);
    assert_eq!(c, 2);

    let (c, v) = json_of(&["certify", PAPER]);
    assert_eq!(c, 0);
    assert_eq!(
        (v["worlds"].as_u64(), v["certified"].as_u64()),
        (Some(1), Some(1))
    );
    let (c, v) = json_of(&["certify", PAPER, "no/such/world.toml"]);
    assert_eq!(c, 1);
    assert_eq!(v["errors"], 1);
    assert_eq!(v["rows"].as_array().map(Vec::len), Some(2));
}

#[test]
fn stress_and_falsify_json_carry_their_counts() {
    let base = tmp("json-campaigns");
    let out = base.join("s0");
    let (c, v) = json_of(&[
        "stress",
        CROSSING,
        "--runs",
        "3",
        "--quiet",
        "--out",
        s(&out),
    ]);
    assert_eq!(c, 0);
    assert_eq!(
        (v["planned"].as_u64(), v["finished"].as_u64()),
        (Some(3), Some(3))
    );
    assert_eq!(v["failures"], 0);
    assert_eq!(v["interrupted"], false);
    assert!(out.join("campaign.json").is_file());
    let out = base.join("s1");
    let (c, v) = json_of(&[
        "stress",
        CROSSING,
        "--runs",
        "40",
        "--quiet",
        "--out",
        s(&out),
    ]);
    assert_eq!(c, 1);
    assert!(v["failures"].as_u64().is_some_and(|f| f > 0), "{v}");
    // Refused by the argument parser: still one object, exit 2.
    let (c, v) = json_of(&["stress", CROSSING, "--runs", "0"]);
    assert_eq!(c, 2);
    assert!(
        v["error"].as_str().is_some_and(|e| e.contains("--runs")),
        "{v}"
    );

    let out = base.join("f1");
    let args = [
        "falsify",
        CROSSING,
        "--budget",
        "20",
        "--quiet",
        "--out",
        s(&out),
    ];
    let (c, v) = json_of(&args);
    assert_eq!(c, 1);
    assert_eq!(v["evaluations"], 40);
    assert!(v["failures"].as_u64().is_some_and(|f| f > 0), "{v}");
    let (c, _) = json_of(&["falsify", "no/such/world.toml"]);
    assert_eq!(c, 2);
    let _ = std::fs::remove_dir_all(&base);
}
