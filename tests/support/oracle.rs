//! Random shapes and motion laws for the judge's oracle test.

use nalgebra::Vector2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use vcz::world::World;
use vcz::world::motion::{MotionLaw, Waypoint};
use vcz::world::shape::{ShapeSpec, Vertices};
use vcz::world::values::{Num, Vec2};

const POINT_WORLD: &str = r#"
name = "scripted"
horizon = 1.0
[plant]
kind = "ode"
x0 = [0.0, 0.0]
f = [0, 0]
g = [[1, 0], [0, 1]]
[target]
center = [0.0, 0.0]
radius = 1.0
[controller]
zone_radius = 0.2
gain = 1.0
"#;

const RIGID_WORLD: &str = r#"
name = "scripted"
horizon = 1.0
[plant]
kind = "rigid"
start = [0.0, 0.0]
shape = { type = "circle", radius = 0.2 }
mass = 1.0
rotation = "free"
actuator = { gain = [[1.0, 0.0], [0.0, 1.0]] }
[target]
center = [0.0, 0.0]
radius = 1.0
[controller]
zone_radius = 0.3
[controller.cascade]
k1 = 1.0
k2 = 1.0
rho0 = 1.0
rho_inf = 0.5
decay = 1.0
angular = { gain = 1.0, rate_limit = 5.0 }
"#;

/// The base world of the scripted-judge tests (`tests/judge_oracle.rs`, `tests/judge_terms.rs`):
/// the ODE point body or a free rigid disc, a unit target about the origin, `t_f = 1`. Each
/// test sets its own body shape, obstacles and horizon.
pub fn base_world(rigid: bool) -> World {
    let text = if rigid { RIGID_WORLD } else { POINT_WORLD };
    World::parse(text, std::path::Path::new("scripted.toml")).expect("base world")
}

pub fn v<const Q: usize>(x: f64, y: f64) -> Vec2<Q> {
    [Num(x), Num(y)]
}

pub fn shape(rng: &mut ChaCha8Rng, scale: f64) -> ShapeSpec {
    let p = |rng: &mut ChaCha8Rng| Num(scale * rng.random_range(0.05..0.6));
    match rng.random_range(0..4) {
        0 => ShapeSpec::Circle { radius: p(rng) },
        1 => ShapeSpec::Box {
            half_extents: [p(rng), p(rng)],
        },
        2 => ShapeSpec::Capsule {
            half_length: p(rng),
            radius: p(rng),
        },
        _ => {
            // Points on an ellipse at increasing angles are in convex position; an offset
            // puts the reference point off the centroid.
            let n = rng.random_range(3..7);
            let (a, b) = (p(rng).0, p(rng).0);
            let off = (rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2));
            let step = 2.0 * PI / n as f64;
            let th0 = rng.random_range(0.0..PI);
            let vertices = (0..n)
                .map(|i| {
                    let th = th0 + step * (i as f64 + rng.random_range(-0.3..0.3));
                    v(off.0 * scale + a * th.cos(), off.1 * scale + b * th.sin())
                })
                .collect();
            ShapeSpec::Polygon {
                vertices: Vertices(vertices),
            }
        }
    }
}

pub fn point(rng: &mut ChaCha8Rng, r: f64) -> Vector2<f64> {
    Vector2::new(rng.random_range(-r..r), rng.random_range(-r..r))
}

pub fn vec2<const Q: usize>(p: Vector2<f64>) -> Vec2<Q> {
    v(p.x, p.y)
}

/// A random motion law over `n` steps of `dt`; waypoint paths often go out and back inside
/// one step.
pub fn law(rng: &mut ChaCha8Rng, dt: f64, n: usize) -> MotionLaw {
    let near = |rng: &mut ChaCha8Rng| vec2(point(rng, 1.0));
    match rng.random_range(0..5) {
        0 => MotionLaw::Static {
            position: near(rng),
        },
        1 => MotionLaw::Linear {
            start: near(rng),
            velocity: vec2(point(rng, 4.0)),
        },
        2 => MotionLaw::Circular {
            center: near(rng),
            radius: Num(rng.random_range(0.1..1.5)),
            angular_speed: Num(rng.random_range(-15.0..15.0)),
            phase: Num(rng.random_range(0.0..2.0 * PI)),
        },
        _ => {
            let k = rng.random_range(0..n) as f64;
            let mut ts: Vec<f64> = (0..3).map(|_| rng.random_range(0.0..1.0)).collect();
            ts.sort_by(f64::total_cmp);
            let rest = point(rng, 1.0);
            let apex = rest + point(rng, 1.5);
            let mut points = vec![
                Waypoint {
                    t: Num((k + ts[0]) * dt),
                    position: vec2(rest),
                },
                Waypoint {
                    t: Num((k + ts[1]) * dt + 1e-12),
                    position: vec2(apex),
                },
                Waypoint {
                    t: Num((k + ts[2]) * dt + 2e-12),
                    position: vec2(rest),
                },
            ];
            if rng.random_bool(0.5) {
                points.push(Waypoint {
                    t: Num((k + 1.0 + ts[2]) * dt + 3e-12),
                    position: vec2(rest + point(rng, 0.3)),
                });
            }
            MotionLaw::Waypoints { points }
        }
    }
}

/// The same law moved by `d`.
pub fn shifted(law: &MotionLaw, d: Vector2<f64>) -> MotionLaw {
    let m = |p: &Vec2| v::<{ vcz::world::range::COORDINATE }>(p[0].0 + d.x, p[1].0 + d.y);
    match law {
        MotionLaw::Static { position } => MotionLaw::Static {
            position: m(position),
        },
        MotionLaw::Linear { start, velocity } => MotionLaw::Linear {
            start: m(start),
            velocity: *velocity,
        },
        MotionLaw::Circular {
            center,
            radius,
            angular_speed,
            phase,
        } => MotionLaw::Circular {
            center: m(center),
            radius: *radius,
            angular_speed: *angular_speed,
            phase: *phase,
        },
        MotionLaw::Waypoints { points } => MotionLaw::Waypoints {
            points: points
                .iter()
                .map(|w| Waypoint {
                    t: w.t,
                    position: m(&w.position),
                })
                .collect(),
        },
    }
}
