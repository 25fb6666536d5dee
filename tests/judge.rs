//! The judge against runs that really collide (negative controls), against an independent
//! recomputation of its clearances, and against injected faults.

use nalgebra::{Rotation2, Vector2};
use std::path::PathBuf;
use vcz::certify::{ContactKind, Witness};
use vcz::plant::{Applied, Plant, PlantError};
use vcz::sim::{self, ControllerKind, RunOptions};
use vcz::world::shape::ShapeSpec;
use vcz::world::{Kinematics, World};

fn path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn load(rel: &str) -> World {
    World::load(path(rel)).expect("world loads")
}

/// The fixture at `rel` with `from` replaced by `to` (which must occur).
fn load_with(rel: &str, from: &str, to: &str) -> World {
    let text = std::fs::read_to_string(path(rel)).expect("fixture readable");
    assert!(text.contains(from), "{rel} has no {from:?}");
    World::parse(&text.replace(from, to), &path(rel)).expect("variant parses")
}

fn traced(world: &World, controller: ControllerKind) -> sim::RunResult {
    sim::run(
        world,
        &RunOptions {
            record_trace: true,
            controller,
            ..RunOptions::default()
        },
    )
    .expect("run")
}

/// The run's first true touch, asserting that the verdict is `violated`.
fn touched(r: &sim::RunResult) -> vcz::certify::Contact {
    let c = &r.summary.certificate;
    assert_eq!(r.summary.verdict, vcz::Verdict::Violated, "{c:#?}");
    c.first_violation.clone().expect("a true touch")
}

/// Asserts that the judge certified the run.
fn certified(r: &sim::RunResult) {
    let s = &r.summary;
    assert_eq!(s.verdict, vcz::Verdict::Certified, "{:?}", s.notes);
}

/// The run's trace as CSV text.
fn csv_of(r: &sim::RunResult) -> String {
    r.trace.as_ref().expect("traced").to_csv()
}

/// Column index by header name.
fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// Plain-geometry distance from a disc (center `p`, radius `r`) to a posed true shape; only
/// circles and boxes, written out by hand so that the check shares nothing with parry.
fn plain_distance(p: Vector2<f64>, r: f64, shape: &ShapeSpec, at: Vector2<f64>, angle: f64) -> f64 {
    match shape {
        ShapeSpec::Circle { radius } => (p - at).norm() - radius.0 - r,
        ShapeSpec::Box { half_extents } => {
            let q = Rotation2::new(-angle) * (p - at);
            let (hx, hy) = (half_extents[0].0, half_extents[1].0);
            let dx = q.x.abs() - hx;
            let dy = q.y.abs() - hy;
            let outside = Vector2::new(dx.max(0.0), dy.max(0.0)).norm();
            let inside = dx.max(dy).min(0.0);
            outside + inside - r
        }
        // A wall or compound: its nearest part (each a circle or box here).
        ShapeSpec::Wall { .. } | ShapeSpec::Compound { .. } => shape
            .convex_parts()
            .iter()
            .map(|part| {
                let at = at + Rotation2::new(angle) * part.offset;
                plain_distance(p, r, &part.shape, at, angle + part.angle)
            })
            .fold(f64::INFINITY, f64::min),
        other => panic!("plain geometry covers circles and boxes only, not {other:?}"),
    }
}

/// Recomputes every sample's clearance from the trace and the world's shapes alone.
fn recompute(world: &World, csv: &str) -> Vec<(f64, usize, f64)> {
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let body_r = match world.body_shape() {
        None => 0.0,
        Some(ShapeSpec::Circle { radius }) => radius.0,
        Some(other) => panic!("this check needs a disc or point body, not {other:?}"),
    };
    let (ct, cx, cy) = (col(&header, "t"), col(&header, "x1"), col(&header, "x2"));
    let mut out = Vec::new();
    for line in lines {
        let v: Vec<&str> = line.split(',').collect();
        let f = |i: usize| v[i].parse::<f64>().unwrap();
        let p = Vector2::new(f(cx), f(cy));
        for (j, o) in world.obstacles.iter().enumerate() {
            let at = Vector2::new(
                f(col(&header, &format!("o{j}_x"))),
                f(col(&header, &format!("o{j}_y"))),
            );
            let angle = f(col(&header, &format!("o{j}_angle")));
            out.push((f(ct), j, plain_distance(p, body_r, &o.shape, at, angle)));
        }
    }
    out
}

/// The certified minimum clearance equals an independent recomputation to 1e-9, on worlds
/// with circles and (rotating) boxes, for a point body and for a disc body.
#[test]
fn certified_clearance_matches_plain_geometry() {
    for rel in [
        "worlds/paper.toml",
        "worlds/paper_rigid.toml",
        "worlds/corridor.toml",
    ] {
        let world = load(rel);
        let result = traced(&world, ControllerKind::Vcz);
        let csv = csv_of(&result);
        let (t, j, d) = recompute(&world, &csv)
            .into_iter()
            .min_by(|a, b| a.2.total_cmp(&b.2))
            .unwrap();
        let s = &result.summary;
        assert_eq!(s.verdict, vcz::Verdict::Certified, "{rel}");
        assert!(
            (s.min_clearance - d).abs() <= 1e-9,
            "{rel}: judge {} vs plain {d}",
            s.min_clearance
        );
        assert_eq!(s.certificate.min_clearance_obstacle, Some(j), "{rel}");
        assert!((s.min_clearance_time - t).abs() < 1e-12, "{rel}");
    }
}

/// First row whose plain-geometry distance is within the engine's contact tolerance.
fn first_real_contact(world: &World, csv: &str, tolerance: f64) -> Option<(f64, usize)> {
    recompute(world, csv)
        .into_iter()
        .find(|(_, _, d)| *d <= tolerance)
        .map(|(t, j, _)| (t, j))
}

/// Goal seeking really hits the obstacle in this world; the judge must say so, name it, and
/// date it within one step of the contact found from the trace by plain geometry. (The
/// CBF-on-a-model baseline is stopped by the engine short of the surface: see
/// `speculative_contact_is_engine_only`.)
#[test]
fn baselines_that_collide_are_caught() {
    let world = load("tests/fixtures/judge/heavy_straight.toml");
    let r = traced(&world, ControllerKind::Nominal);
    let csv = csv_of(&r);
    // Rapier stops a body a hair short of the surface (it leaves a gap of up to about 1e-4
    // after an impact), so "real contact" is a plain distance under 1e-3.
    let (t_real, j_real) = first_real_contact(&world, &csv, 1e-3).expect("the baseline hits");
    let v = touched(&r);
    assert_eq!(v.kind, ContactKind::Touch);
    assert_eq!(v.obstacle, j_real);
    assert!(
        (v.time - t_real).abs() <= world.dt() + 1e-12,
        "judge {} vs real {t_real}",
        v.time
    );
}

/// One world, two controllers: on `paper_rigid` goal seeking collides and VCZ-CBF keeps clear.
/// (VCZ-CBF cannot twin `heavy_straight` itself: its gains, tuned for 1 kg, lose confinement
/// on that 10 kg body before it moves, so the pair is drawn on a world both can run.)
#[test]
fn one_world_nominal_collides_and_vcz_keeps_clear() {
    let world = load("worlds/paper_rigid.toml");
    let vcz = traced(&world, ControllerKind::Vcz).summary;
    let nominal = traced(&world, ControllerKind::Nominal).summary;
    assert_eq!(vcz.verdict, vcz::Verdict::Certified);
    assert!(vcz.certificate.first_violation.is_none());
    assert_eq!(nominal.verdict, vcz::Verdict::Violated);
    assert!(nominal.certificate.first_violation.is_some());
}

/// A plant whose reported body pose is moved onto an obstacle for a few steps.
struct Teleport {
    inner: Box<dyn Plant>,
    from_step: usize,
    steps: usize,
    onto: Vector2<f64>,
    k: usize,
}

impl Plant for Teleport {
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn body_at(&self, i: usize) -> Kinematics {
        let mut b = self.inner.body_at(i);
        if (self.from_step..self.from_step + self.steps).contains(&self.k) {
            b.position = self.onto;
        }
        b
    }
    fn obstacles(&self, out: &mut [Kinematics]) {
        self.inner.obstacles(out)
    }
    fn step_all(
        &mut self,
        inputs: &[(Vector2<f64>, f64)],
        applied: &mut [Applied],
    ) -> Result<(), PlantError> {
        self.k += 1;
        self.inner.step_all(inputs, applied)
    }
}

/// An overlap injected into the body's pose is caught at the right time and obstacle.
#[test]
fn injected_overlap_is_violated() {
    let world = load("worlds/paper_rigid.toml");
    let inner = sim::plant(&world, 0).unwrap();
    let onto = world.obstacles[1].kinematics(500.0 * world.dt()).position;
    let plant = Box::new(Teleport {
        inner,
        from_step: 500,
        steps: 3,
        onto,
        k: 0,
    });
    let mut c = sim::controller(&world, ControllerKind::Vcz).unwrap();
    let r = sim::run_with_plant(&world, plant, c.as_mut(), "vcz", &RunOptions::default()).unwrap();
    let v = touched(&r);
    assert_eq!(v.obstacle, 1);
    assert_eq!(v.witness, Witness::Sample);
    // Seen at sample 500; the step into it started clear, so the time of first contact is the
    // time of impact on the straight line from sample 499 (the teleport is one jump).
    assert!((v.witness_time - 500.0 * world.dt()).abs() < 1e-9);
    assert!(v.time > 499.0 * world.dt() && v.time <= v.witness_time);
    assert!(
        v.depth > 1.0,
        "a disc at the center of a 1.5 m disc is deep inside"
    );
}

/// A fast obstacle that passes through the body between two clear samples is never certified.
#[test]
fn tunnelling_obstacle_is_not_certified() {
    let world = load("tests/fixtures/judge/tunnel.toml");
    let r = traced(&world, ControllerKind::Nominal);
    let trace = csv_of(&r);
    // Every sample is clear: the hit happens only between samples.
    assert!(recompute(&world, &trace).iter().all(|(_, _, d)| *d > 0.3));
    let c = &r.summary.certificate;
    assert_ne!(r.summary.verdict, vcz::Verdict::Certified);
    assert!(c.min_swept_bound < 0.0);
    // Parry's time of impact pins it: the disc reaches the point at t = 0.0045 s.
    let v = c
        .first_violation
        .as_ref()
        .expect("time of impact finds the hit");
    assert_eq!(v.witness, Witness::TimeOfImpact);
    assert!((v.time - 0.0045).abs() < 1e-4, "{}", v.time);
}

/// The slow twin of the tunnel: the same bullet on the same line at 1 m/s instead of 100 m/s
/// is 0.45 m away at t = 0 and 0.4 m at t_f = 0.05: never touched, and certified.
#[test]
fn slow_twin_of_the_tunnel_is_certified() {
    let world = load_with(
        "tests/fixtures/judge/tunnel.toml",
        "velocity = [100.0, 0.0]",
        "velocity = [1.0, 0.0]",
    );
    let r = traced(&world, ControllerKind::Nominal);
    certified(&r);
    let expected = 0.55 - 1.0 * 0.05 - 0.1;
    assert!((r.summary.min_clearance - expected).abs() < 1e-9);
}

/// The offset twin of the tunnel: the same bullet at the same speed a metre off the body's
/// line is certified.
#[test]
fn offset_miss_twin_of_the_tunnel_is_certified() {
    let world = load_with(
        "tests/fixtures/judge/tunnel.toml",
        "start = [-0.55, 0.0]",
        "start = [-0.55, 1.0]",
    );
    certified(&traced(&world, ControllerKind::Nominal));
}

/// The CBF-on-a-model baseline brakes into the obstacle, and rapier stops it micrometres
/// short of the true surface: the engine pushed, the true shapes never met. The judge names
/// it an engine-only contact with its positive true gap and leaves the run uncertified
/// (inconclusive), not violated. (Old code: a `violated` "touch" at depth 0.)
#[test]
fn speculative_contact_is_engine_only() {
    let world = load("tests/fixtures/judge/heavy_straight.toml");
    let r = traced(&world, ControllerKind::CbfModel);
    let csv = csv_of(&r);
    let (t_real, j_real) = first_real_contact(&world, &csv, 1e-3).expect("it comes close");
    let min_plain = recompute(&world, &csv)
        .into_iter()
        .map(|(_, _, d)| d)
        .fold(f64::INFINITY, f64::min);
    assert!(min_plain > 0.0, "never touched by plain geometry");
    let c = &r.summary.certificate;
    assert_eq!(r.summary.verdict, vcz::Verdict::Inconclusive, "{c:#?}");
    assert!(c.first_violation.is_none());
    let e = c
        .first_engine_contact
        .as_ref()
        .expect("the engine's contact");
    assert_eq!(e.kind, ContactKind::EngineOnly);
    assert_eq!(e.witness, Witness::Engine);
    assert_eq!(e.obstacle, j_real);
    assert!(e.gap > 0.0 && e.gap < 1e-3, "true gap {}", e.gap);
    assert!((e.time - t_real).abs() <= world.dt() + 1e-12);
    assert!(
        c.reasons
            .iter()
            .any(|w| w.contains("engine") && w.contains("apart"))
    );
}

/// A step that starts clear and ends in overlap is dated by the time of impact inside it,
/// not by the late sample: a 0.1 m disc at 10 m/s reaches the still point at t = 0.045,
/// while the samples are at 0.04 (clear by 0.05) and 0.05 (0.05 deep). (Old code: 0.05.)
#[test]
fn clear_to_overlap_step_is_dated_by_time_of_impact() {
    let world = load_with(
        "tests/fixtures/judge/tunnel.toml",
        "velocity = [100.0, 0.0]",
        "velocity = [10.0, 0.0]",
    );
    let r = traced(&world, ControllerKind::Nominal);
    let v = touched(&r);
    assert_eq!((v.kind, v.witness), (ContactKind::Touch, Witness::Sample));
    assert!((v.witness_time - 0.05).abs() < 1e-12);
    assert!((v.depth - 0.05).abs() < 1e-9, "{}", v.depth);
    assert!((v.time - 0.045).abs() < 1e-6, "{}", v.time);
}

/// A waypoint obstacle that darts through the still body and back within one step, with both
/// samples clear by 0.4, is violated by its motion law: the swept bound uses the law's speed
/// over the step, and the time of impact follows the path's corners. At `dt = 1e-4` the
/// samples see it (depth 0.1). (Old code: certified, swept bound 0.4.)
#[test]
fn out_and_back_obstacle_between_samples_is_violated() {
    let world = load("tests/fixtures/judge/out_and_back.toml");
    let r = traced(&world, ControllerKind::Nominal);
    let csv = csv_of(&r);
    assert!(recompute(&world, &csv).iter().all(|(_, _, d)| *d > 0.39));
    let c = &r.summary.certificate;
    assert_eq!(r.summary.verdict, vcz::Verdict::Violated, "{c:#?}");
    assert!(c.min_swept_bound < 0.0);
    let v = c.first_violation.as_ref().expect("time of impact finds it");
    assert_eq!(
        (v.kind, v.witness),
        (ContactKind::Touch, Witness::TimeOfImpact)
    );
    assert!((v.time - 0.0144).abs() < 1e-6, "{}", v.time);

    let fine = load_with(
        "tests/fixtures/judge/out_and_back.toml",
        "dt = 0.01",
        "dt = 1e-4",
    );
    let r = traced(&fine, ControllerKind::Nominal);
    let v = touched(&r);
    assert!(r.summary.certificate.min_clearance < -0.099);
    assert!((v.time - 0.0144).abs() < 1e-4, "{}", v.time);
}

/// The engine follows a kinematic obstacle's corners inside a physics step: a disc that darts
/// onto the resting body and back within one step pushes it. (Old code: the engine moved the
/// obstacle from rest to rest, the body never moved.)
#[test]
fn engine_follows_waypoint_corners_inside_a_step() {
    let world = load("tests/fixtures/judge/out_and_back_rigid.toml");
    let r = traced(&world, ControllerKind::Nominal);
    let csv = csv_of(&r);
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let (ct, cx) = (col(&header, "t"), col(&header, "x1"));
    let moved = lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v[ct].parse::<f64>().unwrap(), v[cx].parse::<f64>().unwrap())
        })
        .find(|(_, x)| x.abs() > 1e-6)
        .map(|(t, _)| t);
    let t = moved.expect("the dart pushed the body");
    assert!(
        (t - 25.0 / 240.0).abs() < 1e-9,
        "pushed in the dart's step, seen at {t}"
    );
    assert_eq!(r.summary.verdict, vcz::Verdict::Violated);
}
