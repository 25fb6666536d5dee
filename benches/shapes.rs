//! `control_step/maze_shape` and `control_step/maze_ball`: one `VczController::act` on
//! `worlds/maze.toml` with each obstacle model, replaying the observations of the shape run in
//! order (a fresh controller at each wrap). Run with `cargo bench --bench shapes`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;
use std::hint::black_box;
use std::path::Path;
use vcz::control::shape::ObstaclePose;
use vcz::control::{Controller, Observation, ObstacleBall};
use vcz::sim::{self, RunOptions};
use vcz::world::{ObstacleModel, World};

/// One sample's observation data.
struct Sample {
    t: f64,
    position: Vector2<f64>,
    balls: Vec<ObstacleBall>,
    poses: Vec<ObstaclePose>,
}

fn control_step(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/maze.toml");
    let world = World::load(&path).expect("maze.toml loads");
    let options = RunOptions {
        record_trace: true,
        ..RunOptions::default()
    };
    let trace = sim::run(&world, &options)
        .expect("run")
        .trace
        .expect("trace");
    let view = sim::ObstacleView::new(&world);
    let n = world.obstacles.len();
    let samples: Vec<Sample> = (0..trace.len())
        .map(|i| {
            let r = trace.row(i);
            let mut balls = vec![ObstacleBall::default(); n];
            let mut poses = vec![ObstaclePose::default(); n];
            view.observe(&world, r[0], &mut balls);
            sim::shapes::observe_poses(&world, r[0], &mut poses);
            Sample {
                t: r[0],
                position: Vector2::new(r[1], r[2]),
                balls,
                poses,
            }
        })
        .collect();
    let mut group = c.benchmark_group("control_step");
    for (name, model) in [
        ("maze_shape", ObstacleModel::Shape),
        ("maze_ball", ObstacleModel::Ball),
    ] {
        let mut w = world.clone();
        w.controller.obstacles = model;
        let build = || sim::vcz_controller(&w).expect("controller");
        let mut ctrl = build();
        let mut i = 0usize;
        group.bench_function(name, |b| {
            b.iter(|| {
                if i == samples.len() {
                    (ctrl, i) = (build(), 0);
                }
                let s = &samples[i];
                i += 1;
                black_box(ctrl.act(&Observation {
                    t: s.t,
                    position: s.position,
                    velocity: Vector2::zeros(),
                    spin: 0.0,
                    obstacles: &s.balls,
                    rewritten: None,
                    poses: &s.poses,
                    peers: vcz::control::PeerView::NONE,
                }))
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = shapes;
    // Plots need fonts this machine may lack; the numbers are what BENCHMARKS.md reads.
    config = Criterion::default().without_plots();
    targets = control_step
}
criterion_main!(shapes);
