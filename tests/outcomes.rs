//! Two facts, two fields (issue #10): the judge's `verdict` is geometry alone, the method's
//! `guarantee` is its own premises; a run ends at `t_f` exactly; `--unchecked` leaves a trace.

use std::path::PathBuf;
use vcz::report::summary::VoidReason;
use vcz::sim::{self, RunOptions};
use vcz::world::World;
use vcz::{Summary, Verdict};

use crate::support::cli::root;

fn text(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).expect("world file reads")
}

fn parse(text: &str, name: &str) -> World {
    World::parse(text, &PathBuf::from(name)).expect("world parses")
}

fn run(world: &World, record_trace: bool) -> sim::RunResult {
    let options = RunOptions {
        record_trace,
        ..RunOptions::default()
    };
    sim::run(world, &options).expect("run completes")
}

fn paper_with(from: &str, to: &str) -> World {
    let t = text("worlds/paper.toml");
    assert!(t.contains(from), "the paper world has no `{from}`");
    parse(&t.replace(from, to), "paper_variant.toml")
}

/// The last sample is at `t_f` itself, whatever `dt`: a horizon that is not a multiple of
/// `dt` ends with one shortened step (before: "stopped at t = 10.0000, before t_f = 10.0004").
#[test]
fn a_horizon_off_the_step_grid_ends_at_t_f_and_is_certified() {
    let world = paper_with("horizon = 10.0", "horizon = 10.0004");
    let r = run(&world, true);
    let s = &r.summary;
    assert_eq!(s.verdict, vcz::Verdict::Certified, "{:?}", s.notes);
    assert!(s.certificate.completed);
    assert_eq!(s.steps, 10_001);
    let trace = r.trace.expect("trace");
    let last = trace.row(trace.len() - 1)[0];
    assert_eq!(last, 10.0004, "the last sample is at t_f");
    let before = trace.row(trace.len() - 2)[0];
    assert!((last - before - 4e-4).abs() < 1e-9, "one shortened step");
}

/// A rigid world with `dt = 0.007` and `t_f = 16` ends at 16, not at 16.002.
#[test]
fn a_rigid_run_never_runs_past_t_f() {
    let t = text("worlds/paper_rigid.toml");
    let t = t.replacen("horizon = 10.0", "horizon = 16.0\ndt = 0.007", 1);
    let world = parse(&t, "rigid_off_grid.toml");
    let r = run(&world, true);
    let trace = r.trace.expect("trace");
    let times: Vec<f64> = (0..trace.len()).map(|i| trace.row(i)[0]).collect();
    assert_eq!(*times.last().expect("rows"), 16.0);
    assert!(times.windows(2).all(|w| w[1] > w[0]), "time increases");
    assert!(r.summary.certificate.completed, "{:?}", r.summary.notes);
}

/// Saturation leaves the geometry certified but voids the guarantee, and `check_certified`
/// refuses the run (before: `certified` with a note only).
#[test]
fn saturation_voids_the_guarantee_not_the_geometry() {
    let t = text("worlds/paper_rigid.toml").replace(
        "actuator = { gain = [[0.8, 0.0], [0.0, 0.5]] }",
        "actuator = { gain = [[0.8, 0.0], [0.0, 0.5]], force_limit = 8.0 }",
    );
    let s = run(&parse(&t, "limited.toml"), false).summary;
    assert!(s.saturated_steps > 0);
    assert!(!s.guarantee.is_intact());
    assert!(s.guarantee.reasons.contains(&VoidReason::Saturation));
    let why = vcz::check_certified(&s).expect_err("a saturated run is not certified");
    assert!(why.contains("saturation"), "{why}");
    let json = serde_json::to_value(&s).expect("json");
    assert_eq!(json["guarantee"]["status"], "void");
    assert!(
        json["guarantee"]["reasons"]
            .as_array()
            .expect("reasons")
            .iter()
            .any(|r| r == "saturation")
    );
}

/// The paper world: both facts hold, and say so in the JSON.
#[test]
fn the_paper_world_has_both_facts() {
    let s = run(&paper_with("", ""), false).summary;
    assert_eq!(s.verdict, Verdict::Certified);
    assert!(s.guarantee.is_intact(), "{:?}", s.guarantee);
    assert!(s.assumptions.iter().all(|a| a.holds && a.result == "holds"));
    assert!(s.assumptions.len() >= 8, "{:?}", s.assumptions);
    vcz::check_certified(&s).expect("certified");
    let json = serde_json::to_value(&s).expect("json");
    assert_eq!(json["verdict"], "certified");
    assert_eq!(json["guarantee"]["status"], "intact");
}

/// An infeasible QP leaves the verdict to the geometry and voids the guarantee (before: the
/// verdict was turned into `inconclusive`, mixing the two questions).
#[test]
fn a_qp_fallback_voids_the_guarantee() {
    let world = World::load(root().join("tests/fixtures/worlds/qp_infeasible_surrounded.toml"))
        .expect("loads");
    let s = run(&world, false).summary;
    assert!(s.qp_failures > 0);
    assert!(s.guarantee.reasons.contains(&VoidReason::QpFallback));
    assert_eq!(
        s.verdict, s.certificate.verdict,
        "the verdict is the judge's"
    );
    assert!(vcz::check_certified(&s).is_err());
}

fn broken(s: &Summary) -> Vec<&str> {
    s.assumptions
        .iter()
        .filter(|a| !a.holds)
        .map(|a| a.rule.as_ref())
        .collect()
}

/// A world run past a broken assumption (`--unchecked`) says which one in `summary.json`,
/// in words, and its guarantee is void even where the geometry is clean.
#[test]
fn a_broken_assumption_is_recorded_in_the_summary() {
    let world = paper_with("alpha_reach = 8.0", "alpha_reach = 0.1");
    let s = run(&world, false).summary;
    assert_eq!(
        broken(&s),
        ["reach feasibility (alpha_reach >= 2 |r_r'| / r_rf)"]
    );
    let a = s.assumptions.iter().find(|a| !a.holds).expect("broken");
    assert!(a.result.contains("alpha_reach = 0.1000"), "{}", a.result);
    assert!(s.guarantee.reasons.contains(&VoidReason::Assumption));
    assert!(
        s.notes.iter().any(|n| n.contains("assumptions")),
        "{:?}",
        s.notes
    );
    let json = serde_json::to_value(&s).expect("json");
    let listed = json["assumptions"].as_array().expect("assumptions");
    assert!(listed.iter().any(|a| a["holds"] == false));
}

/// A baseline carries no guarantee: its runs say `none`, never `intact`, so a lucky baseline
/// run is never certified by `check_certified`.
#[test]
fn baselines_carry_no_guarantee() {
    let world = paper_with("", "");
    for kind in [sim::ControllerKind::Nominal, sim::ControllerKind::CbfModel] {
        let options = RunOptions {
            controller: kind,
            ..RunOptions::default()
        };
        let s = sim::run(&world, &options).expect("runs").summary;
        assert_eq!(
            s.guarantee.status,
            vcz::report::summary::GuaranteeStatus::None,
            "{}",
            kind.name()
        );
        assert!(vcz::check_certified(&s).is_err(), "{}", kind.name());
    }
}

/// Screening is recorded per sample (`qp_rows` in the trace) and summed up in the summary:
/// with 150 discs the answering solver keeps a few rows; with the paper's two obstacles, all
/// four (two avoid rows, the reach row and `s >= 0`), since nothing is screened under 16 rows.
#[test]
fn rows_kept_by_the_qp_are_recorded() {
    let world = World::load(root().join("worlds/debris_field.toml")).expect("loads");
    let r = run(&world, true);
    let trace = r.trace.expect("trace");
    let header = trace.header();
    let numeric: Vec<&String> = header
        .iter()
        .filter(|h| *h != "qp_status" && *h != "qp_path")
        .collect();
    let col = numeric
        .iter()
        .position(|h| *h == "qp_rows")
        .expect("a qp_rows column");
    let solved: Vec<f64> = (0..trace.len())
        .filter(|&i| {
            matches!(
                trace.path(i),
                vcz::control::QpPath::Exact | vcz::control::QpPath::Clarabel
            )
        })
        .map(|i| trace.row(i)[col])
        .collect();
    let q = r.summary.qp_rows;
    assert_eq!(q.samples, solved.len());
    assert_eq!(q.max as f64, solved.iter().cloned().fold(0.0, f64::max));
    let mean = solved.iter().sum::<f64>() / solved.len() as f64;
    assert!((q.mean.expect("a mean") - mean).abs() < 1e-9);
    let offered = world.obstacles.len() + 1;
    assert!(
        q.max <= 16 && mean < offered as f64 / 4.0,
        "{q:?} of {offered}"
    );

    let paper = run(&paper_with("", ""), false).summary.qp_rows;
    assert!(paper.samples > 0);
    assert_eq!((paper.max, paper.mean), (4, Some(4.0)), "{paper:?}");
}

/// The verdict prints as its name and honours width, as the tables rely on.
#[test]
fn verdicts_print_as_their_names() {
    assert_eq!(format!("{}", Verdict::Certified), "certified");
    assert_eq!(format!("{:<13}|", Verdict::Violated), "violated     |");
    assert_eq!(format!("{}", Verdict::Inconclusive), "inconclusive");
}
