//! Many-body benches (issue #15, scale).
//!
//! - `episode_swarm/N`, N = 4, 16, 64, 256, 1024: a whole generated multi-body run (rigid discs in
//!   one rapier world, 240 Hz, 4 s = 960 steps, no trace): every body's VCZ-CBF with the zones
//!   its broad phase keeps as rows (`control::broad`: those within reach of the zone speed
//!   limit), the shared engine, each body's obstacle judge and the pair judge.
//!   Time per step is the median run over 960.
//! - `episode_swarm_threads2/N`, N = 256, 1024: the same runs with the bodies' act stage on two
//!   threads (`vcz run --threads 2`): wall time on the 2-core machine, answers bit-identical.
//! - `pair_judge_swarm/N`: the pair judge alone over the same run's true samples (read back from
//!   its trace), so its share of an episode is the ratio of the two medians.
//!
//! The world (issue #28's certified grid, `tests/support/grid.rs`'s `swap_grid_text`): bodies
//! on a square grid, columns 2 m and rows 3 m apart; in every row, bodies `2k` and `2k + 1`
//! swap places exactly (cruise 1.0 and 0.8 m/s), and the right-hand rule turns their nominals
//! so that they pass instead of deadlocking. Every run is certified, every body reaches its
//! target with no slack (`tests/deadlock.rs`). Until issue #28 the grid had rows 2 m apart
//! and targets 0.6 m off, on which the interior rows jam and take slack.

#[path = "../tests/support/grid.rs"]
mod grid;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;
use vcz::certify::pairs::{BodyGeometry, PairJudge};
use vcz::report::trace::Trace;
use vcz::sim::RunOptions;
use vcz::sim::run_fleet;
use vcz::world::Kinematics;
use vcz::world::bodies::Fleet;

const SIZES: [usize; 5] = [4, 16, 64, 256, 1024];

/// The generated world's text for `n` bodies (a square number of an even side): the certified
/// swap grid of `tests/support/grid.rs`, 4 s, with the right-hand rule.
pub fn fleet_text(n: usize) -> String {
    grid::swap_grid_text(n, 4.0, Some(grid::RIGHT_HAND))
}

/// The generated world; with `VCZ_SWARM_DUMP=<dir>` also written there as `grid<N>.toml`, to
/// be checked and run with the CLI.
fn fleet(n: usize) -> Fleet {
    let text = fleet_text(n);
    if let Some(dir) = std::env::var_os("VCZ_SWARM_DUMP") {
        let path = Path::new(&dir).join(format!("grid{n}.toml"));
        std::fs::write(&path, &text).expect("dump the generated world");
    }
    Fleet::parse(&text, Path::new("grid.toml")).expect("generated world parses")
}

fn episode_swarm(c: &mut Criterion) {
    let mut group = c.benchmark_group("episode_swarm");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    for n in SIZES {
        let f = fleet(n);
        let options = RunOptions::default();
        group.bench_with_input(BenchmarkId::from_parameter(n), &f, |b, f| {
            b.iter(|| black_box(run_fleet(f, &options, None).expect("run")))
        });
    }
    group.finish();
}

/// `episode_swarm` at 256 and 1,024 bodies with the act stage on two threads
/// (`RunOptions::threads`, `vcz run --threads 2`): wall time, the same answer bit for bit.
fn episode_swarm_threads(c: &mut Criterion) {
    let mut group = c.benchmark_group("episode_swarm_threads2");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    for n in [256, 1024] {
        let f = fleet(n);
        let options = RunOptions {
            threads: 2,
            ..RunOptions::default()
        };
        group.bench_with_input(BenchmarkId::from_parameter(n), &f, |b, f| {
            b.iter(|| black_box(run_fleet(f, &options, None).expect("run")))
        });
    }
    group.finish();
}

/// The run's true samples, read back from its in-memory trace (per body, the numeric
/// columns `x1, x2, ..., v1, v2, f1, f2, xi2, angle, spin, ...` of `report::trace`).
fn samples(f: &Fleet) -> Vec<(f64, Vec<Kinematics>)> {
    let mut trace = Trace::new(0, 0, 0);
    run_fleet(f, &RunOptions::default(), Some(&mut trace)).expect("run");
    let n = f.bodies.len();
    (0..trace.len())
        .map(|k| {
            let row = trace.row(k);
            let bodies = (0..n)
                .map(|i| {
                    let at = 1 + 19 * i;
                    Kinematics {
                        position: Vector2::new(row[at], row[at + 1]),
                        angle: row[at + 15],
                        velocity: Vector2::new(row[at + 10], row[at + 11]),
                        spin: row[at + 16],
                    }
                })
                .collect();
            (row[0], bodies)
        })
        .collect()
}

fn pair_judge_swarm(c: &mut Criterion) {
    let mut group = c.benchmark_group("pair_judge_swarm");
    group.sample_size(10);
    for n in SIZES {
        let f = fleet(n);
        let run = samples(&f);
        let geometry: Vec<BodyGeometry> = f
            .bodies
            .iter()
            .map(|w| BodyGeometry {
                shape: w.body_shape(),
                reach: w.body_radius(),
            })
            .collect();
        group.bench_with_input(BenchmarkId::from_parameter(n), &run, |b, run| {
            b.iter(|| {
                let mut judge = PairJudge::new(&geometry).expect("judge");
                for (t, bodies) in run {
                    judge.observe(*t, bodies, &[]);
                }
                black_box(judge.certificate())
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = episode_swarm, episode_swarm_threads, pair_judge_swarm
}
criterion_main!(benches);
