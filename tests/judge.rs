//! The judge against runs that really collide (negative controls), against an independent
//! recomputation of its clearances, and against injected faults.

use nalgebra::{Rotation2, Vector2};
use std::path::{Path, PathBuf};
use vcz::certify::Witness;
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
        let csv = result.trace.as_ref().unwrap().to_csv();
        let (t, j, d) = recompute(&world, &csv)
            .into_iter()
            .min_by(|a, b| a.2.total_cmp(&b.2))
            .unwrap();
        let s = &result.summary;
        assert_eq!(s.verdict, "certified", "{rel}");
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

/// Both baselines really hit the obstacle in this world; the judge must say so, name it, and
/// date it within one step of the contact found from the trace by plain geometry.
#[test]
fn baselines_that_collide_are_caught() {
    let world = load("tests/fixtures/judge/heavy_straight.toml");
    let dt = world.dt();
    for kind in [ControllerKind::Nominal, ControllerKind::CbfModel] {
        let r = traced(&world, kind);
        let csv = r.trace.as_ref().unwrap().to_csv();
        // Rapier stops a body a hair short of the surface (it leaves a gap of up to about
        // 1e-4 after an impact), so "real contact" is a plain distance under 1e-3.
        let (t_real, j_real) =
            first_real_contact(&world, &csv, 1e-3).expect("the baseline really hits");
        let s = &r.summary;
        assert_eq!(s.verdict, "violated", "{}", kind.name());
        let v = s.certificate.first_violation.as_ref().expect("a witness");
        assert_eq!(v.obstacle, j_real, "{}", kind.name());
        assert!(
            (v.time - t_real).abs() <= dt + 1e-12,
            "{}: judge {} vs real {t_real}",
            kind.name(),
            v.time
        );
    }
}

/// The same world under VCZ-CBF never comes near the obstacle: the twin that must stay clear.
#[test]
fn vcz_twin_of_the_collision_world_keeps_clear() {
    let world = load("worlds/paper_rigid.toml");
    let vcz = traced(&world, ControllerKind::Vcz).summary;
    let nominal = traced(&world, ControllerKind::Nominal).summary;
    assert_eq!(vcz.verdict, "certified");
    assert!(vcz.certificate.first_violation.is_none());
    assert_eq!(nominal.verdict, "violated");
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
    fn body(&self) -> Kinematics {
        let mut b = self.inner.body();
        if (self.from_step..self.from_step + self.steps).contains(&self.k) {
            b.position = self.onto;
        }
        b
    }
    fn obstacles(&self, out: &mut [Kinematics]) {
        self.inner.obstacles(out)
    }
    fn step(&mut self, input: Vector2<f64>, torque: f64) -> Result<Applied, PlantError> {
        self.k += 1;
        self.inner.step(input, torque)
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
    let v = r
        .summary
        .certificate
        .first_violation
        .as_ref()
        .expect("overlap caught");
    assert_eq!(r.summary.verdict, "violated");
    assert_eq!(v.obstacle, 1);
    assert_eq!(v.witness, Witness::Sample);
    assert!((v.time - 500.0 * world.dt()).abs() < 1e-9);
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
    let trace = r.trace.as_ref().unwrap().to_csv();
    // Every sample is clear: the hit happens only between samples.
    assert!(recompute(&world, &trace).iter().all(|(_, _, d)| *d > 0.3));
    let c = &r.summary.certificate;
    assert_ne!(r.summary.verdict, "certified");
    assert!(c.min_swept_bound < 0.0);
    // Parry's time of impact pins it: the disc reaches the point at t = 0.0045 s.
    let v = c
        .first_violation
        .as_ref()
        .expect("time of impact finds the hit");
    assert_eq!(v.witness, Witness::TimeOfImpact);
    assert!((v.time - 0.0045).abs() < 1e-4, "{}", v.time);
}

/// The clean twin of the tunnel: the same bullet a metre off the body's line is certified.
#[test]
fn slow_miss_twin_of_the_tunnel_is_certified() {
    let text = std::fs::read_to_string(path("tests/fixtures/judge/tunnel.toml")).unwrap();
    let text = text.replace("start = [-0.55, 0.0]", "start = [-0.55, 1.0]");
    let world = World::parse(&text, Path::new("tunnel_miss.toml")).unwrap();
    let r = traced(&world, ControllerKind::Nominal);
    assert_eq!(r.summary.verdict, "certified", "{:?}", r.summary.notes);
}
