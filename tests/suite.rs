//! Issue #30: the versioned benchmark suite. The manifest freezes every file (a changed file
//! without a new version is refused, naming the ID), the score card's bytes do not depend on
//! `--jobs` or shards, and today's build reproduces the registry's cards of the three
//! built-in controllers.

use crate::support::cli::{code, root, s, stderr, tmp, vcz};
use std::path::{Path, PathBuf};
use vcz::suite::{Card, Suite, SuiteError};

const SUITE: &str = "suite/2027.1";

fn card_bytes(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("card.json")).expect("card.json")
}

fn suite_run(out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["suite", "run", "--out", s(out)];
    args.extend(extra);
    let o = vcz(&args);
    assert_eq!(code(&o), 0, "{args:?}: {}", stderr(&o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A copy of the suite folder, to break.
fn copy_suite(dir: &Path) -> PathBuf {
    let to = dir.join("2027.1");
    std::fs::create_dir_all(&to).expect("copy");
    for e in std::fs::read_dir(root().join(SUITE)).expect("suite") {
        let p = e.expect("entry").path();
        std::fs::copy(&p, to.join(p.file_name().expect("name"))).expect("copy");
    }
    to
}

#[test]
fn the_suite_has_twenty_ids_covering_every_kind_and_each_file_is_frozen() {
    let suite = Suite::load(root().join(SUITE)).expect("the suite's hashes hold");
    let ids: Vec<&str> = suite
        .manifest
        .benchmarks
        .iter()
        .map(|b| b.id.as_str())
        .collect();
    assert!(ids.len() >= 20, "{ids:?}");
    for kind in [
        "paper-first-order",
        "rigid-",
        "walls-",
        "shapes-",
        "fast-",
        "spinning",
        "sensing-",
        "fleet-",
    ] {
        assert!(
            ids.iter().any(|i| i.starts_with(kind)),
            "no {kind} benchmark: {ids:?}"
        );
    }
    assert!(suite.selected(true).len() >= 3, "a quick subset");
    // Every world file in the folder is a benchmark: nothing unlisted rides along.
    let files = std::fs::read_dir(root().join(SUITE))
        .expect("suite")
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "toml"))
        })
        .count();
    assert_eq!(files, ids.len() + 1, "the benchmarks and suite.toml");
}

#[test]
fn a_file_changed_without_a_new_version_is_refused_naming_its_id() {
    let dir = tmp("changed");
    let copy = copy_suite(&dir);
    Suite::load(&copy).expect("an exact copy loads");
    let file = copy.join("rigid-gusts.toml");
    let text = std::fs::read_to_string(&file).expect("world");
    std::fs::write(
        &file,
        text.replacen("mass = [0.8, 1.6]", "mass = [0.8, 1.7]", 1),
    )
    .expect("edit");
    match Suite::load(&copy) {
        Err(SuiteError::Changed { id, .. }) => assert_eq!(id, "rigid-gusts"),
        other => panic!("a changed file must be refused: {other:?}"),
    }
    // And through the binary, in words.
    let o = vcz(&[
        "suite",
        "run",
        "--suite",
        s(&copy),
        "--out",
        s(&dir.join("o")),
        "--quick",
    ]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("needs a new suite version"),
        "{}",
        stderr(&o)
    );
    // A folder whose name is not its version is refused too.
    let renamed = dir.join("2027.2");
    std::fs::rename(&copy, &renamed).expect("rename");
    let e = Suite::load(&renamed).expect_err("the folder is the version");
    assert!(e.to_string().contains("folder's name"), "{e}");
}

#[test]
fn the_card_is_the_same_bytes_across_runs_jobs_and_shards() {
    let dir = tmp("repro");
    let (a, b) = (dir.join("a"), dir.join("b"));
    let printed = suite_run(&a, &["--quick", "--jobs", "1"]);
    assert!(printed.contains("score"), "{printed}");
    suite_run(&b, &["--quick", "--jobs", "2"]);
    assert_eq!(card_bytes(&a), card_bytes(&b), "--jobs 1 and --jobs 2");
    for k in ["0/2", "1/2"] {
        suite_run(&dir.join(k.replace('/', "of")), &["--quick", "--shard", k]);
    }
    let merged = dir.join("merged");
    let o = vcz(&[
        "suite",
        "merge",
        "--quick",
        "--out",
        s(&merged),
        s(&dir.join("0of2")),
        s(&dir.join("1of2")),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(card_bytes(&a), card_bytes(&merged), "two shards merged");
    // The timing is written apart, and it is the only file that may differ.
    assert!(a.join("timing.json").is_file());
    let card = Card::load(&a.join("card.json")).expect("card");
    assert!(card.quick && card.ids.len() >= 3);
}

#[test]
fn today_s_build_reproduces_the_registry_s_cards() {
    let dir = tmp("registry");
    for controller in ["vcz", "cbf-model", "nominal"] {
        let out = dir.join(controller);
        suite_run(&out, &["--controller", controller, "--jobs", "2"]);
        let want =
            std::fs::read_to_string(root().join(format!("suite/results/2027.1/{controller}.json")))
                .expect("registry card");
        assert_eq!(card_bytes(&out), want, "{controller}'s card changed");
    }
    // The method scores above both baselines, and `compare` names the IDs that differ.
    let o = vcz(&[
        "suite",
        "compare",
        "suite/results/2027.1/vcz.json",
        "suite/results/2027.1/nominal.json",
    ]);
    assert_eq!(code(&o), 0);
    let table = String::from_utf8_lossy(&o.stdout).into_owned();
    let last = table.lines().last().unwrap_or_default();
    assert!(
        last.contains("differ: ") && last.contains("fleet-swap4"),
        "{table}"
    );
    let card = |c: &str| Card::load(&root().join(format!("suite/results/2027.1/{c}.json")));
    let (v, n, m) = (card("vcz"), card("nominal"), card("cbf-model"));
    let (v, n, m) = (v.expect("vcz"), n.expect("nominal"), m.expect("cbf-model"));
    assert!(
        v.score > n.score && v.score > m.score,
        "{} {} {}",
        v.score,
        n.score,
        m.score
    );
}
