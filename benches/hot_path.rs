//! Criterion benches of the hot path: `cargo bench --bench hot_path`.
//!
//! One function per bench, all in one group at the bottom; add a bench by writing a function
//! and listing it there. Names are part of BENCHMARKS.md.

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix2, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;
use vcz::control::barrier::{self, ReachSchedule};
use vcz::control::qp::{CbfQp, Constraint, QpConfig, QpSolver};
use vcz::control::vcz::VczController;
use vcz::control::{Controller, Observation, ObstacleBall};
use vcz::report::trace::Trace;
use vcz::sim::{self, RunOptions};
use vcz::world::World;

/// One QP's data, shaped like the loop's: avoid rows from barriers around random obstacles,
/// the reach row toward a target, and a saturated nominal velocity.
struct QpData {
    avoid: Vec<Constraint>,
    reach: Constraint,
    nominal: Vector2<f64>,
}

fn qp_data(rng: &mut ChaCha8Rng, obstacles: usize) -> QpData {
    let c = Vector2::new(rng.random_range(0.0..8.0), rng.random_range(0.0..8.0));
    let avoid = (0..obstacles)
        .map(|_| {
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            let b = c + Vector2::new(a.cos(), a.sin()) * rng.random_range(1.5..6.0);
            let v = Vector2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            Constraint::cbf(
                &barrier::avoid(c, b, v, rng.random_range(0.2..1.0), 0.5),
                2.0,
            )
        })
        .collect();
    let target = Vector2::new(10.0, 10.0);
    let schedule = ReachSchedule {
        start: 15.0,
        end: 0.5,
        horizon: 10.0,
    };
    let t = rng.random_range(0.0..10.0);
    let reach = Constraint::cbf(&barrier::reach(c, t, target, &schedule), 8.0);
    let u = target - c;
    let nominal = if u.norm() > 2.0 {
        u * (2.0 / u.norm())
    } else {
        u
    };
    QpData {
        avoid,
        reach,
        nominal,
    }
}

/// Whether `u_nom` itself violates a row, so that the QP has real work to do (the solver may
/// return the unconstrained minimum without an interior-point solve when it is feasible).
fn needs_solve(d: &QpData) -> bool {
    d.avoid
        .iter()
        .chain(std::iter::once(&d.reach))
        .any(|c| c.coef.dot(&d.nominal) + c.offset < 0.0)
}

/// `cbf_qp/N` (auto path: exact first, clarabel behind it) and `cbf_qp_clarabel/N` (clarabel
/// alone): one solve on a reused solver; each iteration gets a different problem (drawn from a
/// pool so that drawing is not timed), and every problem in the pool has its nominal velocity
/// outside the feasible set, so each is a real solve. Past 14 obstacles the auto path screens
/// (exact path on a working set, every dropped row checked), so 64 and 256 measure that.
fn cbf_qp(c: &mut Criterion) {
    for (group_name, solver) in [
        ("cbf_qp", QpSolver::Auto),
        ("cbf_qp_clarabel", QpSolver::Clarabel),
    ] {
        let mut group = c.benchmark_group(group_name);
        for n in [2usize, 10, 64, 256] {
            let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
            let pool: Vec<QpData> = std::iter::repeat_with(|| qp_data(&mut rng, n))
                .filter(needs_solve)
                .take(if n > 10 { 128 } else { 1024 })
                .collect();
            let config = QpConfig {
                cost: Matrix2::identity(),
                slack_penalty: 1e4,
                speed_limit: None,
                solver,
            };
            let mut qp = CbfQp::new(n, config).expect("solver builds");
            let mut i = 0usize;
            group.bench_function(n.to_string(), |b| {
                b.iter(|| {
                    let d = &pool[i % pool.len()];
                    i += 1;
                    black_box(qp.solve(&d.avoid, &d.reach, d.nominal, Vector2::zeros()))
                })
            });
            if n > 14 && solver == QpSolver::Auto {
                eprintln!("{group_name}/{n}: {:?}", qp.screen_stats());
            }
        }
        group.finish();
    }
}

fn world(name: &str) -> World {
    World::load(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("worlds")
            .join(name),
    )
    .expect("world loads")
}

/// The paths a run-level bench is measured on, with the suffix of its clarabel-only name.
const PATHS: [(&str, QpSolver); 2] = [("", QpSolver::Auto), ("_clarabel", QpSolver::Clarabel)];

/// `episode_paper` (auto) and `episode_paper_clarabel`: the whole paper run as written
/// (dt = 1 ms, 10 000 steps), without a trace.
fn episode_paper(c: &mut Criterion) {
    let world = world("paper.toml");
    assert_eq!(
        world.steps(),
        10_000,
        "the bench is defined at 10 000 steps"
    );
    episodes(c, "episode_paper", &world);
}

/// `episode_rigid` (auto) and `episode_rigid_clarabel`: the whole `paper_rigid` run (2400
/// rapier steps), judge included, without a trace.
fn episode_rigid(c: &mut Criterion) {
    episodes(c, "episode_rigid", &world("paper_rigid.toml"));
}

fn episodes(c: &mut Criterion, name: &str, world: &World) {
    for (suffix, qp_solver) in PATHS {
        let options = RunOptions {
            record_trace: false,
            qp_solver,
            ..RunOptions::default()
        };
        tuned(
            c,
            |c| c.sample_size(10).measurement_time(Duration::from_secs(5)),
            |c| {
                c.bench_function(&format!("{name}{suffix}"), |b| {
                    b.iter(|| black_box(sim::run(world, &options).expect("run")))
                });
            },
        );
    }
}

/// A run's trace, to replay its observations.
fn recorded(world: &World) -> Trace {
    let options = RunOptions {
        record_trace: true,
        ..RunOptions::default()
    };
    sim::run(world, &options)
        .expect("run")
        .trace
        .expect("trace")
}

/// Each row's time, position and `world`'s balls then, as its view gives them.
type Samples = Vec<(f64, Vector2<f64>, Vec<ObstacleBall>)>;

fn samples(world: &World, trace: &Trace) -> Samples {
    let view = sim::ObstacleView::new(world);
    (0..trace.len())
        .map(|i| {
            let r = trace.row(i);
            let mut balls = vec![ObstacleBall::default(); world.obstacles.len()];
            view.observe(world, r[0], &mut balls);
            (r[0], Vector2::new(r[1], r[2]), balls)
        })
        .collect()
}

/// Bench `name`: one `act` a sample over `samples` in order, so that the controller's state
/// follows the run's (a fresh controller from `build` at each wrap); every observation but a
/// wrap's first says `rewritten` changed.
fn replay(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    samples: &Samples,
    build: impl Fn() -> VczController,
    rewritten: Option<&[usize]>,
) {
    let (mut ctrl, mut i) = (build(), 0usize);
    group.bench_function(name, |b| {
        b.iter(|| {
            if i == samples.len() {
                (ctrl, i) = (build(), 0);
            }
            let (t, position, balls) = &samples[i];
            let obs = Observation {
                t: *t,
                position: *position,
                velocity: Vector2::zeros(),
                spin: 0.0,
                obstacles: balls,
                rewritten: rewritten.filter(|_| i > 0),
                poses: &[],
                peers: vcz::control::PeerView::NONE,
            };
            i += 1;
            black_box(ctrl.act(&obs))
        })
    });
}

/// `control_step/many` (auto) and `control_step_clarabel/many`: one `VczController::act` on
/// `worlds/debris_field.toml` (150 obstacles), replaying the observations of its own run.
fn control_step(c: &mut Criterion) {
    let world = world("debris_field.toml");
    let samples = samples(&world, &recorded(&world));
    for (suffix, solver) in PATHS {
        let mut group = c.benchmark_group(format!("control_step{suffix}"));
        let build = || sim::vcz_controller_with(&world, None, solver).expect("controller");
        replay(&mut group, "many", &samples, build, None);
        group.finish();
    }
}

/// `control_step_far/{paper,far256_visiting,far256_told}`: one `VczController::act` on
/// `worlds/paper_rigid.toml` replaying its own run's observations, alone and with 256 static
/// discs 40 m and more away (issue #28): visiting every obstacle at every sample, and told
/// which balls changed (`Observation::rewritten`, the paper's moving disc) as a run tells it.
fn control_step_far(c: &mut Criterion) {
    let paper = world("paper_rigid.toml");
    let trace = recorded(&paper);
    // The discs written into the file before its target, as BENCHMARKS.md's script does.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/paper_rigid.toml");
    let base = std::fs::read_to_string(&path).expect("paper_rigid.toml");
    let disc = |k: usize| {
        let (x, y) = (-40.0 + 3.0 * (k % 16) as f64, -40.0 - 3.0 * (k / 16) as f64);
        format!(
            "[[obstacles]]\nshape = {{ type = \"circle\", radius = 0.2 }}\n\
             motion = {{ type = \"static\", position = [{x:?}, {y:?}] }}\n\n"
        )
    };
    let discs = (0..256).map(disc).collect::<String>();
    let far = World::parse(
        &base.replace("[target]", &format!("{discs}[target]")),
        &path,
    )
    .expect("the far discs parse");
    assert_eq!(far.obstacles.len(), paper.obstacles.len() + 256);
    let mut group = c.benchmark_group("control_step_far");
    let moving = [1usize];
    for (name, w, told) in [
        ("paper", &paper, true),
        ("far256_visiting", &far, false),
        ("far256_told", &far, true),
    ] {
        let build = || sim::vcz_controller(w).expect("controller");
        let told = told.then_some(&moving[..]);
        replay(&mut group, name, &samples(w, &trace), build, told);
    }
    group.finish();
}

/// `stress_throughput/{auto,clarabel}/jobs{1,2}`: a fixed 100-episode campaign of
/// `worlds/gusts.toml` (seed 1), each episode drawn, applied and run exactly as `vcz stress`
/// does (`stress::sample`), on a pool of 1 or 2 threads. Episodes per second = 100 / time.
fn stress_throughput(c: &mut Criterion) {
    use rayon::prelude::*;
    use vcz::stress::sample;
    let world = world("gusts.toml");
    let spec = world
        .stress
        .clone()
        .expect("gusts.toml has a [stress] table");
    let params = spec.parameters(&world);
    let mut group = c.benchmark_group("stress_throughput");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for (path, qp_solver) in [("auto", QpSolver::Auto), ("clarabel", QpSolver::Clarabel)] {
        for jobs in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(jobs)
                .build()
                .expect("a pool");
            let episode = |i: u64| {
                let (run, units) = sample::draw(&params, 1, i);
                let values = sample::values(&spec, &params, &units);
                let (w, imperfections) = sample::apply(&world, &params, &values);
                let options = RunOptions {
                    seed: Some(run),
                    imperfections,
                    qp_solver,
                    ..RunOptions::default()
                };
                sim::run(&w, &options).map(|r| r.summary.min_clearance).ok()
            };
            group.bench_function(format!("{path}/jobs{jobs}"), |b| {
                b.iter(|| {
                    pool.install(|| black_box((0..100u64).into_par_iter().map(episode).count()))
                })
            });
        }
    }
    group.finish();
}

/// The settings every bench gets unless it says otherwise. No plots: criterion's plotters
/// backend panics on a machine without system fonts (FontUnavailable).
fn defaults(c: Criterion) -> Criterion {
    c.without_plots()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .sample_size(100)
}

/// Runs `f` with `c` changed by `tune` (e.g. fewer samples for a slow bench), then restores
/// [`defaults`]. Criterion keeps one configuration per `Criterion`, and a bench without a group
/// (a name without a `/`) can only take it from there.
fn tuned(
    c: &mut Criterion,
    tune: impl FnOnce(Criterion) -> Criterion,
    f: impl FnOnce(&mut Criterion),
) {
    let mut t = tune(std::mem::take(c));
    f(&mut t);
    *c = defaults(t);
}

fn config() -> Criterion {
    defaults(Criterion::default())
}

criterion_group! {
    name = hot_path;
    config = config();
    targets = cbf_qp, control_step, control_step_far, episode_paper, episode_rigid, stress_throughput
}
criterion_main!(hot_path);
