//! The paper's world (`worlds/paper.toml`) end to end, its determinism, a world whose QP is
//! infeasible, and the CLI's output files.

use nalgebra::Vector2;
use std::path::{Path, PathBuf};
use std::process::Command;
use vcz::control::{QpPath, QpStatus};
use vcz::report::trace::Trace;
use vcz::sim::{self, RunOptions, RunResult};
use vcz::world::World;

/// The trace's first columns, in the README's names and order.
const README_COLUMNS: [&str; 12] = [
    "t",
    "x1",
    "x2",
    "c1",
    "c2",
    "u1",
    "u2",
    "uc1",
    "uc2",
    "xi",
    "slack",
    "qp_status",
];

use crate::support::cli::root;

/// Loads and runs a world with its trace (assumptions unchecked: `sim::run` does not check).
fn run(path: PathBuf) -> (World, RunResult) {
    let world = World::load(&path).expect("world loads");
    let options = RunOptions {
        record_trace: true,
        ..RunOptions::default()
    };
    let result = sim::run(&world, &options).expect("run completes");
    (world, result)
}

fn paper() -> PathBuf {
    root().join("worlds/paper.toml")
}

/// Index of a named column.
fn col(trace: &Trace, name: &str) -> usize {
    let header = trace.header();
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    // Numeric rows skip the text columns `qp_status` and `qp_path`.
    let text: Vec<usize> = ["qp_status", "qp_path"]
        .iter()
        .map(|t| header.iter().position(|h| h == t).expect("text column"))
        .collect();
    assert!(!text.contains(&i), "{name} is a text column");
    i - text.iter().filter(|&&c| c < i).count()
}

#[test]
fn paper_world_meets_the_done_criteria() {
    let (world, result) = run(paper());
    let s = &result.summary;
    assert_eq!(s.world, "paper");
    assert!(s.reached, "not reached: {s:#?}");
    assert!(
        s.final_distance <= 1.1,
        "final distance {}",
        s.final_distance
    );
    assert!(s.final_distance <= s.target_radius);
    assert_eq!(s.target_radius, 1.1);
    assert!(s.min_clearance > 0.0, "min clearance {}", s.min_clearance);
    assert!(s.max_zone_error < 1.0, "max xi {}", s.max_zone_error);
    assert!(!s.confinement_lost);
    assert_eq!(s.qp_failures, 0, "{:?}", s.notes);
    assert_eq!(s.verdict, vcz::Verdict::Certified, "{:?}", s.notes);
    assert_eq!(s.horizon, 10.0);
    assert_eq!(s.steps, world.steps());
    assert_eq!(s.steps, 10_000);
    assert!(s.max_control.is_finite() && s.max_control > 0.0);

    let trace = result.trace.as_ref().expect("trace recorded");
    // One row per step from t = 0 to t = t_f inclusive.
    assert_eq!(trace.len(), s.steps + 1);
    let t = col(trace, "t");
    assert_eq!(trace.row(0)[t], 0.0);
    assert!((trace.row(trace.len() - 1)[t] - s.horizon).abs() < 1e-9);
    let dt = world.dt();
    for i in 1..trace.len() {
        let step = trace.row(i)[t] - trace.row(i - 1)[t];
        assert!((step - dt).abs() < 1e-9, "row {i}: t step {step}");
    }
    // The required columns, in the README's names.
    let header = trace.header();
    for name in README_COLUMNS {
        assert!(
            header.iter().any(|h| h == name),
            "header lacks {name}: {header:?}"
        );
    }
    for i in 0..trace.len() {
        assert_eq!(trace.status(i), QpStatus::Solved, "row {i}");
    }
    // Every sample's QP was answered by a named path, and the summary counts them.
    let count = |p: QpPath| (0..trace.len()).filter(|&i| trace.path(i) == p).count();
    let paths = &s.qp_paths;
    assert_eq!(count(QpPath::None), 0);
    assert_eq!(count(QpPath::Unconstrained), paths.unconstrained);
    assert_eq!(count(QpPath::Exact), paths.exact);
    assert_eq!(count(QpPath::Clarabel), paths.clarabel);
    assert!(paths.exact > 0, "{paths:?}");
}

#[test]
fn paper_summary_agrees_with_its_trace() {
    let (world, result) = run(paper());
    let s = &result.summary;
    let trace = result.trace.as_ref().expect("trace");
    let (x1, x2, xi, slack, c1, c2) = (
        col(trace, "x1"),
        col(trace, "x2"),
        col(trace, "xi"),
        col(trace, "slack"),
        col(trace, "c1"),
        col(trace, "c2"),
    );
    let last = trace.row(trace.len() - 1);
    let x_f = Vector2::new(last[x1], last[x2]);
    let final_distance = (x_f - world.target_center()).norm();
    assert!(
        (final_distance - s.final_distance).abs() < 1e-12,
        "{final_distance} vs {}",
        s.final_distance
    );

    let mut max_xi = 0.0f64;
    let mut clearance = (f64::INFINITY, 0.0);
    let mut slack_rows = 0;
    let r_c = world.controller.zone_radius.0;
    for i in 0..trace.len() {
        let row = trace.row(i);
        max_xi = max_xi.max(row[xi]);
        slack_rows += (row[slack] > 0.0) as usize;
        // xi = |x - c| / r_c, recomputed from the logged positions.
        let e = Vector2::new(row[x1] - row[c1], row[x2] - row[c2]);
        assert!((e.norm() / r_c - row[xi]).abs() < 1e-9, "row {i}: xi");
        // The body is a point: clearance to disc j is |x - b_j(t)| - r_j, from the world's
        // motion laws (independent of the judge).
        let t = row[col(trace, "t")];
        for o in &world.obstacles {
            let (b, _, r) = o.ball(t);
            let d = (Vector2::new(row[x1], row[x2]) - b).norm() - r;
            if d < clearance.0 {
                clearance = (d, t);
            }
        }
    }
    assert_eq!(max_xi, s.max_zone_error);
    assert_eq!(slack_rows, s.slack_steps);
    assert!(
        (clearance.0 - s.min_clearance).abs() < 1e-9,
        "{clearance:?} vs {}",
        s.min_clearance
    );
    assert!((clearance.1 - s.min_clearance_time).abs() < 1e-9);
}

#[test]
fn paper_runs_are_bit_identical() {
    let (_, a) = run(paper());
    let (_, b) = run(paper());
    let (ta, tb) = (a.trace.expect("trace"), b.trace.expect("trace"));
    let (ca, cb) = (ta.to_csv(), tb.to_csv());
    assert_eq!(ca.len(), cb.len());
    assert!(ca == cb, "two runs of the paper world differ");
    // Bit-identical means every value too, not just its printed form.
    for i in 0..ta.len() {
        let (ra, rb) = (ta.row(i), tb.row(i));
        assert!(
            ra.iter().zip(rb).all(|(x, y)| x.to_bits() == y.to_bits()),
            "row {i} differs"
        );
    }
    assert_eq!(a.summary, b.summary);
}

fn infeasible_worlds() -> [PathBuf; 2] {
    [
        root().join("tests/fixtures/worlds/qp_infeasible_fast_obstacle.toml"),
        root().join("tests/fixtures/worlds/qp_infeasible_surrounded.toml"),
    ]
}

#[test]
fn an_infeasible_qp_is_reported_not_hidden() {
    for path in infeasible_worlds() {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let (_, result) = run(path);
        let s = &result.summary;
        assert!(s.qp_failures > 0, "{name}: no QP failure reported: {s:#?}");
        assert!(vcz::check_certified(s).is_err(), "{name}");
        assert!(
            s.guarantee
                .reasons
                .contains(&vcz::report::summary::VoidReason::QpFallback),
            "{name}"
        );
        assert!(
            s.notes
                .iter()
                .any(|n| n.contains("infeasible") && n.contains(&s.qp_failures.to_string())),
            "{name}: no note on the infeasible QP: {:?}",
            s.notes
        );
        let trace = result.trace.as_ref().expect("trace");
        let (uc1, uc2) = (col(trace, "uc1"), col(trace, "uc2"));
        let mut failures = 0;
        // Each failed sample used the fallback: the last feasible u_c (zero before any).
        // (A few samples of the surrounded world, once the obstacles overlap the zone, come
        // back `failed` rather than `infeasible`: clarabel cannot certify either way there.
        // Both are failures, and both must use the fallback.)
        let mut last_feasible = Vector2::zeros();
        for i in 0..trace.len() {
            let row = trace.row(i);
            let uc = Vector2::new(row[uc1], row[uc2]);
            if trace.status(i).is_failure() {
                failures += 1;
                assert_eq!(uc, last_feasible, "{name} row {i}: not the fallback");
            } else {
                last_feasible = uc;
            }
        }
        assert_eq!(
            failures, s.qp_failures,
            "{name}: trace and summary disagree"
        );
        assert_eq!(
            trace.status(0),
            QpStatus::Infeasible,
            "{name}: infeasible from t = 0"
        );
    }
}

// ---- Through the binary -------------------------------------------------------------------

/// A fresh, unique output folder under cargo's temp dir for integration tests.
fn out_dir(tag: &str) -> PathBuf {
    let d =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("paper-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

const SUMMARY_FIELDS: [&str; 14] = [
    "world",
    "steps",
    "horizon",
    "reached",
    "final_distance",
    "target_radius",
    "min_clearance",
    "min_clearance_time",
    "max_zone_error",
    "confinement_lost",
    "qp_failures",
    "slack_steps",
    "max_control",
    "verdict",
];

#[test]
fn vcz_run_writes_trace_and_summary() {
    let dir = out_dir("cli");
    let out = Command::new(env!("CARGO_BIN_EXE_vcz"))
        .arg("run")
        .arg(paper())
        .arg("--out")
        .arg(&dir)
        .arg("--json")
        .current_dir(root())
        .output()
        .expect("run vcz");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "vcz run failed: {stderr}");
    let summary_text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    let summary: serde_json::Value = serde_json::from_str(&summary_text).expect("summary is JSON");
    for f in SUMMARY_FIELDS {
        assert!(
            summary.get(f).is_some(),
            "summary.json lacks {f}: {summary_text}"
        );
    }
    assert_eq!(summary["world"], "paper");
    assert_eq!(summary["verdict"], "certified");
    assert_eq!(summary["reached"], true);
    assert_eq!(summary["qp_failures"], 0);
    assert_eq!(summary["steps"], 10_000);
    assert_eq!(summary["target_radius"], 1.1);
    assert!(summary["min_clearance"].as_f64().expect("number") > 0.0);
    // --json prints the same summary on stdout, inside the run's one object.
    let printed: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("stdout is one JSON object");
    assert_eq!(printed["summary"], summary);

    // The written trace is the in-process trace, byte for byte (determinism across processes).
    let csv = std::fs::read_to_string(dir.join("trace.csv")).expect("trace.csv");
    let (_, result) = run(paper());
    assert!(
        csv == result.trace.expect("trace").to_csv(),
        "CLI trace differs from sim::run's"
    );
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    assert_eq!(&header[..12], &README_COLUMNS);
    assert_eq!(csv.lines().count(), 1 + 10_001);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn vcz_run_unchecked_reports_an_infeasible_qp() {
    let [fast, _] = infeasible_worlds();
    let dir = out_dir("infeasible");
    let out = Command::new(env!("CARGO_BIN_EXE_vcz"))
        .arg("run")
        .arg(&fast)
        .arg("--out")
        .arg(&dir)
        .arg("--unchecked")
        .current_dir(root())
        .output()
        .expect("run vcz");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.code().is_some() && !stderr.contains("panicked"),
        "{stderr}"
    );
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    assert!(
        summary["qp_failures"].as_u64().expect("count") > 0,
        "{summary}"
    );
    assert_ne!(summary["verdict"], "certified");
    // The readable report says it in words.
    assert!(
        stdout.contains("note:") && stdout.contains("infeasible"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(dir.join("trace.csv")).expect("trace.csv");
    assert!(
        csv.lines().skip(1).any(|l| l.contains(",infeasible,")),
        "no infeasible row"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The paper world with its `w = [...]` line replaced.
fn paper_with_wind(w: &str) -> Result<RunResult, String> {
    let text = std::fs::read_to_string(paper()).expect("paper.toml");
    let line = "w = [\"0.4*cos(t)\", \"0.4*sin(t)\"]";
    assert!(text.contains(line), "paper.toml's wind line moved");
    let world = World::parse(&text.replace(line, w), &paper()).map_err(|e| e.to_string())?;
    let options = RunOptions {
        record_trace: true,
        ..RunOptions::default()
    };
    sim::run(&world, &options).map_err(|e| e.to_string())
}

/// `w = [1e20, 0.00001]` as TOML numbers once ran with no wind at all and was certified:
/// the constant went through text exmex could not read and silently became 0.
#[test]
fn a_numeric_wind_is_the_wind_written() {
    let numbers = paper_with_wind("w = [1e20, 0.00001]");
    let strings = paper_with_wind("w = [\"1e20\", \"0.00001\"]");
    match (&numbers, &strings) {
        (Ok(a), Ok(b)) => {
            assert_eq!(a.summary, b.summary);
            let (ta, tb) = (a.trace.as_ref().expect("trace"), b.trace.as_ref());
            assert!(ta.to_csv() == tb.expect("trace").to_csv(), "traces differ");
            assert!(
                vcz::check_certified(&a.summary).is_err(),
                "a 1e20 N wind is certified"
            );
        }
        (Err(a), Err(b)) => assert_eq!(a, b),
        _ => panic!(
            "numbers gave {:?}, strings {:?}",
            numbers.is_ok(),
            strings.is_ok()
        ),
    }
    // A small constant wind is that wind: the run differs from the windless one.
    let small = paper_with_wind("w = [0.00001, 0.0]").expect("runs");
    let none = paper_with_wind("w = [0.0, 0.0]").expect("runs");
    assert_ne!(small.summary.final_distance, none.summary.final_distance);
}
