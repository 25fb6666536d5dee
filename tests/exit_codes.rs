//! Paths from data, the shared exit codes and a plant error's evidence (issue #11), through
//! the binary. Result folders are in tests/results.rs.

use crate::support::cli::{code, json, root, s, stderr, tmp, vcz, vcz_in};

const PAPER: &str = "worlds/paper.toml";
const RIGID: &str = "worlds/paper_rigid.toml";
const CROSSING: &str = "tests/fixtures/stress/crossing.toml";

#[test]
fn world_names_that_are_not_one_folder_are_refused_where_written() {
    let base = tmp("names");
    let text = std::fs::read_to_string(root().join(PAPER)).unwrap();
    let line = text.lines().position(|l| l.starts_with("name =")).unwrap() + 1;
    for bad in ["../../escape", "/tmp/abs", "", ".", "..", "a b", "dir/name"] {
        let path = base.join("bad.toml");
        let edited: String = text
            .lines()
            .map(|l| {
                if l.starts_with("name =") {
                    format!("name = {bad:?}")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        std::fs::write(&path, edited).unwrap();
        let o = vcz_in(&base, &["run", s(&path)]);
        assert_eq!(code(&o), 2, "{bad:?} was accepted");
        let err = stderr(&o);
        assert!(err.contains(&format!("bad.toml:{line}:")), "{bad:?}: {err}");
        assert!(err.contains("world name"), "{bad:?}: {err}");
        assert!(!base.join("out").exists(), "{bad:?} wrote results");
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn exit_codes_follow_the_table() {
    let base = tmp("codes");
    let out = |n: &str| base.join(n).to_string_lossy().into_owned();
    let cases: Vec<(Vec<String>, i32)> = vec![
        (
            vec!["run".into(), PAPER.into(), "--out".into(), out("r0")],
            0,
        ),
        (
            vec![
                "run".into(),
                RIGID.into(),
                "--controller".into(),
                "nominal".into(),
                "--out".into(),
                out("r1"),
            ],
            1,
        ),
        (vec!["run".into(), "no/such/world.toml".into()], 2),
        (vec!["compare".into(), PAPER.into()], 0),
        (vec!["compare".into(), "no/such/world.toml".into()], 2),
        (vec!["certify".into(), PAPER.into()], 0),
        (
            vec!["certify".into(), PAPER.into(), "no/such/world.toml".into()],
            1,
        ),
        (
            vec![
                "stress".into(),
                CROSSING.into(),
                "--runs".into(),
                "3".into(),
                "--quiet".into(),
                "--out".into(),
                out("s0"),
            ],
            0,
        ),
        (
            vec![
                "stress".into(),
                CROSSING.into(),
                "--runs".into(),
                "40".into(),
                "--quiet".into(),
                "--out".into(),
                out("s1"),
            ],
            1,
        ),
        (
            vec![
                "stress".into(),
                CROSSING.into(),
                "--runs".into(),
                "0".into(),
                "--out".into(),
                out("s1"),
            ],
            2,
        ),
        (
            vec![
                "falsify".into(),
                CROSSING.into(),
                "--budget".into(),
                "2".into(),
                "--population".into(),
                "2".into(),
                "--quiet".into(),
                "--out".into(),
                out("f0"),
            ],
            0,
        ),
        (
            vec![
                "falsify".into(),
                CROSSING.into(),
                "--budget".into(),
                "20".into(),
                "--quiet".into(),
                "--out".into(),
                out("f1"),
            ],
            1,
        ),
        (
            vec![
                "falsify".into(),
                CROSSING.into(),
                "--budget".into(),
                "0".into(),
            ],
            2,
        ),
    ];
    let mut campaign = None;
    for (args, want) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = vcz(&args);
        assert_eq!(code(&o), *want, "vcz {args:?}: {}", stderr(&o));
        if args.contains(&"40") {
            campaign = Some(std::fs::read(base.join("s1/campaign.json")).unwrap());
        }
    }
    // `--runs 0` was refused before it replaced the campaign there.
    assert_eq!(
        Some(std::fs::read(base.join("s1/campaign.json")).unwrap()),
        campaign
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_plant_error_keeps_its_trace_and_says_what_failed() {
    let base = tmp("plant");
    let world = base.join("plantfail.toml");
    let text = std::fs::read_to_string(root().join(CROSSING)).unwrap();
    // The drift turns NaN past t = 1 (a square root of a negative number), nothing before.
    let text = text.replace("f = [0.0, 0.0]", "f = [\"0*sqrt(1-t)\", \"0\"]");
    std::fs::write(&world, text).unwrap();
    let dir = base.join("run");
    let o = vcz(&["run", s(&world), "--unchecked", "--out", s(&dir)]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    let summary = json(&dir.join("summary.json"));
    let e = &summary["plant_error"];
    assert_eq!(e["step"], 100, "{summary}");
    assert!(
        e["message"].as_str().unwrap().contains("non-finite"),
        "{summary}"
    );
    assert_ne!(summary["verdict"], "certified");
    let rows = std::fs::read_to_string(dir.join("trace.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(rows as u64, summary["steps"].as_u64().unwrap() + 1);
    let o = vcz(&["plot", s(&dir)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}
