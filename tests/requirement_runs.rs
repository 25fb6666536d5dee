//! Requirements on real runs: a world whose requirements hold (checked against its own
//! trace) and its twins that collide, are inconclusive, or collide body against body, where
//! no requirement on the clearance and never `certified` is reported satisfied.

use std::path::PathBuf;
use vcz::requirement::{CERTIFIED, Context, Monitor, RequirementSet, RequirementSpec};
use vcz::sim::{self, ControllerKind, RunOptions};
use vcz::world::World;
use vcz::world::bodies::Fleet;

use crate::support::cli::{tmp, vcz_ok};
use crate::support::script::{circle, obstacle, still, straight, world};

fn path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The world file at `rel` with `extra` appended (its own `[[requirement]]` tables).
fn with(rel: &str, extra: &str, from_to: Option<(&str, &str)>) -> Fleet {
    let mut text = std::fs::read_to_string(path(rel)).expect("fixture") + extra;
    if let Some((from, to)) = from_to {
        assert!(text.contains(from), "{rel} has no {from:?}");
        text = text.replace(from, to);
    }
    Fleet::parse(&text, &path(rel)).expect("parses")
}

fn requirement(name: &str, formula: &str) -> String {
    format!("\n[[requirement]]\nname = \"{name}\"\nformula = \"{formula}\"\n")
}

fn run_one(fleet: &Fleet, controller: ControllerKind) -> sim::RunResult {
    let options = RunOptions {
        record_trace: true,
        controller,
        ..RunOptions::default()
    };
    sim::run(fleet.single().expect("one body"), &options).expect("runs")
}

/// Column `name` of a trace's CSV text.
fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let i = header.iter().position(|h| *h == name).expect(name);
    lines
        .map(|l| l.split(',').nth(i).expect("cell").parse().expect("number"))
        .collect()
}

#[test]
fn the_paper_world_s_requirements_hold_and_agree_with_its_trace() {
    let fleet = Fleet::load(path("tests/fixtures/requirement/holds.toml")).expect("loads");
    let r = run_one(&fleet, ControllerKind::Vcz);
    let s = &r.summary;
    assert_eq!(s.verdict, vcz::Verdict::Certified);
    let names: Vec<&str> = s.requirements.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "wide_of_the_moving_disc",
            "inside_early",
            "stays_once_in",
            "confined",
            CERTIFIED
        ]
    );
    assert!(
        s.requirements
            .iter()
            .all(|r| r.satisfied && r.robustness > 0.0)
    );
    // G[0,t_f](clearance.moving > 0.2) is the least of min(d1, s1), less 0.2, bit for bit.
    let csv = r.trace.as_ref().expect("trace").to_csv();
    let (d, sw) = (column(&csv, "d1"), column(&csv, "s1"));
    let least = d
        .iter()
        .zip(&sw)
        .map(|(a, b)| a.min(*b))
        .fold(f64::INFINITY, f64::min);
    let got = s.requirement("wide_of_the_moving_disc").expect("there");
    assert_eq!(got.robustness, -0.2 + least);
    // F[0,9](target_distance < -0.5): the most of -0.5 - (|x - b_R| - 1.1) up to t = 9.
    let (t, x1, x2) = (column(&csv, "t"), column(&csv, "x1"), column(&csv, "x2"));
    let best = (0..t.len())
        .filter(|&k| t[k] <= 9.0 + 1e-9)
        .map(|k| -0.5 - ((x1[k] - 10.0).hypot(x2[k] - 10.0) - 1.1))
        .fold(f64::NEG_INFINITY, f64::max);
    let early = s.requirement("inside_early").expect("there").robustness;
    assert!((early - best).abs() < 1e-12, "{early} vs {best}");
    let json = serde_json::to_value(s).expect("json");
    assert_eq!(json["requirements"][4]["name"], CERTIFIED);
    assert_eq!(json["requirements"][4]["satisfied"], true);
}

#[test]
fn vcz_run_prints_one_line_per_requirement() {
    let out = tmp("requirement_run");
    let text = vcz_ok(&[
        "run",
        "tests/fixtures/requirement/holds.toml",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    for name in ["wide_of_the_moving_disc", "confined", CERTIFIED] {
        let line = format!("requirement     {name} holds (robustness ");
        assert!(text.contains(&line), "{text}");
    }
    let summary = std::fs::read_to_string(out.join("summary.json")).expect("summary");
    assert!(summary.contains("\"requirements\""));
}

/// A world without requirements writes none (its `summary.json` is what it was), unless the
/// run asks for `certified`.
#[test]
fn a_world_without_requirements_reports_none_unless_certified_is_asked() {
    let fleet = Fleet::load(path("tests/fixtures/worlds/valid.toml")).expect("loads");
    let w = fleet.single().expect("one");
    let plain = sim::run(w, &RunOptions::default()).expect("runs").summary;
    assert!(plain.requirements.is_empty());
    let json = serde_json::to_string(&plain).expect("json");
    assert!(!json.contains("requirements"));
    let asked = RunOptions {
        evaluate_certified: true,
        ..RunOptions::default()
    };
    let s = sim::run(w, &asked).expect("runs").summary;
    assert_eq!(s.requirements.len(), 1);
    let c = s.requirement(CERTIFIED).expect("certified");
    // This fixture misses its target: violated, and `certified` fails with it.
    assert_eq!(s.verdict, vcz::Verdict::Violated);
    assert!(!c.satisfied && c.robustness <= 0.0);
    let row = vcz::stress::stats::Row::of(0, 0, false, Some(&s));
    assert_eq!(row.requirements, vec![c.robustness]);
}

/// The tunnel: a bullet passes through the body between two clear samples. The judge's
/// swept bound sees it, so the clearance requirement fails; the slow twin holds.
#[test]
fn a_hit_between_samples_fails_the_clearance_requirement_and_its_twin_holds() {
    let req = requirement("clear", "G[0,t_f](clearance > 0)");
    let fast = with("tests/fixtures/judge/tunnel.toml", &req, None);
    let r = run_one(&fast, ControllerKind::Nominal);
    assert_eq!(r.summary.verdict, vcz::Verdict::Violated);
    let csv = r.trace.as_ref().expect("trace").to_csv();
    assert!(
        column(&csv, "d0").iter().all(|d| *d > 0.3),
        "every sample clear"
    );
    for name in ["clear", CERTIFIED] {
        let c = r.summary.requirement(name).expect(name);
        assert!(!c.satisfied && c.robustness <= 0.0, "{name}: {c:?}");
    }
    let slow = with(
        "tests/fixtures/judge/tunnel.toml",
        &req,
        Some(("velocity = [100.0, 0.0]", "velocity = [1.0, 0.0]")),
    );
    let r = run_one(&slow, ControllerKind::Nominal);
    assert_eq!(r.summary.verdict, vcz::Verdict::Certified);
    let c = r.summary.requirement("clear").expect("clear");
    assert!(c.satisfied, "{c:?}");
    assert!((c.robustness - (0.55 - 0.05 - 0.1)).abs() < 1e-9, "{c:?}");
    assert!(r.summary.requirement(CERTIFIED).expect("c").satisfied);
}

/// An engine-only contact (rapier stops the body micrometres short of the true surface):
/// every distance is positive, the run is inconclusive, and the clearance requirement is not
/// reported satisfied.
#[test]
fn an_inconclusive_run_never_satisfies_its_clearance_requirement() {
    let req = requirement("clear", "G[0,t_f](clearance > 0)");
    let fleet = with("tests/fixtures/judge/heavy_straight.toml", &req, None);
    let r = run_one(&fleet, ControllerKind::CbfModel);
    assert_eq!(r.summary.verdict, vcz::Verdict::Inconclusive);
    assert!(r.summary.min_clearance > 0.0);
    let c = r.summary.requirement("clear").expect("clear");
    assert!(!c.satisfied && c.robustness <= 0.0, "{c:?}");
}

/// A crafted step the judge cannot prove: a body at rest half a metre from a still disc
/// whose sampled pose is 0.8 m off its law (more than its distance, so
/// the proof along the law cannot join the samples) (`judge_records.rs`: bisection proves only steps
/// whose samples are on the law), fed to the judge and its rows to a requirement monitor.
/// Both samples and the f64 step bound are clear (0.78 m); the requirement is not satisfied.
#[test]
fn a_crafted_unproven_step_is_never_satisfied() {
    use vcz::report::trace::{BodyRow, Layout, TraceRow, TraceSink};
    let run = |shift: f64| {
        let w = world(
            None,
            vec![obstacle(circle(0.5), still(1.0, 0.0), 0.0, 0.0)],
            1.0,
        );
        let specs = vec![RequirementSpec {
            name: "clear".into(),
            formula: "G[0,1](clearance > 0)".into(),
        }];
        let context = Context::new(std::slice::from_ref(&w), &["w".to_string()]);
        let set = RequirementSet::compile(&specs, &context, false).expect("compiles");
        let mut judge = vcz::certify::Judge::new(&w).expect("judge");
        let mut monitor = Monitor::new(set, std::slice::from_ref(&w), None);
        let layout = Layout {
            bodies: 1,
            obstacles: 1,
            debris: 0,
        };
        monitor.begin(layout, 2).expect("begins");
        let mut clear = f64::INFINITY;
        for (t, body) in straight((0.0, 0.0), (0.0, 0.0), 1.0) {
            let mut k = w.obstacles[0].kinematics(t);
            k.position.y += shift;
            judge.observe(t, &body, &[k], &[false]);
            let rows = [BodyRow::default()];
            let row = TraceRow {
                t,
                bodies: &rows,
                obstacles: &[k],
                debris: &[],
                distances: judge.distances(),
                swept: judge.swept_bounds(),
                doubtful: judge.doubtful(),
            };
            clear = clear.min(judge.distances()[0].min(judge.swept_bounds()[0]));
            monitor.record(&row).expect("records");
        }
        let cert = judge.finish();
        // No `certified` in this set: the number it would take is not read.
        let result = monitor.results(f64::NAN)[0].clone();
        (cert, clear, result)
    };
    let (cert, clear, result) = run(0.0);
    assert_eq!(cert.verdict, vcz::Verdict::Certified);
    assert!(result.satisfied && (result.robustness - clear).abs() < 1e-15);
    let (cert, clear, result) = run(0.8);
    assert_eq!(cert.verdict, vcz::Verdict::Inconclusive, "{cert:#?}");
    assert!(clear > 0.7, "clear in f64: {clear}");
    assert!(!result.satisfied && result.robustness <= 0.0, "{result:?}");
}

/// Two bodies collide head on (communication off) with no obstacle: the clearance is +inf,
/// but `certified` follows the pair judge and fails, and a window past the run's early end
/// is capped at 0. Bare signals are the worst over the
/// bodies, `body.<label>.<signal>` one body's.
#[test]
fn a_fleet_s_body_contact_fails_certified_and_bare_signals_are_the_worst() {
    let extra = requirement("slow", "G[0,1](speed < 100)")
        + &requirement("west_slow", "G[0,1](body.west.speed < 100)")
        + &requirement("east_slow", "G[0,1](body.1.speed < 100)")
        + &requirement("whole_run", "G[0,t_f](speed < 100)");
    let fleet = with(
        "tests/fixtures/fleet/headon_no_communication.toml",
        &extra,
        None,
    );
    let mut trace = vcz::report::trace::Trace::new(0, 0, 0);
    let s = sim::run_fleet(&fleet, &RunOptions::default(), Some(&mut trace)).expect("runs");
    assert_eq!(s.verdict, vcz::Verdict::Violated);
    let c = s.requirement(CERTIFIED).expect("certified");
    assert!(!c.satisfied && c.robustness <= 0.0, "{c:?}");
    let csv = trace.to_csv();
    let top = |b: usize| {
        let (v1, v2) = (
            column(&csv, &format!("b{b}_v1")),
            column(&csv, &format!("b{b}_v2")),
        );
        let t = column(&csv, "t");
        let early = (0..t.len()).filter(|&k| t[k] <= 1.0 + 1e-9);
        early.map(|k| v1[k].hypot(v2[k])).fold(0.0, f64::max)
    };
    let rob = |n: &str| s.requirement(n).expect(n).robustness;
    assert!((rob("west_slow") - (100.0 - top(0))).abs() < 1e-12);
    assert!((rob("east_slow") - (100.0 - top(1))).abs() < 1e-12);
    assert_eq!(rob("slow"), rob("west_slow").min(rob("east_slow")));
    // The run stopped before t_f (the bodies lost confinement): a window past its last
    // sample is capped at 0, never satisfied.
    assert!(!s.certificate.completed);
    assert!(rob("whole_run") <= 0.0 && !s.requirement("whole_run").expect("w").satisfied);
}

/// The requirements' memory counts in the run's limits, refused before the run.
#[test]
fn the_requirements_memory_is_refused_past_the_limit() {
    let fleet = Fleet::load(path("tests/fixtures/requirement/holds.toml")).expect("loads");
    let mut options = RunOptions::default();
    options.limits.max_trace_bytes = 10_000;
    let e = sim::run(fleet.single().expect("one"), &options)
        .err()
        .expect("refused");
    let text = e.to_string();
    assert!(
        text.contains("requirements read") && text.contains("--max-trace-bytes"),
        "{text}"
    );
}

/// A world built in code with a bad formula is an error of the run, not a panic.
#[test]
fn a_bad_formula_in_a_world_built_in_code_is_an_error() {
    let mut w: World = Fleet::load(path("tests/fixtures/worlds/valid.toml"))
        .expect("loads")
        .bodies
        .remove(0);
    w.requirement.push(RequirementSpec {
        name: "bad".into(),
        formula: "G(clearance > 0)".into(),
    });
    let e = sim::run(&w, &RunOptions::default()).err().expect("refused");
    assert!(e.to_string().contains("unbounded `G`"), "{e}");
}

/// A sampled world's TOML (a campaign's or a search's replay) keeps its requirements, one
/// body or several, and reads back to the same robustness.
#[test]
fn a_replayed_world_keeps_its_requirements() {
    let fleet = Fleet::load(path("tests/fixtures/requirement/holds.toml")).expect("loads");
    let w = fleet.single().expect("one");
    let text = toml::to_string(w).expect("writes");
    let back = Fleet::parse(&text, &path("replay.toml")).expect("reads back");
    assert_eq!(back.requirements, fleet.requirements);
    assert_eq!(back.requirements.len(), 4);
    let extra = requirement("slow", "G[0,1](body.west.speed < 100)");
    let many = with(
        "tests/fixtures/fleet/headon_no_communication.toml",
        &extra,
        None,
    );
    let text = many.to_toml().expect("writes");
    let back = Fleet::parse(&text, &path("replay.toml")).expect("reads back");
    assert_eq!(back.requirements, many.requirements);
    let run = |f: &Fleet| sim::run_fleet(f, &RunOptions::default(), None).expect("runs");
    assert_eq!(run(&back).requirements, run(&many).requirements);
    let subject = vcz::stress::Subject::of(many);
    assert_eq!(
        vcz::requirement::names(subject.requirements()),
        ["slow", CERTIFIED]
    );
    let e = vcz::requirement::known(subject.requirements(), "fast").expect_err("unknown");
    assert!(e.contains("slow, certified"), "{e}");
}

/// A fleet's formula fault is at its line and column, as one body's.
#[test]
fn a_fleet_s_formula_fault_is_at_its_line_and_column() {
    let rel = "tests/fixtures/fleet/headon_no_communication.toml";
    let extra = requirement("slow", "G[0,1](body.north.speed < 100)");
    let text = std::fs::read_to_string(path(rel)).expect("fixture") + &extra;
    let e = Fleet::parse(&text, &path(rel))
        .expect_err("no north")
        .to_string();
    let (line, col) = vcz::world::line_col(&text, text.find("body.north").expect("there"));
    assert!(e.contains(&format!(":{line}:{col}:")), "{e}");
    assert!(e.contains("west, east"), "{e}");
}

/// An evaluated point's outcome carries each requirement's robustness, as a falsifier reads
/// it; `certified` of a world without requirements when the options ask for it.
#[test]
fn a_point_s_outcome_gives_the_robustness_a_search_minimises() {
    let fleet = Fleet::load(path("tests/fixtures/requirement/holds.toml")).expect("loads");
    let want = sim::run(fleet.single().expect("one"), &RunOptions::default())
        .expect("runs")
        .summary;
    let subject = vcz::stress::Subject::of(fleet);
    let base = RunOptions::default();
    let outcome = subject.run_point_into(&[], Vec::new(), (0, 7), None, &base);
    for r in &want.requirements {
        assert_eq!(
            outcome.robustness(&r.name),
            Some(r.robustness),
            "{}",
            r.name
        );
    }
    assert_eq!(outcome.robustness("no_such"), None);
    let plain = Fleet::load(path("tests/fixtures/judge/tunnel.toml")).expect("loads");
    let subject = vcz::stress::Subject::of(plain);
    let outcome = subject.run_point_into(&[], Vec::new(), (0, 0), None, &base);
    assert_eq!(outcome.robustness(CERTIFIED), None, "not asked");
    let asked = RunOptions {
        evaluate_certified: true,
        controller: ControllerKind::Nominal,
        ..RunOptions::default()
    };
    let outcome = subject.run_point_into(&[], Vec::new(), (0, 0), None, &asked);
    let rho = outcome.robustness(CERTIFIED).expect("asked");
    assert!(rho <= 0.0, "the tunnel is violated: {rho}");
}

/// One `certified`: the number a run's summary reports for it is the falsifier's objective,
/// bit for bit, on a run that holds (above 0, certified) and on its twins that do not (a
/// tunnel the nominal controller drives through, a fleet's head-on contact: at most 0), and
/// on the slow tunnel, which the nominal controller (no guarantee to void) passes clear.
#[test]
fn certified_in_the_summary_is_the_falsifier_s_objective_bit_for_bit() {
    use vcz::stress::falsify::objective::Objective;
    let asked = |controller| RunOptions {
        evaluate_certified: true,
        controller,
        ..RunOptions::default()
    };
    let mut seen = Vec::new();
    for (rel, controller) in [
        ("tests/fixtures/requirement/holds.toml", ControllerKind::Vcz),
        ("tests/fixtures/judge/tunnel.toml", ControllerKind::Nominal),
        ("slow tunnel", ControllerKind::Nominal),
        (
            "tests/fixtures/fleet/headon_no_communication.toml",
            ControllerKind::Vcz,
        ),
    ] {
        let fleet = match rel {
            "slow tunnel" => with(
                "tests/fixtures/judge/tunnel.toml",
                "",
                Some(("velocity = [100.0, 0.0]", "velocity = [1.0, 0.0]")),
            ),
            _ => Fleet::load(path(rel)).expect("loads"),
        };
        let s = sim::run_fleet(&fleet, &asked(controller), None).expect("runs");
        let reported = s.requirement(CERTIFIED).expect("asked").robustness;
        let objective = Objective::Certified.robustness(Some(&s));
        assert_eq!(reported.to_bits(), objective.to_bits(), "{rel}");
        assert_eq!(
            reported.to_bits(),
            vcz::requirement::certified::robustness(&s).to_bits()
        );
        assert_eq!(reported > 0.0, s.judged_clear(), "{rel}: {reported}");
        seen.push(reported > 0.0);
    }
    assert_eq!(seen, vec![true, false, true, false], "two hold, two fail");
}
