//! The scripted judge harness (issue #17): shape constructors, a world around a body and its
//! obstacles, and a loop that feeds scripted samples straight to `Judge::observe` with no
//! engine and no controller, so what is judged is the geometry alone.

use super::oracle::{base_world, v};
use nalgebra::Vector2;
use std::f64::consts::PI;
use vcz::certify::{Certificate, Judge};
use vcz::world::motion::MotionLaw;
use vcz::world::shape::{ShapeSpec, Vertices};
use vcz::world::values::Num;
use vcz::world::{Kinematics, Obstacle, PlantSpec, World};

pub fn circle(r: f64) -> ShapeSpec {
    ShapeSpec::Circle { radius: Num(r) }
}

pub fn cuboid(hx: f64, hy: f64) -> ShapeSpec {
    ShapeSpec::Box {
        half_extents: [Num(hx), Num(hy)],
    }
}

pub fn capsule(half_length: f64, r: f64) -> ShapeSpec {
    ShapeSpec::Capsule {
        half_length: Num(half_length),
        radius: Num(r),
    }
}

pub fn polygon(points: &[(f64, f64)]) -> ShapeSpec {
    ShapeSpec::Polygon {
        vertices: Vertices(points.iter().map(|&(x, y)| v(x, y)).collect()),
    }
}

/// A regular hexagon of circumradius `r` with vertical edges on its left and right (vertices
/// at 30 + 60 k degrees): those edges are at `x = +-r cos 30`, its top and bottom vertices at
/// `y = +-r`. Its centroid is the origin, so a body keeps it as written.
pub fn hexagon(r: f64) -> ShapeSpec {
    let pts: Vec<(f64, f64)> = (0..6)
        .map(|k| {
            let a = PI / 6.0 + k as f64 * PI / 3.0;
            (r * a.cos(), r * a.sin())
        })
        .collect();
    polygon(&pts)
}

pub fn still(x: f64, y: f64) -> MotionLaw {
    MotionLaw::Static { position: v(x, y) }
}

pub fn obstacle(shape: ShapeSpec, motion: MotionLaw, angle: f64, spin: f64) -> Obstacle {
    Obstacle {
        name: None,
        shape,
        motion,
        angle: Num(angle),
        spin: Num(spin),
    }
}

/// A world with this body (`None`: the ODE point body) and these obstacles, ending at
/// `horizon`, with a target that holds any final pose used here (radius 1000 about 0).
pub fn world(body: Option<ShapeSpec>, obstacles: Vec<Obstacle>, horizon: f64) -> World {
    let mut w = base_world(body.is_some());
    if let (PlantSpec::Rigid(r), Some(s)) = (&mut w.plant, body) {
        r.shape = s;
    }
    w.obstacles = obstacles;
    w.horizon = Num(horizon);
    w.target.radius = Num(1e3);
    w
}

pub fn pose(x: f64, y: f64, angle: f64, velocity: (f64, f64), spin: f64) -> Kinematics {
    Kinematics {
        position: Vector2::new(x, y),
        angle,
        velocity: Vector2::new(velocity.0, velocity.1),
        spin,
    }
}

/// A body moving in a straight line at constant velocity: samples at `t = 0` and `t = h`.
pub fn straight(from: (f64, f64), to: (f64, f64), h: f64) -> Vec<(f64, Kinematics)> {
    let vel = ((to.0 - from.0) / h, (to.1 - from.1) / h);
    vec![
        (0.0, pose(from.0, from.1, 0.0, vel, 0.0)),
        (h, pose(to.0, to.1, 0.0, vel, 0.0)),
    ]
}

/// What the judge said, with the per-sample distances and per-step swept bounds it kept.
pub struct Run {
    pub cert: Certificate,
    /// Signed distance to each obstacle at each sample.
    pub distances: Vec<Vec<f64>>,
    /// Swept bound of each step (from the second sample on), per obstacle.
    pub swept: Vec<Vec<f64>>,
}

/// Feeds the body's samples to the judge, the obstacles on their laws; with `twist = false`
/// the obstacles' sampled velocity and spin are reported as zero (the poses stay on the law),
/// so only the law's own speed terms can bound them.
pub fn judge_with(world: &World, samples: &[(f64, Kinematics)], twist: bool) -> Run {
    let mut judge = Judge::new(world).expect("judge");
    let engine = vec![false; world.obstacles.len()];
    let (mut distances, mut swept) = (Vec::new(), Vec::new());
    for (k, (t, body)) in samples.iter().enumerate() {
        let obs: Vec<Kinematics> = world
            .obstacles
            .iter()
            .map(|o| {
                let mut k = o.kinematics(*t);
                if !twist {
                    k.velocity = Vector2::zeros();
                    k.spin = 0.0;
                }
                k
            })
            .collect();
        judge.observe(*t, body, &obs, &engine);
        distances.push(judge.distances().to_vec());
        if k > 0 {
            swept.push(judge.swept_bounds().to_vec());
        }
    }
    Run {
        cert: judge.finish(),
        distances,
        swept,
    }
}

pub fn judge(world: &World, samples: &[(f64, Kinematics)]) -> Run {
    judge_with(world, samples, true)
}

pub fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got:.15e}, want {want:.15e} (tolerance {tol:.1e})"
    );
}
