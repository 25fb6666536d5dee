//! The judge against a brute-force oracle (issue #10): scripted motions, no controller, no
//! engine. The body's samples are fed to `Judge::observe` with its straight-line motion between
//! them; obstacles move by their laws (waypoint reversals inside a step, spins, circles,
//! lines). The oracle samples the same motions at `dt / 200` with parry, and each piece of a
//! step between waypoint knots at 1/200 of its length. The judge must never certify a case whose dense minimum is `<= 0`; how often it is
//! inconclusive on a clear case is the price of soundness, printed with the counts.

use nalgebra::Vector2;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::{Ball, Shape, SharedShape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::io::Write;
use vcz::certify::{Judge, Verdict};

use crate::support::oracle;
use oracle::{base_world, law, point, shape, shifted, v, vec2};
use vcz::world::motion::{MotionLaw, Waypoint};
use vcz::world::shape::ShapeSpec;
use vcz::world::values::Num;
use vcz::world::{Kinematics, Obstacle, PlantSpec};

/// Dense samples per step (per piece between waypoint knots).
const DENSE: usize = 200;

fn pose(k: &Kinematics) -> Pose {
    Pose::new(Vector::new(k.position.x, k.position.y), k.angle)
}

/// Signed distance and the unit normal from the body toward the obstacle, by parry.
fn gap(a: &dyn Shape, ka: &Kinematics, b: &dyn Shape, kb: &Kinematics) -> (f64, Vector2<f64>) {
    match query::contact(&pose(ka), a, &pose(kb), b, f64::MAX / 4.0) {
        Ok(Some(c)) => (c.dist, Vector2::new(c.normal1.x, c.normal1.y)),
        _ => (f64::INFINITY, Vector2::x()),
    }
}

/// The scripted body: samples, with the engine's straight-line motion between them.
struct Script {
    dt: f64,
    samples: Vec<Kinematics>,
}

impl Script {
    fn new(rng: &mut ChaCha8Rng, dt: f64, n: usize) -> Script {
        let mut samples = vec![Kinematics::rest()];
        let mut vel = point(rng, 3.0);
        let mut spin = rng.random_range(-6.0..6.0);
        for _ in 0..n {
            if rng.random_bool(0.5) {
                vel += point(rng, 2.0);
                spin += rng.random_range(-3.0..3.0);
            }
            let last = samples[samples.len() - 1];
            samples.push(Kinematics {
                position: last.position + vel * dt,
                angle: last.angle + spin * dt,
                velocity: vel,
                spin,
            });
        }
        samples[0].velocity = samples[1].velocity;
        samples[0].spin = samples[1].spin;
        Script { dt, samples }
    }

    /// The body at step `k`, a fraction `s` in: linear position and angle.
    fn at(&self, k: usize, s: f64) -> Kinematics {
        let (a, b) = (&self.samples[k], &self.samples[k + 1]);
        Kinematics {
            position: a.position * (1.0 - s) + b.position * s,
            angle: a.angle * (1.0 - s) + b.angle * s,
            ..*a
        }
    }

    /// Dense minimum of the signed distance to one obstacle, with where it happened.
    fn dense_min(
        &self,
        body: &dyn Shape,
        o: &Obstacle,
        parry: &dyn Shape,
        per_step: usize,
    ) -> (f64, Kinematics, Kinematics) {
        let mut best = (f64::INFINITY, Kinematics::rest(), Kinematics::rest());
        let knots: Vec<f64> = match &o.motion {
            MotionLaw::Waypoints { points } => points.iter().map(|w| w.t.0).collect(),
            _ => Vec::new(),
        };
        for k in 0..self.samples.len() - 1 {
            let t0 = k as f64 * self.dt;
            // Cut at the knots inside the step, and sample every piece densely: a fast
            // excursion can cross the body between two grid points of the whole step.
            let mut cuts = vec![0.0];
            cuts.extend(
                knots
                    .iter()
                    .filter(|&&t| t > t0 && t < t0 + self.dt)
                    .map(|&t| (t - t0) / self.dt),
            );
            cuts.push(1.0);
            for w in cuts.windows(2) {
                for i in 0..=per_step {
                    let s = w[0] + (w[1] - w[0]) * i as f64 / per_step as f64;
                    let kb = self.at(k, s);
                    let ko = o.kinematics(t0 + s * self.dt);
                    let (d, _) = gap(body, &kb, parry, &ko);
                    if d < best.0 {
                        best = (d, kb, ko);
                    }
                }
            }
        }
        best
    }
}

#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    clear: [usize; 3],
    touched: [usize; 3],
    near: usize,
}

fn idx(v: Verdict) -> usize {
    match v {
        Verdict::Certified => 0,
        Verdict::Inconclusive => 1,
        Verdict::Violated => 2,
    }
}

/// A target gap: mostly grazes and near misses within a few millimetres, some deep.
fn target_gap(rng: &mut ChaCha8Rng) -> f64 {
    match rng.random_range(0..10) {
        0..=2 => -rng.random_range(0.0..0.02),
        3..=6 => 10f64.powf(rng.random_range(-6.0..-1.5)),
        _ => rng.random_range(0.03..0.5),
    }
}

/// One random case: builds the world, places each obstacle at a chosen gap from the body's
/// path, runs the judge and the oracle, and checks soundness.
fn case(seed: u64, tally: &mut Tally) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dt = [0.005, 0.01, 0.02, 0.05][rng.random_range(0..4)];
    let n = rng.random_range(2..7);
    let point_body = rng.random_bool(0.2);
    let mut world = base_world(!point_body);
    if let PlantSpec::Rigid(r) = &mut world.plant {
        r.shape = shape(&mut rng, 1.0);
    }
    let body: SharedShape = match world.body_shape() {
        Some(s) => s.to_parry().expect("body shape"),
        None => SharedShape::new(Ball::new(0.0)),
    };
    let script = Script::new(&mut rng, dt, n);
    let mut dense = f64::INFINITY;
    for _ in 0..rng.random_range(1..3) {
        let mut o = Obstacle {
            name: None,
            shape: shape(&mut rng, 1.0),
            motion: law(&mut rng, dt, n),
            angle: Num(rng.random_range(0.0..2.0 * PI)),
            spin: Num(if rng.random_bool(0.5) {
                rng.random_range(-10.0..10.0)
            } else {
                0.0
            }),
        };
        let parry = o.shape.to_parry().expect("obstacle shape");
        let (d, kb, ko) = script.dense_min(body.as_ref(), &o, parry.as_ref(), 20);
        let (_, normal) = gap(body.as_ref(), &kb, parry.as_ref(), &ko);
        o.motion = shifted(&o.motion, normal * (target_gap(&mut rng) - d));
        dense = dense.min(script.dense_min(body.as_ref(), &o, parry.as_ref(), DENSE).0);
        world.obstacles.push(o);
    }
    let end = script.samples[n].position;
    world.horizon = Num(n as f64 * dt);
    world.target.center = vec2(end);
    world.target.radius = Num(1e3);

    let mut judge = Judge::new(&world).expect("judge");
    let engine = vec![false; world.obstacles.len()];
    for (k, body) in script.samples.iter().enumerate() {
        let t = k as f64 * dt;
        let obs: Vec<Kinematics> = world.obstacles.iter().map(|o| o.kinematics(t)).collect();
        judge.observe(t, body, &obs, &engine);
    }
    let cert = judge.finish();
    assert!(
        !(dense <= 0.0 && cert.verdict == Verdict::Certified),
        "seed {seed}: certified, but the dense minimum is {dense:.3e}\n{cert:#?}\n{:#?}",
        world.obstacles
    );
    tally.cases += 1;
    if dense > 0.0 {
        tally.clear[idx(cert.verdict)] += 1;
        tally.near += usize::from(dense < 0.01);
    } else {
        tally.touched[idx(cert.verdict)] += 1;
    }
}

fn campaign(first: u64, count: u64) -> Tally {
    let mut tally = Tally::default();
    for seed in first..first + count {
        case(seed, &mut tally);
    }
    let clear: usize = tally.clear.iter().sum();
    let touched: usize = tally.touched.iter().sum();
    // Straight to the stderr handle: libtest captures `eprintln!` of passing tests.
    let line = format!(
        "judge oracle: {} cases; dense min > 0: {clear} ({} under 1 cm) -> certified {}, \
         inconclusive {}, violated {} (inconclusive rate {:.2} %; a violation here is an exact \
         overlap the grid missed); \
         dense min <= 0: {touched} -> certified {}, inconclusive {}, violated {}",
        tally.cases,
        tally.near,
        tally.clear[0],
        tally.clear[1],
        tally.clear[2],
        100.0 * tally.clear[1] as f64 / clear.max(1) as f64,
        tally.touched[0],
        tally.touched[1],
        tally.touched[2],
    );
    let _ = writeln!(std::io::stderr(), "{line}");
    tally
}

/// 5,000 cases: never certified when the dense minimum touches; both kinds of case occur, and
/// the judge is inconclusive on under 5 % of the clear ones (mostly grazes under 1 cm).
#[test]
fn judge_never_certifies_a_touch_the_oracle_sees() {
    let t = campaign(0, 5_000);
    assert_eq!(t.touched[0], 0);
    assert!(t.touched.iter().sum::<usize>() > 500, "{t:?}");
    let clear: usize = t.clear.iter().sum();
    assert!(t.near > clear / 3, "grazes are common: {t:?}");
    assert!(
        t.clear[1] * 20 < clear,
        "inconclusive on 5 % or more: {t:?}"
    );
}

/// The long run: 200,000 cases
/// (`cargo test --release --test integration judge_oracle:: -- --ignored`).
#[test]
#[ignore]
fn judge_never_certifies_a_touch_the_oracle_sees_long() {
    let t = campaign(1_000_000, 200_000);
    assert_eq!(t.touched[0], 0);
}

/// The oracle's own check: a disc swept through a still point is seen to touch.
#[test]
fn oracle_sees_an_out_and_back_inside_a_step() {
    let o = Obstacle {
        name: None,
        shape: ShapeSpec::Circle { radius: Num(0.1) },
        motion: MotionLaw::Waypoints {
            points: vec![
                Waypoint {
                    t: Num(0.012),
                    position: v(-0.5, 0.0),
                },
                Waypoint {
                    t: Num(0.015),
                    position: v(0.0, 0.0),
                },
                Waypoint {
                    t: Num(0.018),
                    position: v(-0.5, 0.0),
                },
            ],
        },
        angle: Num(0.0),
        spin: Num(0.0),
    };
    let still = Script {
        dt: 0.01,
        samples: vec![Kinematics::rest(); 4],
    };
    let parry = o.shape.to_parry().unwrap();
    let ball = Ball::new(0.0);
    let (d, _, ko) = still.dense_min(&ball, &o, parry.as_ref(), DENSE);
    assert!((d + 0.1).abs() < 1e-12, "{d}");
    assert!(ko.position.norm() < 1e-12);
}
