//! Engine, rigid-episode and judge benches (issue: rigid bodies; issue: the judge's cost).
//!
//! - `engine_step/<world>`: one rapier step of a rigid world's plant (forces, friction, wind,
//!   kinematic obstacles, debris contacts), for the two busiest worlds.
//! - `controller_episode_rigid`: the VCZ controller alone (QP + cascade) over the run's samples.
//! - `episode_rigid`: the whole `paper_rigid` run (2400 steps), judge included, no trace.
//! - `judge_episode_rigid`: the judge alone over the same run's 2401 true samples, so its share
//!   of an episode is the ratio of the two medians.
//! - `episode_shapes/<world>`, `judge_episode_shapes/<world>`: the same pair on the worlds whose
//!   obstacles are boxes, polygons, capsules and compounds (`rotating`, `shapes`, `maze`), where
//!   the judge's rounding-safe bound has the most points to measure (issue #24).

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;
use vcz::certify::Judge;
use vcz::control::{Observation, ObstacleBall};
use vcz::sim::{self, RunOptions};
use vcz::world::{Kinematics, World};

fn world(name: &str) -> World {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("worlds")
        .join(name);
    World::load(p).expect("world loads")
}

fn engine_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("engine_step");
    for name in ["corridor", "debris"] {
        let w = world(&format!("{name}.toml"));
        let mut plant = sim::plant(&w, 0).expect("plant");
        // Start from a state with motion and contacts under way.
        for _ in 0..200 {
            plant.step(Vector2::new(3.0, 1.0), 0.0).expect("step");
        }
        group.bench_function(name, |b| {
            b.iter(|| black_box(plant.step(black_box(Vector2::new(3.0, 1.0)), 0.0)))
        });
    }
    group.finish();
}

fn controller_episode_rigid(c: &mut Criterion) {
    let w = world("paper_rigid.toml");
    let samples = samples(&w);
    let mut balls = vec![ObstacleBall::default(); w.obstacles.len()];
    // The controller alone over the run's 2401 measured samples, in order (its QP meets the
    // same active sets as in the run; the engine and the judge are not in the loop).
    c.bench_function("controller_episode_rigid", |b| {
        b.iter(|| {
            let mut ctrl = sim::controller(&w, sim::ControllerKind::Vcz).expect("controller");
            let mut last = 0.0;
            for (t, body, _) in &samples {
                sim::observe_obstacles(&w, *t, &mut balls);
                let obs = Observation {
                    t: *t,
                    position: body.position,
                    velocity: body.velocity,
                    spin: body.spin,
                    obstacles: &balls,
                    rewritten: None,
                    poses: &[],
                    peers: vcz::control::PeerView::NONE,
                };
                last = ctrl.act(&obs).input.x;
            }
            black_box(last)
        })
    });
}

fn episode_rigid(c: &mut Criterion) {
    let w = world("paper_rigid.toml");
    c.bench_function("episode_rigid", |b| b.iter(|| black_box(episode(&w))));
}

/// One whole run, judge included, no trace.
fn episode(w: &World) -> vcz::Verdict {
    sim::run(w, &RunOptions::default())
        .expect("run")
        .summary
        .verdict
}

/// The judge alone over a run's true samples.
fn judge_alone(w: &World, samples: &[(f64, Kinematics, Vec<Kinematics>)]) -> vcz::Verdict {
    let none = vec![false; w.obstacles.len()];
    let mut judge = Judge::new(w).expect("judge");
    for (t, body, obstacles) in samples {
        judge.observe(*t, body, obstacles, &none);
    }
    judge.finish().verdict
}

/// The episode and judge pair on the shape worlds.
fn shape_episodes(c: &mut Criterion) {
    for name in ["rotating", "shapes", "maze"] {
        let w = world(&format!("{name}.toml"));
        let samples = samples(&w);
        c.bench_function(&format!("episode_shapes/{name}"), |b| {
            b.iter(|| black_box(episode(&w)))
        });
        c.bench_function(&format!("judge_episode_shapes/{name}"), |b| {
            b.iter(|| black_box(judge_alone(&w, &samples)))
        });
    }
}

/// The run's true samples, rebuilt from its trace and the motion laws.
fn samples(w: &World) -> Vec<(f64, Kinematics, Vec<Kinematics>)> {
    let r = sim::run(
        w,
        &RunOptions {
            record_trace: true,
            ..RunOptions::default()
        },
    )
    .expect("run");
    let trace = r.trace.expect("trace");
    let header = trace.header();
    let numeric: Vec<&String> = header
        .iter()
        .filter(|h| !matches!(h.as_str(), "qp_status" | "qp_path"))
        .collect();
    let at = |name: &str| {
        numeric
            .iter()
            .position(|h| h.as_str() == name)
            .expect("column")
    };
    let (t, x1, x2, v1, v2, an, sp) = (
        at("t"),
        at("x1"),
        at("x2"),
        at("v1"),
        at("v2"),
        at("angle"),
        at("spin"),
    );
    (0..trace.len())
        .map(|i| {
            let row = trace.row(i);
            let body = Kinematics {
                position: Vector2::new(row[x1], row[x2]),
                angle: row[an],
                velocity: Vector2::new(row[v1], row[v2]),
                spin: row[sp],
            };
            let obstacles = w.obstacles.iter().map(|o| o.kinematics(row[t])).collect();
            (row[t], body, obstacles)
        })
        .collect()
}

fn judge_episode_rigid(c: &mut Criterion) {
    let w = world("paper_rigid.toml");
    let samples = samples(&w);
    c.bench_function("judge_episode_rigid", |b| {
        b.iter(|| black_box(judge_alone(&w, &samples)))
    });
}

criterion_group! {
    name = benches;
    // No criterion plots: the crate's plotters build has no system-font backend.
    config = Criterion::default()
        .without_plots()
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    targets = engine_step, controller_episode_rigid, episode_rigid, judge_episode_rigid,
        shape_episodes
}
criterion_main!(benches);
