//! A rigid plant whose state would become non-finite: the run must stop at the very step that
//! did it, and no non-finite sample may reach the judge (nor the trace). A plant that noticed
//! one step late would hand the loop a NaN body to judge first, and on the last step nothing
//! would notice at all: the NaN sample would be judged and the run end as if it had finished.
//!
//! Two ways in: a wrapped plant that passes a NaN command at step `K` (mid-run and on the last
//! step), and a world whose wind field turns NaN from t = 0.025 on (`sqrt(0.0226 - t)`).

use nalgebra::Vector2;
use std::sync::{Arc, Mutex};
use vcz::plant::{Applied, Plant, PlantError};
use vcz::report::summary::Summary;
use vcz::report::trace::Trace;
use vcz::sim::{self, ControllerKind, RunOptions};
use vcz::world::{Kinematics, World};

/// `worlds/paper_rigid.toml` with a 50 ms horizon (12 steps of the rigid default 1/240 s), its
/// wind field replaced by `field` (none when `None`) and its mass by `mass`.
fn short_world(field: Option<&str>, mass: &str) -> World {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/paper_rigid.toml");
    let text = std::fs::read_to_string(&path).expect("paper_rigid");
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("sine =") && (field.is_some() || !l.starts_with("field =")))
        .map(|l| match l {
            "mass = 1.5" => format!("mass = {mass}"),
            "horizon = 10.0" => "horizon = 0.05".to_string(),
            l if l.starts_with("field =") => format!("field = {}", field.unwrap_or_default()),
            l => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(text.contains(&format!("mass = {mass}")) && text.contains("horizon = 0.05"));
    let world = World::parse(&text, &path).expect("the short world parses");
    assert_eq!(world.time_grid().steps, 12);
    world
}

/// The real rigid plant, keeping every body state the loop reads in `seen`; at step `at` (if
/// any) its command is replaced by `command`, at every other step by 0 when `hold` is set.
struct Watched {
    inner: Box<dyn Plant>,
    at: Option<usize>,
    command: Vector2<f64>,
    hold: bool,
    k: usize,
    seen: Arc<Mutex<Vec<Kinematics>>>,
}

impl Plant for Watched {
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn body_at(&self, i: usize) -> Kinematics {
        let b = self.inner.body_at(i);
        self.seen.lock().expect("seen").push(b);
        b
    }
    fn obstacles(&self, out: &mut [Kinematics]) {
        self.inner.obstacles(out)
    }
    fn engine_contacts(&self, i: usize, out: &mut [bool]) {
        self.inner.engine_contacts(i, out)
    }
    fn step_all(
        &mut self,
        inputs: &[(Vector2<f64>, f64)],
        applied: &mut [Applied],
    ) -> Result<(), PlantError> {
        let (input, torque) = inputs[0];
        let input = match (self.at == Some(self.k), self.hold) {
            (true, _) => self.command,
            (false, true) => Vector2::zeros(),
            (false, false) => input,
        };
        self.k += 1;
        self.inner.step_all(&[(input, torque)], applied)
    }
}

/// Runs `world` on its watched rigid plant; the summary, trace and body reads.
fn run(world: &World, at: Option<usize>, command: Vector2<f64>, hold: bool) -> Watch {
    let seen = Arc::new(Mutex::new(Vec::new()));
    let plant = Box::new(Watched {
        inner: sim::plant(world, 0).expect("the rigid plant"),
        at,
        command,
        hold,
        k: 0,
        seen: Arc::clone(&seen),
    });
    // The nominal baseline: no zone to lose on so short a horizon.
    let mut c = sim::controller(world, ControllerKind::Nominal).expect("controller");
    let options = RunOptions {
        record_trace: true,
        ..RunOptions::default()
    };
    let r = sim::run_with_plant(world, plant, c.as_mut(), "nominal", &options).expect("run");
    let seen = seen.lock().expect("seen").clone();
    Watch {
        summary: r.summary,
        trace: r.trace.expect("trace"),
        seen,
    }
}

struct Watch {
    summary: Summary,
    trace: Trace,
    seen: Vec<Kinematics>,
}

fn finite(b: &Kinematics) -> bool {
    [
        b.position.x,
        b.position.y,
        b.velocity.x,
        b.velocity.y,
        b.angle,
        b.spin,
    ]
    .iter()
    .all(|v| v.is_finite())
}

/// The run stopped with a plant error at step `k` (its start time), and nothing non-finite
/// was read from the plant, traced or judged.
fn stopped_at(world: &World, w: &Watch, k: usize) {
    let s = &w.summary;
    let e = s.plant_error.as_ref().expect("the plant error is reported");
    assert_eq!(e.step, k, "{e:?}");
    assert_eq!(
        e.time.to_bits(),
        world.time_grid().time(k).to_bits(),
        "{e:?}"
    );
    assert!(e.message.contains("non-finite"), "{e:?}");
    assert_eq!(s.steps, k, "the steps before it were taken");
    assert_ne!(s.verdict, vcz::Verdict::Certified);
    assert_eq!(w.seen.len(), k + 1, "one body read per sample, none after");
    assert!(w.seen.iter().all(finite), "a non-finite body: {:?}", w.seen);
    assert_eq!(
        w.trace.len(),
        k + 1,
        "the trace ends at the failing step's sample"
    );
    let header = w.trace.header();
    let numeric: Vec<&String> = header
        .iter()
        .filter(|h| !["qp_status", "qp_path"].contains(&h.as_str()))
        .collect();
    for col in [
        "t", "x1", "x2", "v1", "v2", "angle", "spin", "d0", "d1", "s0", "s1",
    ] {
        let at = numeric
            .iter()
            .position(|h| h.as_str() == col)
            .unwrap_or_else(|| panic!("no column {col} in {header:?}"));
        // The swept bound of a step is on the row that ends it: none on row 0.
        let first = usize::from(col.starts_with('s') && col != "spin");
        for i in first..w.trace.len() {
            assert!(w.trace.row(i)[at].is_finite(), "{col} at row {i}");
        }
    }
    let cert = &s.certificate;
    for (what, v) in [
        ("min clearance", cert.min_clearance),
        ("min swept bound", cert.min_swept_bound),
        ("final distance", cert.final_distance),
    ] {
        assert!(v.is_finite(), "{what} is {v}");
    }
}

const NAN: Vector2<f64> = Vector2::new(f64::NAN, 0.0);

#[test]
fn a_nan_command_stops_the_rigid_run_at_its_step() {
    let world = short_world(None, "1.5");
    // Its twin: the same run without the NaN goes to the horizon, reading every sample.
    let whole = run(&world, None, NAN, false);
    assert!(whole.summary.plant_error.is_none());
    assert_eq!((whole.summary.steps, whole.seen.len()), (12, 13));
    stopped_at(&world, &run(&world, Some(6), NAN, false), 6);
}

#[test]
fn a_nan_command_on_the_last_step_is_reported_too() {
    let world = short_world(None, "1.5");
    stopped_at(&world, &run(&world, Some(11), NAN, false), 11);
}

#[test]
fn a_wind_turning_nan_stops_the_rigid_run_at_its_step() {
    // sqrt(0.0226 - t): finite up to t = 5/240 = 0.0208, NaN from t = 6/240 = 0.025.
    let world = short_world(Some(r#"["sqrt(0.0226 - t)", "0"]"#), "1.5");
    stopped_at(&world, &run(&world, None, NAN, false), 6);
}

/// rapier 0.36 caps a body's speed at `normalized_max_linear_velocity * length_unit` = 400 m/s
/// after each substep by `v *= 400 / |v|`; when `|v|` overflowed (a finite push of 1e308 N on a
/// 0.1 g body: `F h / m` is past `f64::MAX`) the body was left at rest, and the plant reported
/// neither the push nor a non-finite state. The plant now lifts the cap and refuses a step
/// whose velocity change is not a number, at that step.
#[test]
fn a_push_past_what_the_engine_represents_is_a_plant_error() {
    let world = short_world(None, "1e-4");
    let push = Vector2::new(1e308, 0.0);
    stopped_at(&world, &run(&world, Some(6), push, true), 6);
}

/// The twin: a push that f64 represents acts in full. 1e5 N on the 0.1 g body for one step
/// of 1/240 s adds about 4e6 m/s, past rapier's default cap of 400 m/s, which no longer
/// rewrites what the force did.
#[test]
fn a_fast_push_acts_in_full_without_the_engine_s_speed_cap() {
    let world = short_world(None, "1e-4");
    let w = run(&world, Some(6), Vector2::new(1e5, 0.0), true);
    assert!(
        w.summary.plant_error.is_none(),
        "{:?}",
        w.summary.plant_error
    );
    // A row holds the numeric columns: the header without the QP's two text columns.
    let v1 = w
        .trace
        .header()
        .iter()
        .filter(|h| !["qp_status", "qp_path"].contains(&h.as_str()))
        .position(|h| h == "v1")
        .expect("v1");
    let after = w.trace.row(7)[v1];
    assert!(
        after > 1e6,
        "the push's velocity change is kept: v1 = {after}"
    );
}
