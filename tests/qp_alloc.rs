//! No allocation per control step: the whole VCZ step on the 150-obstacle world (screened
//! working set, dropped-row check), counted by a global allocator after one warm-up pass; and
//! on an infeasible screened problem (proved in the input plane, without clarabel); and on clarabel's retry of a stalled solve, nothing beyond its one allocation per
//! solve (see the last test). And a fleet's heap is linear in its bodies: the peak live bytes of
//! a many-body run at 2N bodies stay within 2.2 times those at N (issue #25: every body's QP
//! once held N - 1 peer rows).

use nalgebra::Vector2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use vcz::control::{Controller, Observation, ObstacleBall};
use vcz::sim;
use vcz::world::World;

#[path = "support/grid.rs"]
mod grid;

struct Counting;

thread_local! {
    /// Allocations made by this thread: the test harness's own threads (printing a finished
    /// test's line, say) allocate while a test counts, and must not be counted.
    static MINE: Cell<usize> = const { Cell::new(0) };
    /// This thread's live heap bytes and their peak (frees of another thread's blocks are not
    /// seen, so `live` may run high; it never wraps).
    static LIVE: Cell<(usize, usize)> = const { Cell::new((0, 0)) };
}

/// Resets this thread's peak to its live bytes, and returns the live bytes.
fn reset_peak() -> usize {
    LIVE.with(|c| {
        let (live, _) = c.get();
        c.set((live, live));
        live
    })
}

/// This thread's peak live bytes since [`reset_peak`].
fn peak() -> usize {
    LIVE.with(|c| c.get().1)
}

/// This thread's allocations so far.
fn allocs() -> usize {
    MINE.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // `try_with`: a thread being torn down has no counter, and is not a test's.
        let _ = MINE.try_with(|c| c.set(c.get() + 1));
        let _ = LIVE.try_with(|c| {
            let (live, top) = c.get();
            let live = live.saturating_add(layout.size());
            c.set((live, top.max(live)));
        });
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        let _ = LIVE.try_with(|c| {
            let (live, top) = c.get();
            c.set((live.saturating_sub(layout.size()), top));
        });
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn the_screened_control_step_does_not_allocate() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/debris_field.toml");
    let world = World::load(&path).expect("world loads");
    let options = sim::RunOptions {
        record_trace: true,
        ..sim::RunOptions::default()
    };
    let trace = sim::run(&world, &options)
        .expect("run")
        .trace
        .expect("trace");
    let view = sim::ObstacleView::new(&world);
    let mut balls = vec![ObstacleBall::default(); world.obstacles.len()];
    let mut ctrl = sim::vcz_controller(&world).expect("controller");
    let mut counted = 0;
    for i in 0..trace.len() {
        let r = trace.row(i);
        view.observe(&world, r[0], &mut balls);
        let obs = Observation {
            t: r[0],
            position: Vector2::new(r[1], r[2]),
            velocity: Vector2::zeros(),
            spin: 0.0,
            obstacles: &balls,
            rewritten: None,
            poses: &[],
            peers: vcz::control::PeerView::NONE,
        };
        let before = allocs();
        std::hint::black_box(ctrl.act(&obs));
        if i > 0 {
            counted += allocs() - before;
        }
    }
    let s = ctrl.qp().screen_stats();
    assert!(s.samples > 1000, "the screened path must run: {s:?}");
    assert_eq!(
        counted,
        0,
        "allocations in {} control steps",
        trace.len() - 1
    );
}

#[test]
fn a_screened_infeasible_problem_is_proved_in_the_plane_without_allocating() {
    use vcz::control::QpStatus;
    use vcz::control::qp::{CbfQp, Constraint, QpConfig, QpSolver};
    // u_x >= 5 and u_x <= -5 among 62 rows that hold with a wide margin.
    let row = |x: f64, y: f64, offset: f64| Constraint {
        coef: Vector2::new(x, y),
        offset,
    };
    let mut avoid = vec![row(1.0, 0.3, 100.0); 64];
    avoid[17] = row(1.0, 0.0, -5.0);
    avoid[40] = row(-1.0, 0.0, -5.0);
    let config = QpConfig {
        cost: nalgebra::Matrix2::identity(),
        slack_penalty: 1e4,
        speed_limit: None,
        solver: QpSolver::Auto,
    };
    let mut qp = CbfQp::new(64, config).expect("solver");
    let reach = Constraint::vacuous();
    let solve = |qp: &mut CbfQp| qp.solve(&avoid, &reach, Vector2::zeros(), Vector2::zeros());
    assert_eq!(solve(&mut qp).status, QpStatus::Infeasible);
    let before = allocs();
    let again = solve(&mut qp);
    let counted = allocs() - before;
    assert_eq!(again.status, QpStatus::Infeasible);
    assert_eq!(
        qp.screen_stats().plane_infeasible,
        2,
        "{:?}",
        qp.screen_stats()
    );
    // clarabel alone on the same problem allocates on its infeasible exit (2 per solve: its
    // timers, see below, and one more): the plane test asks no clarabel, so nothing.
    let mut whole = CbfQp::new(
        64,
        QpConfig {
            solver: QpSolver::Clarabel,
            ..config
        },
    )
    .expect("solver");
    solve(&mut whole);
    let mark = allocs();
    assert_eq!(solve(&mut whole).status, QpStatus::Infeasible);
    let reference = allocs() - mark;
    assert_eq!(counted, 0, "screened {counted}, clarabel alone {reference}");
    assert!(reference > 0, "clarabel alone allocated {reference}");
    // The counter itself sees an allocation (or the test above proves nothing).
    let v = std::hint::black_box(vec![1u8; 10]);
    assert!(allocs() > before + counted, "{v:?}");
}

/// Problems shaped like `benches/hot_path.rs`'s pools (avoid rows around random discs, a
/// reach row, a saturated `u_nom`) among which the unequilibrated reused clarabel stalls on
/// a few hundred in 15 000: the rescue path then runs.
fn bench_like(rng: &mut rand_chacha::ChaCha8Rng, obstacles: usize) -> QpData {
    use rand::Rng;
    use vcz::control::barrier::{self, ReachSchedule};
    use vcz::control::qp::Constraint;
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
    let nominal = u * (2.0 / u.norm()).min(1.0);
    QpData {
        avoid,
        reach,
        nominal,
    }
}

struct QpData {
    avoid: Vec<vcz::control::qp::Constraint>,
    reach: vcz::control::qp::Constraint,
    nominal: Vector2<f64>,
}

/// clarabel 0.11 allocates once in every solve, whatever the path: `DefaultInfo::reset` calls
/// `Timers::reset_timer("solve")`, which clears that timer's map of subtimers and so drops the
/// nested "IP iteration" timer's own map; the next solve allocates it again. There is no
/// setting that turns the timers off. So the retry is judged against that: a retried sample
/// (the stalled solve and its retry) must allocate what two plain solves do, and nothing more
/// (a fresh solver per retry, as before, allocates dozens of times). The first solves of each
/// solver, the retry solver's included (its first retry), fill the timers' maps: warm-up.
#[test]
fn clarabels_stalled_solve_retries_with_nothing_of_its_own_allocated() {
    use rand::SeedableRng;
    use vcz::control::qp::{CbfQp, QpConfig, QpSolver};
    use vcz::control::{QpPath, QpStatus};
    let config = QpConfig {
        cost: nalgebra::Matrix2::identity(),
        slack_penalty: 1e4,
        speed_limit: None,
        solver: QpSolver::Clarabel,
    };
    let (mut retried, mut plain) = (Vec::new(), Vec::new());
    for n in [5usize, 10] {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1000 + n as u64);
        let mut qp = CbfQp::new(n, config).expect("solver");
        for i in 0..3000 {
            let d = bench_like(&mut rng, n);
            let (rescues, iterations) = (qp.rescue_count(), qp.iterations());
            let before = allocs();
            let s = qp.solve(&d.avoid, &d.reach, d.nominal, Vector2::zeros());
            let allocs = allocs() - before;
            // Each clarabel solve takes 1 to `max_iter` = 100 iterations (none when the nominal
            // input meets every row); a retried sample counts both solves', so at least 2.
            let spent = qp.iterations().wrapping_sub(iterations);
            let retried_now = qp.rescue_count() > rescues;
            let most = if retried_now { 200 } else { 100 };
            let least = match (retried_now, s.path) {
                (true, _) => 2,
                (false, QpPath::Clarabel) => 1,
                (false, _) => 0,
            };
            assert!(
                (least..=most).contains(&spent),
                "sample {i}: {spent} iterations (retried: {retried_now})"
            );
            if retried_now {
                if rescues > 0 {
                    retried.push(allocs);
                }
            } else if i >= 100 && s.status == QpStatus::Solved && s.path == QpPath::Clarabel {
                plain.push(allocs);
            }
        }
    }
    assert!(
        retried.len() > 50,
        "the retry must run: {} retries",
        retried.len()
    );
    let histogram = |v: &[usize]| {
        let mut h = std::collections::BTreeMap::new();
        v.iter().for_each(|&a| *h.entry(a).or_insert(0) += 1);
        h
    };
    let per_solve = plain[plain.len() / 2];
    assert!(
        plain.iter().all(|&a| a == per_solve) && per_solve <= 1,
        "plain clarabel solves, allocations: count {:?}",
        histogram(&plain)
    );
    assert!(
        retried.iter().all(|&a| a == 2 * per_solve),
        "retried samples allocate beyond clarabel's {per_solve} per solve: {:?}",
        histogram(&retried)
    );
}

/// Peak heap bytes of a run of `n` discs on the generated grid (10 a row) over a few steps,
/// driven by `kind`.
fn fleet_peak(n: usize, kind: sim::ControllerKind) -> usize {
    let text = grid::grid_text(n, 6);
    let fleet = vcz::world::bodies::Fleet::parse(&text, Path::new("grid.toml")).expect("parses");
    let options = sim::RunOptions {
        controller: kind,
        ..sim::RunOptions::default()
    };
    let base = reset_peak();
    let summary = sim::run_fleet(&fleet, &options, None).expect("runs");
    std::hint::black_box(summary);
    peak() - base
}

/// The controllers' heap: a VCZ run's peak less that of the same run under the nominal
/// baseline (no QP; the plant, the judges and the loop alike). Every VCZ body once sized its
/// QP for N - 1 peer rows (4x from N to 2N); now for the near peers.
fn controllers_peak(n: usize) -> usize {
    let (vcz, plain) = (
        fleet_peak(n, sim::ControllerKind::Vcz),
        fleet_peak(n, sim::ControllerKind::Nominal),
    );
    vcz.saturating_sub(plain)
}

#[test]
fn a_fleets_controllers_take_heap_linear_in_the_bodies() {
    // Warm-up: the first run builds what every run shares (thread-locals, caches).
    fleet_peak(20, sim::ControllerKind::Vcz);
    let (one, two) = (controllers_peak(150), controllers_peak(300));
    let ratio = two as f64 / one as f64;
    assert!(
        ratio <= 2.2,
        "controllers' peak heap {one} B at 150 bodies, {two} B at 300: {ratio:.2}x"
    );
    assert!(one > 1_000_000, "the counter sees the controllers: {one} B");
}
