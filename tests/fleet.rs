//! Multi-body worlds (`[[bodies]]`): the schema and its errors, the pre-flight between bodies,
//! determinism, the negative twins the pair judge must catch, and the CLI on them.

use std::path::Path;
use vcz::certify::{ContactKind, Witness};
use vcz::sim::RunOptions;
use vcz::world::bodies::{Communication, Fleet};

use crate::support::cli::{code, root, tmp, vcz};

/// One rigid body's tables, at `start` going to `target`.
fn rigid_body(name: &str, start: [f64; 2], target: [f64; 2]) -> String {
    format!(
        r#"
[[bodies]]
name = "{name}"

[bodies.plant]
kind = "rigid"
start = [{:?}, {:?}]
shape = {{ type = "circle", radius = 0.2 }}
mass = 1.0
actuator = {{ gain = [[1.0, 0.0], [0.0, 1.0]] }}

[bodies.target]
center = [{:?}, {:?}]
radius = 0.8

[bodies.controller]
zone_radius = 0.4
nominal = {{ gain = 1.0, max_speed = 1.0 }}

[bodies.controller.cascade]
k1 = 2.0
k2 = 20.0
rho0 = 1.0
rho_inf = 0.3
decay = 1.0
"#,
        start[0], start[1], target[0], target[1]
    )
}

fn ode_body(name: &str, start: [f64; 2], target: [f64; 2]) -> String {
    format!(
        r#"
[[bodies]]
name = "{name}"

[bodies.plant]
kind = "ode"
x0 = [{:?}, {:?}]
f = ["0", "0"]
g = [[1.0, 0.0], [0.0, 1.0]]

[bodies.target]
center = [{:?}, {:?}]
radius = 0.8

[bodies.controller]
zone_radius = 0.4
gain = 5.0
"#,
        start[0], start[1], target[0], target[1]
    )
}

const HEAD: &str = "name = \"probe\"\nhorizon = 8.0\n";

fn parse(text: &str) -> Result<Fleet, String> {
    Fleet::parse(text, Path::new("probe.toml")).map_err(|e| e.to_string())
}

/// The 1-based line of the first occurrence of `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).expect("needle")]
        .matches('\n')
        .count()
        + 1
}

#[test]
fn a_one_body_file_is_a_fleet_of_one_and_a_bodies_file_has_each_body() {
    let path = root().join("worlds/paper.toml");
    let one = Fleet::load(&path).expect("a one-body file loads as one type");
    let world = vcz::World::load(&path).expect("and as one body");
    assert_eq!(one.body_count(), 1);
    assert_eq!(one.labels, std::slice::from_ref(&world.name));
    assert_eq!(one.name, world.name);
    assert_eq!(
        toml::to_string(&one.bodies[0]).expect("toml"),
        toml::to_string(&world).expect("toml"),
        "the fleet's one body is the world as written"
    );
    assert_eq!(one.stress.is_some(), world.stress.is_some());
    let text = format!(
        "{HEAD}{}{}",
        rigid_body("a", [0.0, 0.0], [5.0, 0.0]),
        rigid_body("b", [0.0, 3.0], [5.0, 3.0])
    );
    let fleet = parse(&text).expect("a valid fleet");
    assert_eq!(fleet.bodies.len(), 2);
    assert_eq!(fleet.labels, ["a", "b"]);
    assert_eq!(fleet.communication, Communication::On);
    assert_eq!(fleet.bodies[1].start(), nalgebra::Vector2::new(0.0, 3.0));
}

#[test]
fn mixing_plant_kinds_is_refused_with_words_at_the_second_body() {
    let text = format!(
        "{HEAD}{}{}",
        rigid_body("a", [0.0, 0.0], [5.0, 0.0]),
        ode_body("b", [0.0, 3.0], [5.0, 3.0])
    );
    let e = parse(&text).expect_err("mixed kinds");
    assert!(e.contains("one plant kind per world"), "{e}");
    assert!(e.contains("body 1 is `ode` but body 0 is `rigid`"), "{e}");
    let second = text.rfind("[bodies.plant]").expect("second plant");
    let line = text[..second].matches('\n').count() + 1;
    assert!(
        e.starts_with(&format!("probe.toml:{line}:")),
        "{e} (want line {line})"
    );
}

#[test]
fn a_body_error_points_at_its_own_table() {
    // The second body's controller lacks the cascade a rigid plant needs.
    let bad = rigid_body("b", [0.0, 3.0], [5.0, 3.0]);
    let cut = bad.find("\n[bodies.controller.cascade]").expect("cascade");
    let text = format!(
        "{HEAD}{}{}",
        rigid_body("a", [0.0, 0.0], [5.0, 0.0]),
        &bad[..cut]
    );
    let e = parse(&text).expect_err("no cascade");
    assert!(e.contains("needs `[controller.cascade]`"), "{e}");
    let second = text
        .rfind("[bodies.controller]")
        .expect("second controller");
    let line = text[..second].matches('\n').count() + 1;
    assert!(
        e.starts_with(&format!("probe.toml:{line}:")),
        "{e} (want line {line})"
    );
}

#[test]
fn unknown_keys_empty_lists_and_debris_are_refused() {
    let text = format!("{HEAD}bodies = []\n");
    let e = parse(&text).expect_err("no body");
    assert!(e.contains("lists no body"), "{e}");
    let text = format!("{HEAD}{}", rigid_body("a", [0.0, 0.0], [5.0, 0.0]))
        .replace("mass = 1.0", "mass = 1.0\nmas = 2.0");
    let e = parse(&text).expect_err("unknown key");
    assert!(e.contains("unknown field `mas`"), "{e}");
    assert!(
        e.starts_with(&format!("probe.toml:{}:", line_of(&text, "mas ="))),
        "{e}"
    );
    let text = format!("{HEAD}{}", rigid_body("a", [0.0, 0.0], [5.0, 0.0])).replace(
        "mass = 1.0",
        "mass = 1.0\ndebris = [{ shape = { type = \"circle\", radius = 0.1 }, position = [1.0, 1.0], mass = 0.1 }]",
    );
    let e = parse(&text).expect_err("debris");
    assert!(
        e.contains("debris is not supported in a multi-body world"),
        "{e}"
    );
}

fn problems(text: &str) -> Vec<String> {
    let fleet = parse(text).expect("parses");
    vcz::world::pair_premises::check(&fleet)
        .into_iter()
        .map(|p| p.message)
        .collect()
}

#[test]
fn preflight_refuses_zones_that_overlap_at_the_start() {
    // Zones and bodies need 0.4 + 0.4 + 0.2 + 0.2 = 1.2 between starts; 1.0 is too little.
    let text = format!(
        "{HEAD}{}{}",
        rigid_body("a", [0.0, 0.0], [6.0, 0.0]),
        rigid_body("b", [0.0, 1.0], [6.0, 4.0])
    );
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].contains("bodies a and b start 1.0000 m apart"),
        "{p:?}"
    );
    assert!(p[0].contains("the zones overlap at t = 0"), "{p:?}");
    let fine = text.replace("start = [0.0, 1.0]", "start = [0.0, 1.3]");
    assert!(problems(&fine).is_empty());
}

#[test]
fn preflight_refuses_targets_too_close_for_both_zones_at_the_deadline() {
    // Final reach radii 0.9 (0.8 - 0.4) = 0.36 each: the targets need 1.2 + 0.72 = 1.92.
    let text = format!(
        "{HEAD}{}{}",
        rigid_body("a", [0.0, 0.0], [6.0, 0.0]),
        rigid_body("b", [0.0, 4.0], [6.0, 1.8])
    );
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].contains("the targets of bodies a and b are 1.8000 m apart"),
        "{p:?}"
    );
    assert!(p[0].contains("at least 1.9200 m apart"), "{p:?}");
    let fine = text.replace("center = [6.0, 1.8]", "center = [6.0, 2.0]");
    assert!(problems(&fine).is_empty());
}

#[test]
fn preflight_refuses_an_avoid_rate_too_fast_for_the_step() {
    let text = format!(
        "{HEAD}dt = 0.1\n{}{}",
        rigid_body("a", [0.0, 0.0], [6.0, 0.0]),
        rigid_body("b", [0.0, 4.0], [6.0, 4.0])
    )
    .replacen(
        "zone_radius = 0.4",
        "zone_radius = 0.4\nalpha_avoid = 20.0",
        1,
    );
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].contains("body a: alpha_avoid dt = 2.0000 exceeds 1"),
        "{p:?}"
    );
    assert!(problems(&text.replace("alpha_avoid = 20.0", "alpha_avoid = 10.0")).is_empty());
}

#[test]
fn the_cli_refuses_a_fleet_that_breaks_a_premise_in_words() {
    let dir = tmp("fleet-refused");
    let text = format!(
        "{HEAD}{}{}",
        rigid_body("a", [0.0, 0.0], [6.0, 0.0]),
        rigid_body("b", [0.0, 1.0], [6.0, 4.0])
    );
    let file = dir.join("close.toml");
    std::fs::write(&file, text).expect("write");
    let o = vcz(&[
        "run",
        file.to_str().expect("utf-8"),
        "--out",
        dir.join("o").to_str().expect("utf-8"),
    ]);
    assert_eq!(code(&o), 2, "{}", String::from_utf8_lossy(&o.stdout));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("zones apart at the start (|x_i(0) - x_j(0)| > r_ci + r_cj + R_i + R_j): bodies a and b start 1.0000 m apart"),
        "{err}"
    );
    let o = vcz(&["check", file.to_str().expect("utf-8")]);
    assert_ne!(code(&o), 0);
    assert!(String::from_utf8_lossy(&o.stdout).contains("the zones overlap at t = 0"));
}

/// Runs `text` as a world file through `vcz run ARGS --out DIR`: the exit code and the
/// written summary.
fn run_text(name: &str, text: &str, args: &[&str]) -> (i32, serde_json::Value) {
    let dir = tmp(name);
    let file = dir.join("world.toml");
    std::fs::write(&file, text).expect("write");
    let out = dir.join("o");
    let mut all = vec![
        "run",
        file.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ];
    all.extend_from_slice(args);
    let o = vcz(&all);
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap_or_default();
    let json = serde_json::from_str(&summary).unwrap_or(serde_json::Value::Null);
    (code(&o), json)
}

/// The reasons a summary's guarantee is void, as written.
fn void_reasons(s: &serde_json::Value) -> Vec<String> {
    s["guarantee"]["reasons"]
        .as_array()
        .map(|r| {
            r.iter()
                .filter_map(|x| x.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

/// Issue #23, defect 1: zones that overlap at the start are refused by `check`; run with
/// `--unchecked` the pair premise is listed as broken and the guarantee is void
/// (`assumption`), so `vcz run` does not claim a certificate (exit 1). Before, the pair
/// premises were in no body's `assumptions` and the run was "certified, guarantee intact".
#[test]
fn zones_overlapping_at_the_start_run_unchecked_void_the_guarantee() {
    let text = format!(
        "{HEAD}{}{}",
        rigid_body("a", [0.0, 0.0], [6.0, 0.0]),
        rigid_body("b", [0.0, 1.0], [6.0, 4.0])
    );
    let (c, s) = run_text("defect1", &text, &["--unchecked"]);
    assert_eq!(c, 1, "{s:#}");
    assert_eq!(s["guarantee"]["status"], "void", "{s:#}");
    assert!(
        void_reasons(&s).contains(&"assumption".to_string()),
        "{s:#}"
    );
    let premise = s["assumptions"]
        .as_array()
        .and_then(|a| {
            a.iter()
                .find(|x| x["rule"] == vcz::world::pair_premises::ZONES_APART)
        })
        .expect("the pair premise is listed");
    assert_eq!(premise["holds"], false, "{premise}");
    // Its twin, the zones apart: the same premise holds and the run is certified.
    let apart = text.replace("start = [0.0, 1.0]", "start = [0.0, 1.3]");
    let (c, s) = run_text("defect1-twin", &apart, &[]);
    assert_eq!(c, 0, "{s:#}");
    assert_eq!(s["guarantee"]["status"], "intact");
}

/// Issue #23, defect 2: with `communication = "off"` the method's premise between bodies
/// does not hold, so even a run in which no two bodies meet has a void guarantee, with its
/// own reason (`communication_off`), and `vcz run` exits 1. `vcz check` refuses the world.
#[test]
fn communication_off_voids_the_guarantee_even_without_a_touch() {
    let text = format!(
        "{HEAD}communication = \"off\"\n{}{}",
        rigid_body("a", [0.0, 0.0], [6.0, 0.0]),
        rigid_body("b", [0.0, 4.0], [6.0, 4.0])
    );
    let (c, s) = run_text("defect2", &text, &["--unchecked"]);
    assert_eq!(s["verdict"], "certified", "no touch: {s:#}");
    assert_eq!(s["guarantee"]["status"], "void", "{s:#}");
    assert_eq!(void_reasons(&s), ["communication_off"], "{s:#}");
    assert_eq!(c, 1, "{s:#}");
    let (c, _) = run_text("defect2-checked", &text, &[]);
    assert_eq!(c, 2, "refused without --unchecked");
    // The twin with communication on: certified, guarantee intact, exit 0.
    let on = text.replace("communication = \"off\"\n", "");
    let (c, s) = run_text("defect2-twin", &on, &[]);
    assert_eq!(
        (c, &s["guarantee"]["status"]),
        (0, &serde_json::json!("intact")),
        "{s:#}"
    );
}

fn run(path: &str) -> (vcz::Summary, Vec<u8>) {
    let fleet = Fleet::load(root().join(path)).expect("loads");
    let mut csv = vcz::report::trace::CsvTrace::new(Vec::new(), "trace.csv");
    let s = vcz::sim::run_fleet(&fleet, &RunOptions::default(), Some(&mut csv)).expect("runs");
    (s, csv.finish().expect("in memory"))
}

#[test]
fn a_fleet_run_is_deterministic_bit_for_bit() {
    let (a, ta) = run("worlds/swap4.toml");
    let (b, tb) = run("worlds/swap4.toml");
    assert_eq!(ta, tb, "same world, same seed: same trace");
    let (ja, jb) = (
        serde_json::to_string(&a).expect("json"),
        serde_json::to_string(&b).expect("json"),
    );
    assert_eq!(ja, jb);
    // One row per sample, with every body's columns.
    let text = String::from_utf8(ta).expect("utf-8");
    let header = text.lines().next().expect("header");
    assert!(header.starts_with("t,b0_x1,b0_x2,b0_c1"), "{header}");
    assert!(
        header.contains("b3_c1") && !header.contains("b4_x1"),
        "{header}"
    );
    assert_eq!(text.lines().count(), a.steps + 2);
}

#[test]
fn the_swap_with_communication_is_certified_and_every_part_says_so() {
    let (s, _) = run("worlds/swap4.toml");
    assert!(s.certified(), "{}", s.to_text());
    assert_eq!(s.body_count(), 4);
    assert!(s.bodies.iter().all(|b| b.summary.reached));
    let pairs = s.pairs.as_ref().expect("a pair certificate");
    assert_eq!(pairs.verdict, vcz::Verdict::Certified);
    assert!(pairs.first_violation.is_none());
}

#[test]
fn without_communication_the_judge_catches_the_head_on_collision() {
    let (s, _) = run("tests/fixtures/fleet/headon_no_communication.toml");
    assert_eq!(s.verdict, vcz::Verdict::Violated, "{}", s.to_text());
    let pairs = s.pairs.as_ref().expect("a pair certificate");
    let v = pairs
        .first_violation
        .as_ref()
        .expect("a body-body violation");
    assert_eq!(v.pair, (0, 1));
    // The judge's own geometry: a true touch with a depth, not only the engine's flag.
    assert_eq!(v.kind, ContactKind::Touch);
    assert_ne!(v.witness, Witness::Engine);
    assert!(v.depth > 0.0 && v.gap < 0.0, "{v:?}");
    assert!(
        s.notes.iter().any(|r| r.contains("between west and east")),
        "{:?}",
        s.notes
    );
    assert_eq!(pairs.min_clearance_pair, Some((0, 1)));
    assert_eq!(
        (s.bodies[0].label.as_str(), s.bodies[1].label.as_str()),
        ("west", "east")
    );
    assert!(pairs.min_clearance < 0.0);
    // The twin breaks the communication premise: its guarantee is void for that reason too.
    assert!(
        s.guarantee
            .reasons
            .contains(&vcz::report::summary::VoidReason::CommunicationOff)
    );
}

#[test]
fn without_communication_the_swap_is_not_certified_and_the_engine_names_the_pair() {
    let (s, _) = run("tests/fixtures/fleet/swap4_no_communication.toml");
    assert!(!s.certified());
    assert_ne!(s.verdict, vcz::Verdict::Certified, "{}", s.to_text());
    let pairs = s.pairs.as_ref().expect("a pair certificate");
    let c = pairs
        .first_violation
        .as_ref()
        .or(pairs.first_engine_contact.as_ref())
        .expect("the pair met");
    assert_eq!(c.pair, (0, 3), "{c:?}");
}

#[test]
fn vcz_run_writes_one_result_set_and_certify_reads_fleets_beside_single_bodies() {
    let dir = tmp("fleet-run");
    let out = dir.join("aisle");
    let o = vcz(&[
        "run",
        "worlds/aisle.toml",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(code(&o), 0, "{}", String::from_utf8_lossy(&o.stdout));
    for f in ["world.toml", "trace.csv", "summary.json", "manifest.json"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    vcz::report::set::verify(&out, &["world.toml", "trace.csv", "summary.json"])
        .expect("one consistent set");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("read"))
            .expect("json");
    assert_eq!(summary["verdict"], "certified");
    assert_eq!(summary["bodies"].as_array().map(Vec::len), Some(2));
    assert!(summary["run_id"].is_string());
    let o = vcz(&[
        "certify",
        "worlds/aisle.toml",
        "worlds/paper.toml",
        "tests/fixtures/fleet/headon_no_communication.toml",
        "--unchecked",
    ]);
    assert_eq!(code(&o), 1, "the twin fails the claim");
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("worlds/aisle.toml") && table.contains("certified"),
        "{table}"
    );
    assert!(table.contains("violated"), "{table}");
}

#[test]
fn one_body_s_world_type_refuses_a_fleet_in_words_at_its_bodies() {
    let text = std::fs::read_to_string(root().join("worlds/swap4.toml")).expect("swap4");
    let e = vcz::World::parse(&text, Path::new("swap4.toml"))
        .map(|_| ())
        .expect_err("a fleet is not one body");
    let line = line_of(&text, "[[bodies]]");
    let e = e.to_string();
    assert!(e.starts_with(&format!("swap4.toml:{line}:")), "{e}");
    assert!(e.contains("a multi-body world (`[[bodies]]`)"), "{e}");
    assert!(e.contains("Fleet::load"), "says what reads it: {e}");
}

#[test]
fn bodies_that_break_the_same_premise_are_named_in_one_line() {
    // Two bodies whose zones both start inside the same rock: one line naming both.
    let text = format!(
        "{HEAD}[[obstacles]]\nshape = {{ type = \"circle\", radius = 2.0 }}\nmotion = {{ type = \"static\", position = [0.0, 1.5] }}\n{}{}",
        rigid_body("a", [0.0, 0.0], [8.0, 0.0]),
        rigid_body("b", [0.0, 3.0], [8.0, 3.0])
    );
    let fleet = parse(&text).expect("parses");
    let v = vcz::app::violations(&fleet);
    assert!(!v.is_empty());
    assert!(
        v.iter().any(|x| x.message.starts_with("bodies a, b: ")),
        "{v:?}"
    );
}

/// Issue #23: `vcz compare` runs on a world of several bodies, each controller driving every
/// body: the VCZ-CBF row is certified with its guarantee intact (the claim, exit 0), and the
/// baselines, which see no other body, are not certified and say where the bodies met.
#[test]
fn compare_runs_on_a_fleet_and_only_the_method_is_certified() {
    let o = vcz(&["compare", "worlds/swap4.toml"]);
    let table = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(code(&o), 0, "{table}");
    let row = |name: &str| {
        table
            .lines()
            .find(|l| l.starts_with(&format!("{name} ")))
            .unwrap_or_else(|| panic!("no {name} row: {table}"))
            .to_string()
    };
    assert!(row("vcz").contains("certified     intact"), "{table}");
    for baseline in ["cbf-model", "nominal"] {
        let r = row(baseline);
        assert!(!r.contains(" certified "), "{r}");
        assert!(r.contains("bodies #"), "the pair met: {r}");
    }
}

/// Mutation survivor (issue #23, `pair_premises.rs`, then `fleet_checks.rs`): a problem between bodies displays as its
/// message (a library caller's `{problem}`), not as nothing.
#[test]
fn a_fleet_problem_displays_as_its_message() {
    let text = format!(
        "{HEAD}{}{}",
        rigid_body("a", [0.0, 0.0], [6.0, 0.0]),
        rigid_body("b", [0.0, 1.0], [6.0, 4.0])
    );
    let fleet = parse(&text).expect("parses");
    let p = vcz::world::pair_premises::check(&fleet);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].to_string(), p[0].message);
    assert!(p[0].to_string().starts_with("bodies a and b start"));
}
