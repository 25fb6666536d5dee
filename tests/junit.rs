//! `vcz certify --junit` and `vcz stress --junit` write JUnit XML that validates against the
//! Ant/Jenkins schema in `tests/fixtures/junit.xsd` (with `xmllint`, which `.ci/run` installs),
//! and carries what a CI reader needs: one testcase per world, the first violation, the replay
//! command of each failing episode.

use crate::support::cli::{code, root, tmp, vcz};
use std::path::Path;
use std::process::Command;

/// `Some(true)` if `xmllint` accepts `file` under the schema, `None` without `xmllint`.
fn valid(file: &Path) -> Option<(bool, String)> {
    let out = Command::new("xmllint")
        .arg("--noout")
        .arg("--schema")
        .arg(root().join("tests/fixtures/junit.xsd"))
        .arg(file)
        .output()
        .ok()?;
    Some((
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    ))
}

/// Without `xmllint`, a local run skips the schema check with a clear message; under CI
/// (`CI` set, where `.ci/run` installs it) its absence is a failure.
fn skip(what: &str) {
    let why = "xmllint is not installed (apt-get install libxml2-utils; .ci/run installs it)";
    assert!(std::env::var_os("CI").is_none(), "{what}: {why}");
    eprintln!("SKIPPED {what}: {why}");
}

fn assert_valid(file: &Path) {
    match valid(file) {
        Some((ok, why)) => assert!(ok, "{} does not validate: {why}", file.display()),
        None => skip("schema check"),
    }
}

fn count(text: &str, needle: &str) -> usize {
    text.matches(needle).count()
}

#[test]
fn certify_of_every_world_writes_one_valid_passing_testcase_each() {
    let dir = tmp("junit-worlds");
    let file = dir.join("certify.xml");
    let mut worlds: Vec<String> = std::fs::read_dir(root().join("worlds"))
        .expect("worlds/")
        .map(|e| format!("worlds/{}", e.expect("entry").file_name().to_string_lossy()))
        .filter(|p| p.ends_with(".toml"))
        .collect();
    worlds.sort();
    let mut args = vec!["certify", "--junit", file.to_str().expect("utf-8")];
    args.extend(worlds.iter().map(String::as_str));
    let o = vcz(&args);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stdout));
    let xml = std::fs::read_to_string(&file).expect("written");
    assert_eq!(count(&xml, "<testcase "), worlds.len(), "{xml}");
    assert!(xml.contains(&format!(
        "tests=\"{}\" failures=\"0\" errors=\"0\"",
        worlds.len()
    )));
    for w in &worlds {
        assert!(xml.contains(&format!("name=\"{w}\"")), "{w} missing");
    }
    assert_valid(&file);
}

#[test]
fn a_failing_world_carries_its_first_violation_and_a_bad_one_is_an_error() {
    let dir = tmp("junit-fail");
    let file = dir.join("certify.xml");
    let o = vcz(&[
        "certify",
        "--junit",
        file.to_str().expect("utf-8"),
        "worlds/paper.toml",
        "tests/fixtures/worlds/qp_infeasible_fast_obstacle.toml",
        "tests/fixtures/worlds/obstacle_on_start.toml",
    ]);
    assert_eq!(code(&o), 1);
    let xml = std::fs::read_to_string(&file).expect("written");
    assert!(
        xml.contains("tests=\"3\" failures=\"1\" errors=\"1\""),
        "{xml}"
    );
    assert!(
        xml.contains("<failure type=\"violated\" message=\"first violation at t = 0.5 with obstacle #0, depth"),
        "{xml}"
    );
    assert!(xml.contains("<error type=\"error\""), "{xml}");
    assert!(
        xml.contains("body starts clear") || xml.contains("initial zone clear"),
        "{xml}"
    );
    assert_valid(&file);
    // --unchecked runs the world the check refused: now it is judged (and not certified).
    let o = vcz(&[
        "certify",
        "--unchecked",
        "--junit",
        file.to_str().expect("utf-8"),
        "tests/fixtures/worlds/obstacle_on_start.toml",
    ]);
    assert_eq!(code(&o), 1);
    let xml = std::fs::read_to_string(&file).expect("written");
    assert!(
        xml.contains("errors=\"0\"") && xml.contains("<failure "),
        "{xml}"
    );
    assert_valid(&file);
}

#[test]
fn a_stress_campaign_writes_one_testcase_per_failing_episode_with_its_replay() {
    let dir = tmp("junit-stress");
    let file = dir.join("stress.xml");
    let out = dir.join("campaign");
    let o = vcz(&[
        "stress",
        "tests/fixtures/stress/crossing.toml",
        "--runs",
        "24",
        "--seed",
        "3",
        "--quiet",
        "--out",
        out.to_str().expect("utf-8"),
        "--junit",
        file.to_str().expect("utf-8"),
    ]);
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("campaign.json")).expect("json"))
            .expect("json");
    let s = &report["stats"]["admissible_success"];
    let failures = s["of"].as_u64().expect("of") - s["count"].as_u64().expect("count");
    assert_eq!(code(&o), i32::from(failures > 0));
    let xml = std::fs::read_to_string(&file).expect("written");
    // The seed is chosen to fail: with no failing episode the report holds one passing
    // testcase, and nothing below would be tested. Counted in the report itself.
    let failing = count(&xml, "<failure ") + count(&xml, "<error ");
    assert!(failing > 0, "seed 3 gave no failing testcase: {xml}");
    assert_eq!(failing as u64, failures, "{xml}");
    assert_eq!(count(&xml, "<testcase "), failures as usize, "{xml}");
    assert_eq!(
        count(
            &xml,
            "replay: vcz run tests/fixtures/stress/crossing.toml --seed 3 --episode "
        ),
        2 * failures as usize,
        "{xml}"
    );
    assert_valid(&file);
}

#[test]
fn the_schema_check_can_fail() {
    let Some(_) = valid(&root().join("tests/fixtures/junit.xsd")) else {
        return skip("the schema's negative twin");
    };
    let dir = tmp("junit-bad");
    let bad = dir.join("bad.xml");
    // A testcase without a name, and a negative count: both outside the schema.
    std::fs::write(
        &bad,
        "<testsuites><testsuite name=\"x\" tests=\"-1\"><testcase classname=\"c\"/></testsuite></testsuites>",
    )
    .expect("write");
    let (ok, _) = valid(&bad).expect("xmllint");
    assert!(!ok, "an invalid file validated");
}
