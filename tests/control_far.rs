//! The controller's broad phase over still obstacles (`src/control/far.rs`, issue #28): a row
//! left out of the CBF-QP never changes an answer, a far disc comes back before it can bind,
//! an answer faster than the left-out rows allow is solved again on every row, and the budget
//! of every row left out stays above the floor the answers are checked against.

use nalgebra::Vector2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vcz::control::barrier;
use vcz::control::far::FarRows;
use vcz::control::qp::Constraint;
use vcz::control::vcz::VczController;
use vcz::control::{Action, Controller, Observation, ObstacleBall};
use vcz::sim::{self, RunOptions};
use vcz::world::World;
use vcz::{Summary, Verdict};

use crate::support::cli::root;
use crate::support::script::{circle, obstacle, still};

fn load(path: &str) -> World {
    World::load(root().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Acts with the broad phase, and checks every answer against a twin that builds every row,
/// fed the same observation.
struct Twin {
    far: VczController,
    /// The same broad phase, never told which balls changed (it visits every obstacle).
    visiting: VczController,
    full: VczController,
    /// Samples where `visiting` left out other rows or answered other bits than `far`.
    unlike_visiting: usize,
    /// The largest `|u_far - u_full| / (1 + |u_full|)` over the samples.
    worst: f64,
    /// Samples whose status or path differed.
    disagreed: usize,
    /// Samples with some row left out, and samples where obstacle 0's was.
    left_out: usize,
    first_left_out: usize,
    /// Times obstacle 0's row was in the QP while the disc was within `near` of the zone.
    back_near: usize,
    near: f64,
    samples: usize,
}

impl Twin {
    fn of(world: &World) -> Twin {
        let make = || sim::vcz_controller(world).expect("controller");
        Twin {
            far: make(),
            visiting: make(),
            full: make().without_far_skip(),
            unlike_visiting: 0,
            worst: 0.0,
            disagreed: 0,
            left_out: 0,
            first_left_out: 0,
            back_near: 0,
            near: 3.0,
            samples: 0,
        }
    }
}

impl Controller for Twin {
    fn act(&mut self, obs: &Observation) -> Action {
        let a = self.far.act(obs);
        let b = self.full.act(obs);
        let v = self.visiting.act(&Observation {
            rewritten: None,
            ..*obs
        });
        let bits = |u: Vector2<f64>| (u.x.to_bits(), u.y.to_bits());
        self.unlike_visiting += usize::from(
            bits(v.zone_velocity) != bits(a.zone_velocity)
                || self.visiting.far_rows().near() != self.far.far_rows().near(),
        );
        let gap = (a.zone_velocity - b.zone_velocity).norm() / (1.0 + b.zone_velocity.norm());
        self.worst = self.worst.max(gap);
        self.disagreed += usize::from(a.qp_status != b.qp_status || a.qp_path != b.qp_path);
        let kept = self.far.far_rows().near();
        self.samples += 1;
        self.left_out += usize::from(kept.len() < obs.obstacles.len());
        self.first_left_out += usize::from(kept.first() != Some(&0));
        if let Some(o) = obs.obstacles.first() {
            let close = (o.center - a.zone_center).norm() < self.near;
            self.back_near += usize::from(close && kept.first() == Some(&0));
        }
        a
    }

    fn carries_guarantee(&self) -> bool {
        self.far.carries_guarantee()
    }
}

fn run_twin(world: &World) -> (Twin, Summary) {
    let mut twin = Twin::of(world);
    let result = sim::run_with(world, &mut twin, "vcz", &RunOptions::default()).expect("runs");
    (twin, result.summary)
}

/// The answers with rows left out are the answers on every row, in every world that leaves
/// some out (and the test would prove nothing if none did).
#[test]
fn rows_left_out_change_no_answer() {
    let mut crowded = load("worlds/paper_rigid.toml");
    for k in 0..24 {
        let (x, y) = (-30.0 - 3.0 * (k % 6) as f64, -30.0 - 3.0 * (k / 6) as f64);
        crowded
            .obstacles
            .push(obstacle(circle(0.2), still(x, y), 0.0, 0.0));
    }
    let worlds = [
        ("paper_rigid + 24 far discs", crowded),
        ("heavy", load("worlds/heavy.toml")),
        ("orbits", load("worlds/orbits.toml")),
        (
            "far_then_near",
            load("tests/fixtures/far/far_then_near.toml"),
        ),
    ];
    for (name, w) in worlds {
        let (twin, _) = run_twin(&w);
        assert!(twin.left_out > 0, "{name}: no row was ever left out");
        assert!(
            twin.worst <= 1e-9,
            "{name}: answers differ by {:e}",
            twin.worst
        );
        assert_eq!(twin.disagreed, 0, "{name}: status or path differed");
        assert_eq!(twin.unlike_visiting, 0, "{name}: told and visiting differ");
    }
}

/// The still disc on the way is left out while far and back in the QP before it can bind: the
/// run is certified, with the answers of every row. The negative twin: a controller blind to
/// that disc (its row never built) drives into it, and the judge says so.
#[test]
fn a_far_disc_on_the_way_comes_back_before_it_binds() {
    let w = load("tests/fixtures/far/far_then_near.toml");
    let (twin, s) = run_twin(&w);
    assert!(
        twin.first_left_out > 100,
        "left out {} samples",
        twin.first_left_out
    );
    assert!(
        twin.back_near > 50,
        "back in near the disc {} samples",
        twin.back_near
    );
    assert!(twin.worst <= 1e-9, "answers differ by {:e}", twin.worst);
    assert_eq!(s.verdict, Verdict::Certified, "{}", s.to_text());
    assert!(s.certified(), "{}", s.to_text());

    struct Blind(VczController);
    impl Controller for Blind {
        fn act(&mut self, obs: &Observation) -> Action {
            let mut balls: Vec<ObstacleBall> = obs.obstacles.to_vec();
            balls[0].hidden = true;
            self.0.act(&Observation {
                obstacles: &balls,
                ..*obs
            })
        }
    }
    let mut blind = Blind(sim::vcz_controller(&w).expect("controller"));
    let s = sim::run_with(&w, &mut blind, "blind", &RunOptions::default())
        .expect("runs")
        .summary;
    assert_eq!(s.verdict, Verdict::Violated, "{}", s.to_text());
}

/// The crossing disc pushes the zone past every left-out row's budget floor: those samples
/// are solved again on every row, and still answer as the twin does.
#[test]
fn an_answer_past_the_floor_is_solved_again_on_every_row() {
    let w = load("tests/fixtures/far/far_then_near.toml");
    let (twin, _) = run_twin(&w);
    assert!(twin.far.far_rows().reruns() > 0, "never solved again");
    assert!(twin.far.far_rows().reruns() < twin.samples / 50);
    assert!(twin.worst <= 1e-9, "answers differ by {:e}", twin.worst);
    assert_eq!(twin.full.far_rows().reruns(), 0);
}

/// A ball's avoid-row budget `alpha (d^2 - R^2) / (2 d)` at zone centre `c` and answer speed
/// `speed`, as `fill_avoid` grows the ball (`R = r + r_c + speed h / 2`).
fn budget(o: &ObstacleBall, c: Vector2<f64>, speed: f64, (alpha, h, rc): (f64, f64, f64)) -> f64 {
    let d = (c - o.center).norm();
    let r = o.radius + o.uncertainty.center + rc + speed * h / 2.0;
    alpha * (d * d - r * r) / (2.0 * d)
}

/// `n` still discs of radius 0.1 to 2 m anywhere in an 80 m square.
fn random_discs(rng: &mut ChaCha8Rng, n: usize) -> Vec<ObstacleBall> {
    (0..n)
        .map(|_| ObstacleBall {
            center: Vector2::new(rng.random_range(-40.0..40.0), rng.random_range(-40.0..40.0)),
            radius: rng.random_range(0.1..2.0),
            ..ObstacleBall::default()
        })
        .collect()
}

/// One sample of a random walk of the zone at `c`: a speed up to 40 m/s in any direction,
/// held for `h`; returns the speed (the answer's, which the inflation takes).
fn random_step(rng: &mut ChaCha8Rng, c: &mut Vector2<f64>, h: f64) -> f64 {
    let speed: f64 = rng.random_range(0.0..40.0);
    let turn: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    *c += Vector2::new(turn.cos(), turn.sin()) * speed * h;
    speed
}

/// Along random walks of the zone (steps up to 40 m/s, speeds that jump), with discs that now
/// and then jump next to the zone or start to move, every row left out has its true budget above
/// the floor, the floor is above the cap, and no moving disc is left out; told which disc may
/// have changed, the unvisited path leaves out the same rows with the same floor, bit for bit.
#[test]
fn every_row_left_out_keeps_its_budget_above_the_floor() {
    let (alpha, h, rc, cap) = (2.0, 0.01, 0.5, 4.0);
    let mut rng = ChaCha8Rng::seed_from_u64(28);
    let (mut left_out, mut moved_back) = (0usize, 0usize);
    for _walk in 0..20 {
        let mut far = FarRows::new(alpha, h, rc, Some(cap));
        // The same, told at each sample which disc may have changed (`None` at the first).
        let mut told = FarRows::new(alpha, h, rc, Some(cap));
        let mut first = true;
        let mut discs = random_discs(&mut rng, 64);
        let mut c = Vector2::zeros();
        for _ in 0..2000 {
            let speed = random_step(&mut rng, &mut c, h);
            let changed = rng.random_range(0..64usize);
            if rng.random_bool(0.05) {
                // Teleported next to the zone: its old budget would be far too high.
                let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                discs[changed].center = c + Vector2::new(a.cos(), a.sin()) * 3.0;
            } else if rng.random_bool(0.02) {
                discs[changed].velocity = Vector2::new(0.5, 0.0);
            } else {
                discs[changed].velocity = Vector2::zeros();
            }
            far.pick(&discs, None, c, speed);
            let list = [changed];
            told.pick(&discs, (!first).then_some(&list[..]), c, speed);
            first = false;
            assert_eq!(told.near(), far.near(), "told which disc changed");
            assert_eq!(told.floor().to_bits(), far.floor().to_bits());
            let near = far.near();
            for (j, o) in discs.iter().enumerate() {
                if near.contains(&j) {
                    continue;
                }
                left_out += 1;
                let b = budget(o, c, speed, (alpha, h, rc));
                assert!(
                    b >= far.floor() * (1.0 - 1e-12),
                    "budget {b} under floor {}",
                    far.floor()
                );
                assert!(far.floor() >= cap);
                assert!(o.velocity == Vector2::zeros(), "a moving disc left out");
            }
            moved_back += usize::from(near.contains(&changed));
            assert!(far.covers(Vector2::new(cap * 0.999, 0.0)));
            assert!(
                !far.covers(Vector2::new(far.floor() * 1.01, 0.0)) || far.floor().is_infinite()
            );
        }
    }
    assert!(left_out > 100_000, "only {left_out} rows left out");
    assert!(
        moved_back > 1000,
        "changed discs in the QP {moved_back} times"
    );
}

/// Without a speed cap (no nominal law and no zone speed limit) nothing is left out.
#[test]
fn without_a_cap_every_row_is_built() {
    let mut far = FarRows::new(2.0, 0.01, 0.5, None);
    let discs = vec![
        ObstacleBall {
            center: Vector2::new(1e3, 0.0),
            radius: 0.1,
            ..ObstacleBall::default()
        };
        5
    ];
    far.pick(&discs, None, Vector2::zeros(), 1.0);
    assert_eq!(far.near(), &[0, 1, 2, 3, 4]);
    let mut capped = FarRows::new(2.0, 0.01, 0.5, Some(4.0));
    capped.pick(&discs, None, Vector2::zeros(), 1.0);
    assert!(capped.near().is_empty());
}

/// The row `control::rows::ball_row` writes for ball `o` (its terms in its order): what a
/// left-out row must hold at every `|u|` within the floor.
fn written_row(
    o: &ObstacleBall,
    c: Vector2<f64>,
    speed: f64,
    (alpha, h, rc): (f64, f64, f64),
) -> Constraint {
    let u = o.uncertainty;
    let grow = (speed + o.velocity.norm() + u.center_velocity) * h / 2.0;
    let r = o.radius + grow + u.center;
    let mut b = barrier::avoid(c, o.center, o.velocity, r, rc);
    if u.center_velocity > 0.0 {
        b.time_derivative -= 2.0 * (c - o.center).norm() * u.center_velocity;
    }
    Constraint::cbf(&b, alpha)
}

/// Whether every row left out holds, as written, at the worst `u` within the floor.
fn left_out_hold(
    far: &FarRows,
    discs: &[ObstacleBall],
    c: Vector2<f64>,
    speed: f64,
    k: (f64, f64, f64),
) -> usize {
    let mut checked = 0;
    for (j, o) in discs.iter().enumerate() {
        if far.near().contains(&j) {
            continue;
        }
        let row = written_row(o, c, speed, k);
        let u = -row.coef.normalize() * far.floor() * (1.0 - 1e-9);
        assert!(
            row.coef.dot(&u) + row.offset >= 0.0,
            "disc {j}'s row fails within the floor"
        );
        checked += 1;
    }
    checked
}

/// Told and visiting agree through every transition the told path has: `None` now and then,
/// a re-solve's release, a disc added in front (the count changes), moving discs that pause or
/// hide, a still one that jumps and is listed; and every left-out row, as written, holds
/// within the floor.
#[test]
fn told_and_visiting_agree_through_every_transition() {
    let k = (2.0, 0.01, 0.5);
    let cap = 4.0;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut checked, mut unvisited) = (0usize, 0usize);
    for walk in 0..20 {
        let mut far = FarRows::new(k.0, k.1, k.2, Some(cap));
        let mut told = FarRows::new(k.0, k.1, k.2, Some(cap));
        let mut discs = random_discs(&mut rng, 40 + walk);
        let mut c = Vector2::zeros();
        for _ in 0..2000 {
            let speed = random_step(&mut rng, &mut c, k.1);
            let n = discs.len();
            // The last five move (listed at every sample), pausing and hiding now and then.
            let mut list: Vec<usize> = (n - 5..n).collect();
            for d in &mut discs[n - 5..] {
                if rng.random_bool(0.3) {
                    d.velocity = Vector2::zeros();
                } else {
                    d.velocity = Vector2::new(1.0, 0.0);
                    d.center.x += 0.01;
                }
                d.hidden ^= rng.random_bool(0.05);
            }
            if rng.random_bool(0.01) {
                let j = rng.random_range(0..n - 5);
                let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                discs[j].center = c + Vector2::new(a.cos(), a.sin()) * 3.0;
                list.push(j);
                list.sort_unstable();
            }
            let grown = rng.random_bool(0.003);
            if grown {
                let front = ObstacleBall {
                    center: Vector2::new(100.0, 0.0),
                    radius: 1.0,
                    ..ObstacleBall::default()
                };
                discs.insert(0, front);
            }
            let none = grown || rng.random_bool(0.03);
            far.pick(&discs, None, c, speed);
            told.pick(&discs, (!none).then_some(&list[..]), c, speed);
            unvisited += usize::from(!none);
            assert_eq!(told.near(), far.near());
            assert_eq!(told.floor().to_bits(), far.floor().to_bits());
            checked += left_out_hold(&far, &discs, c, speed, k);
            if rng.random_bool(0.02) {
                far.release(discs.len());
                told.release(discs.len());
            }
        }
    }
    assert!(
        checked > 10_000 && unvisited > 10_000,
        "{checked} checked, {unvisited} told"
    );
}

/// A total radius below zero (a negative zone radius, possible through the library only): a
/// speed drop then moves the budget too, and the drift counts it; the row left out at speed
/// 8 holds at speed 0 within the floor.
#[test]
fn a_speed_drop_counts_in_the_drift() {
    let k = (1.0, 1.0, -5.0);
    let mut far = FarRows::new(k.0, k.1, k.2, Some(1.0));
    let discs = [ObstacleBall {
        center: Vector2::new(6.0, 0.0),
        radius: 0.1,
        ..ObstacleBall::default()
    }];
    far.pick(&discs, None, Vector2::zeros(), 8.0);
    assert!(far.near().is_empty(), "left out at speed 8");
    far.pick(&discs, None, Vector2::zeros(), 0.0);
    left_out_hold(&far, &discs, Vector2::zeros(), 0.0, k);
}
