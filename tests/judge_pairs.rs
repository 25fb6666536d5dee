//! The body–body judge (`certify::pairs`) on hand-computed cases: heads-on at a sample, a
//! touch between samples dated by time of impact, near misses, a box against a capsule,
//! spinning bodies, engine-only contacts, and the broad phase against a brute force.

use nalgebra::Vector2;
use vcz::certify::pairs::{BodyGeometry, PairCertificate, PairJudge};
use vcz::certify::{ContactKind, Verdict, Witness};
use vcz::world::Kinematics;
use vcz::world::shape::ShapeSpec;
use vcz::world::values::Num;

fn disc(r: f64) -> BodyGeometry {
    BodyGeometry {
        shape: Some(ShapeSpec::Circle { radius: Num(r) }),
        reach: r,
    }
}

fn capsule(half_length: f64, r: f64) -> BodyGeometry {
    BodyGeometry {
        shape: Some(ShapeSpec::Capsule {
            half_length: Num(half_length),
            radius: Num(r),
        }),
        reach: half_length + r,
    }
}

fn cuboid(hx: f64, hy: f64) -> BodyGeometry {
    BodyGeometry {
        shape: Some(ShapeSpec::Box {
            half_extents: [Num(hx), Num(hy)],
        }),
        reach: hx.hypot(hy),
    }
}

/// A body in uniform motion: at `p + v t`, turned `a + w t`.
#[derive(Clone, Copy)]
struct Uniform {
    p: [f64; 2],
    v: [f64; 2],
    a: f64,
    w: f64,
}

impl Uniform {
    fn at(&self, t: f64) -> Kinematics {
        Kinematics {
            position: Vector2::new(self.p[0] + self.v[0] * t, self.p[1] + self.v[1] * t),
            angle: self.a + self.w * t,
            velocity: Vector2::new(self.v[0], self.v[1]),
            spin: self.w,
        }
    }
}

fn moving(p: [f64; 2], v: [f64; 2]) -> Uniform {
    Uniform {
        p,
        v,
        a: 0.0,
        w: 0.0,
    }
}

/// Runs the judge over samples `0, dt, .., steps dt`.
fn run(judge: PairJudge, bodies: &[Uniform], dt: f64, steps: usize) -> PairCertificate {
    let mut judge = judge;
    for k in 0..=steps {
        let t = k as f64 * dt;
        let ks: Vec<Kinematics> = bodies.iter().map(|b| b.at(t)).collect();
        judge.observe(t, &ks, &[]);
    }
    judge.certificate()
}

fn judge(geometry: &[BodyGeometry]) -> PairJudge {
    PairJudge::new(geometry).expect("valid geometry")
}

/// Two discs of radius 0.5 at x = -1 and x = 1 closing at 1 m/s each: the gap is
/// `1 - 2t`, zero at the sample t = 0.5 (dt = 0.125). A third disc far away is not involved.
#[test]
fn two_discs_meet_head_on_at_a_sample() {
    let bodies = [
        moving([-1.0, 0.0], [1.0, 0.0]),
        moving([1.0, 0.0], [-1.0, 0.0]),
        moving([0.0, 30.0], [0.0, 0.0]),
    ];
    let c = run(judge(&[disc(0.5), disc(0.5), disc(0.5)]), &bodies, 0.125, 8);
    assert_eq!(c.verdict, Verdict::Violated);
    let v = c.first_violation.expect("a touch");
    assert_eq!(v.pair, (0, 1));
    assert_eq!(v.kind, ContactKind::Touch);
    assert_eq!(v.witness, Witness::Sample);
    assert_eq!(v.witness_time, 0.5);
    assert!((v.time - 0.5).abs() < 1e-6, "{}", v.time);
    assert_eq!(v.depth, 0.0);
    // After the meeting they overlap: at t = 1 the gap is -1.
    assert!((c.min_clearance + 1.0).abs() < 1e-9, "{}", c.min_clearance);
    assert_eq!(c.min_clearance_pair, Some((0, 1)));
    assert!(
        c.reasons[0].contains("bodies #0 and #1 touched"),
        "{:?}",
        c.reasons
    );
}

/// Discs of radius 0.1 on parallel lines 0.15 apart, closing at 20 m/s, pass through each
/// other inside one 0.25 s step. First contact when the centres are 0.2 apart:
/// `dx = sqrt(0.2² - 0.15²) = sqrt(0.0175)`, at `t = (2 - sqrt(0.0175)) / 20 ≈ 0.093386`.
/// Both samples are clear; the bound fails, time of impact dates the touch.
#[test]
fn a_touch_between_samples_is_dated_by_time_of_impact() {
    let bodies = [
        moving([-1.0, 0.0], [10.0, 0.0]),
        moving([1.0, 0.15], [-10.0, 0.0]),
    ];
    let c = run(judge(&[disc(0.1), disc(0.1)]), &bodies, 0.25, 1);
    // Both samples are clear: the closest is the first, |(2, 0.15)| - 0.2.
    let first = (4.0f64 + 0.0225).sqrt() - 0.2;
    assert!(
        (c.min_clearance - first).abs() < 1e-9,
        "both samples are clear: {}",
        c.min_clearance
    );
    assert_eq!(c.verdict, Verdict::Violated);
    let v = c.first_violation.expect("a touch between samples");
    assert_eq!(v.pair, (0, 1));
    assert_eq!(v.witness, Witness::TimeOfImpact);
    let expected = (2.0 - 0.0175f64.sqrt()) / 20.0;
    assert!((v.time - expected).abs() < 1e-6, "{} vs {expected}", v.time);
    assert_eq!(c.toi_checks, 1);
}

/// Issue #23, defect 3: the pair certificate's `min_swept_bound` means what a body's does,
/// the smallest lower bound on the distance over any judged step, so a pair that touched
/// between two clear samples cannot leave it positive. (Before, the touching step offered
/// nothing and the bound stayed at the clear steps' positive minimum.)
#[test]
fn a_touch_between_samples_leaves_no_positive_swept_bound() {
    // The pass-through above, then a second, clear step moving apart: the clear step's bound
    // is positive, the touching step's must not be.
    let bodies = [
        moving([-1.0, 0.0], [10.0, 0.0]),
        moving([1.0, 0.15], [-10.0, 0.0]),
    ];
    let c = run(judge(&[disc(0.1), disc(0.1)]), &bodies, 0.25, 2);
    assert_eq!(c.verdict, Verdict::Violated);
    assert!(c.min_swept_bound <= 0.0, "{}", c.min_swept_bound);
    assert_eq!(c.min_swept_pair, Some((0, 1)));
    assert_eq!(c.min_swept_time, 0.0, "the touching step starts at 0");
}

/// The near-miss twin: lines 0.201 apart, so the discs pass 1 mm clear at t = 0.1. The step
/// is proven by bisection; its bound is positive and at most the 1 mm gap.
#[test]
fn a_near_miss_twin_is_certified() {
    let bodies = [
        moving([-1.0, 0.0], [10.0, 0.0]),
        moving([1.0, 0.201], [-10.0, 0.0]),
    ];
    let c = run(judge(&[disc(0.1), disc(0.1)]), &bodies, 0.25, 1);
    assert_eq!(c.verdict, Verdict::Certified, "{:?}", c.reasons);
    assert_eq!(c.unproven_steps, 0);
    assert!(
        c.min_swept_bound > 0.0 && c.min_swept_bound <= 1e-3 + 1e-12,
        "{}",
        c.min_swept_bound
    );
    assert_eq!(c.min_swept_pair, Some((0, 1)));
}

/// A box (half-extents 0.2 × 0.1) at the origin and a horizontal capsule (half-length 0.3,
/// radius 0.1) descending at 0.5 m/s from y = 0.46: the gap is `y - 0.2 = 0.26 - 0.5 t`,
/// zero at t = 0.52, between the samples 0.5 (gap 0.01) and 0.625 (gap -0.0525).
#[test]
fn a_box_against_a_capsule() {
    let bodies = [
        moving([0.0, 0.0], [0.0, 0.0]),
        moving([0.0, 0.46], [0.0, -0.5]),
    ];
    let c = run(
        judge(&[cuboid(0.2, 0.1), capsule(0.3, 0.1)]),
        &bodies,
        0.125,
        5,
    );
    let v = c.first_violation.expect("a touch");
    assert_eq!(v.witness, Witness::Sample);
    assert_eq!(v.witness_time, 0.625);
    assert!((v.depth - 0.0525).abs() < 1e-9, "{}", v.depth);
    assert!((v.time - 0.52).abs() < 1e-6, "{}", v.time);
    // The twin stops short: four steps, last gap 0.01 at t = 0.5.
    let c = run(
        judge(&[cuboid(0.2, 0.1), capsule(0.3, 0.1)]),
        &bodies,
        0.125,
        4,
    );
    assert_eq!(c.verdict, Verdict::Certified, "{:?}", c.reasons);
    assert!((c.min_clearance - 0.01).abs() < 1e-9, "{}", c.min_clearance);
    assert_eq!(c.min_clearance_time, 0.5);
}

/// A capsule (half-length 0.5, radius 0.05) spinning at -2 rad/s about the origin from
/// upright, and a still disc of radius 0.05 at (0.58, 0). The tip (0.5 cos θ, 0.5 sin θ)
/// reaches 0.1 from the disc's centre when `0.25 + 0.3364 - 0.58 cos θ = 0.01`, at
/// `θ* = acos(0.5764 / 0.58)`, i.e. `t* = (π/2 - θ*) / 2 ≈ 0.7297`, between the samples
/// 0.5 and 0.75. With the disc at (0.62, 0) the capsule's whole reach (0.55) stays 0.02 short.
#[test]
fn spinning_bodies() {
    let spinner = Uniform {
        p: [0.0, 0.0],
        v: [0.0, 0.0],
        a: std::f64::consts::FRAC_PI_2,
        w: -2.0,
    };
    let geometry = [capsule(0.5, 0.05), disc(0.05)];
    let c = run(
        judge(&geometry),
        &[spinner, moving([0.58, 0.0], [0.0, 0.0])],
        0.25,
        4,
    );
    let v = c.first_violation.expect("a touch");
    let theta = (0.5764f64 / 0.58).acos();
    let expected = (std::f64::consts::FRAC_PI_2 - theta) / 2.0;
    assert!((v.time - expected).abs() < 1e-5, "{} vs {expected}", v.time);
    assert_eq!(v.witness_time, 0.75);
    let c = run(
        judge(&geometry),
        &[spinner, moving([0.62, 0.0], [0.0, 0.0])],
        0.25,
        4,
    );
    assert_eq!(c.verdict, Verdict::Certified, "{:?}", c.reasons);
    assert!(
        c.min_swept_bound > 0.0 && c.min_swept_bound <= 0.02 + 1e-9,
        "{}",
        c.min_swept_bound
    );
    assert!(c.min_clearance >= 0.02 - 1e-9, "{}", c.min_clearance);
}

/// Rapier's reports: each reported pair is counted once per sample whatever its order or
/// repeats; out-of-range and self pairs are ignored; a report at a positive true gap is an
/// engine-only contact (also for a pair the broad phase pruned, 4.8 m apart), and makes the
/// verdict inconclusive.
#[test]
fn engine_only_contacts_are_counted() {
    let geometry = [disc(0.1), disc(0.1), disc(0.1)];
    let mut j = judge(&geometry);
    let at = |x: f64| Kinematics {
        position: Vector2::new(x, 0.0),
        ..Kinematics::rest()
    };
    let bodies = [at(0.0), at(0.21), at(5.21)];
    j.observe(0.0, &bodies, &[(1, 0), (0, 1), (0, 7), (2, 2)]);
    j.observe(0.1, &bodies, &[(0, 1)]);
    let c = j.certificate();
    assert_eq!(c.engine_contacts, 2);
    let e = c.first_engine_contact.expect("engine-only");
    assert_eq!(
        (e.pair, e.kind, e.time),
        ((0, 1), ContactKind::EngineOnly, 0.0)
    );
    assert!((e.gap - 0.01).abs() < 1e-12, "{}", e.gap);
    assert_eq!(c.verdict, Verdict::Inconclusive);
    let mut j = judge(&geometry);
    j.observe(0.0, &bodies, &[(2, 1)]);
    let e = j.certificate().first_engine_contact.expect("engine-only");
    assert_eq!(e.pair, (1, 2));
    assert!((e.gap - 4.8).abs() < 1e-12, "{}", e.gap);
}

/// A small deterministic generator (xorshift64): the same cases every run.
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

fn random_geometry(rng: &mut Rng) -> BodyGeometry {
    match (rng.unit() * 4.0) as usize {
        0 => BodyGeometry {
            shape: None,
            reach: 0.0,
        },
        1 => disc(rng.range(0.05, 0.4)),
        2 => cuboid(rng.range(0.05, 0.3), rng.range(0.05, 0.3)),
        _ => capsule(rng.range(0.05, 0.3), rng.range(0.02, 0.2)),
    }
}

/// 400 random scenes (2 to 24 bodies of every shape, moving and spinning, dense and sparse):
/// the judge with its broad phase agrees with the same judge measuring every pair on the
/// verdict, the first violation, the unproven steps and the engine contacts, and on the
/// smallest clearance wherever it is below the prune margin (above it, both exceed it); and
/// so does a judge with a 1 cm margin, where only the swept balls' travel keeps it sound.
#[test]
fn the_broad_phase_agrees_with_all_pairs() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let (mut touched, mut pruned) = (0, 0);
    for case in 0..400 {
        let n = 2 + case % 23;
        let side = rng.range(1.0, 12.0);
        let geometry: Vec<BodyGeometry> = (0..n).map(|_| random_geometry(&mut rng)).collect();
        let bodies: Vec<Uniform> = (0..n)
            .map(|_| Uniform {
                p: [rng.range(0.0, side), rng.range(0.0, side)],
                v: [rng.range(-6.0, 6.0), rng.range(-6.0, 6.0)],
                a: rng.range(-3.0, 3.0),
                w: rng.range(-4.0, 4.0),
            })
            .collect();
        let fast = run(judge(&geometry), &bodies, 0.05, 6);
        let brute = run(
            judge(&geometry).with_margin(f64::INFINITY),
            &bodies,
            0.05,
            6,
        );
        let tag = format!("case {case}, {n} bodies");
        assert_eq!(fast.verdict, brute.verdict, "{tag}");
        assert_eq!(fast.first_violation, brute.first_violation, "{tag}");
        assert_eq!(fast.unproven_steps, brute.unproven_steps, "{tag}");
        assert_eq!(brute.narrow_pairs, brute.pair_samples, "{tag}");
        // The broad phase never skips the closest pair: the minimum and its pair are exact.
        assert_eq!(fast.min_clearance, brute.min_clearance, "{tag}");
        assert_eq!(fast.min_clearance_pair, brute.min_clearance_pair, "{tag}");
        // A tight margin leans on the swept balls' travel term alone.
        let tight = run(judge(&geometry).with_margin(0.01), &bodies, 0.05, 6);
        assert_eq!(tight.verdict, brute.verdict, "{tag}, tight");
        assert_eq!(tight.first_violation, brute.first_violation, "{tag}, tight");
        assert_eq!(tight.unproven_steps, brute.unproven_steps, "{tag}, tight");
        touched += usize::from(brute.first_violation.is_some());
        pruned += usize::from(fast.narrow_pairs < brute.narrow_pairs);
    }
    assert!(
        touched > 50 && touched < 350,
        "cases must touch and not: {touched}"
    );
    assert!(
        pruned > 100,
        "the broad phase must prune in many cases: {pruned}"
    );
}

/// 64 discs on a 3 m grid, drifting at 1 m/s: every pair is measured once at the first
/// sample, then only the 112 grid neighbours (the pairs that could lower the minimum), and
/// the run is certified with the exact smallest gap, 2.6 m, to a named neighbour.
#[test]
fn far_apart_bodies_measure_only_their_nearest_pairs() {
    let geometry = vec![disc(0.2); 64];
    let all = 64 * 63 / 2;
    let bodies: Vec<Uniform> = (0..64)
        .map(|k| moving([3.0 * (k % 8) as f64, 3.0 * (k / 8) as f64], [1.0, 0.5]))
        .collect();
    let c = run(judge(&geometry), &bodies, 1.0 / 240.0, 240);
    assert_eq!(c.verdict, Verdict::Certified);
    assert_eq!(c.pair_samples, 241 * all as u64);
    assert_eq!(c.narrow_pairs, all as u64 + 240 * 112);
    assert!((c.min_clearance - 2.6).abs() < 1e-9, "{}", c.min_clearance);
    let (i, j) = c.min_clearance_pair.expect("a worst pair");
    let (di, dj) = ((i % 8).abs_diff(j % 8), (i / 8).abs_diff(j / 8));
    assert_eq!(di + dj, 1, "grid neighbours: {i}, {j}");
    // Closer together (0.8 m apart: gaps 0.4 to the grid neighbours, 0.73 diagonally), again
    // only the 112 grid neighbours after the first sample, now inside the prune margin.
    let bodies: Vec<Uniform> = (0..64)
        .map(|k| moving([0.8 * (k % 8) as f64, 0.8 * (k / 8) as f64], [1.0, 0.5]))
        .collect();
    let c = run(judge(&geometry), &bodies, 1.0 / 240.0, 240);
    assert_eq!(c.narrow_pairs, all as u64 + 240 * 112);
    assert!((c.min_clearance - 0.4).abs() < 1e-9, "{}", c.min_clearance);
}

/// A certificate survives JSON both ways, infinite clearances included, and an empty object
/// reads as "nothing proven".
#[test]
fn certificates_round_trip_through_json() {
    let bodies = [
        moving([-1.0, 0.0], [1.0, 0.0]),
        moving([1.0, 0.0], [-1.0, 0.0]),
    ];
    let c = run(judge(&[disc(0.5), disc(0.5)]), &bodies, 0.125, 8);
    let text = serde_json::to_string(&c).expect("serializes");
    let back: PairCertificate = serde_json::from_str(&text).expect("reads back");
    assert_eq!(back.first_violation, c.first_violation);
    assert_eq!(back.verdict, c.verdict);
    let empty: PairCertificate = serde_json::from_str("{}").expect("lenient");
    assert_eq!(empty.verdict, Verdict::Inconclusive);
    assert!(
        PairJudge::new(&[BodyGeometry {
            shape: None,
            reach: f64::NAN
        }])
        .is_err()
    );
}

/// A sample that lacks a body, or repeats the last sample's time, is judged on its own and
/// never forms a step with the one before: two still discs of radius 0.5, 2 m apart, seen
/// first without the second disc, then twice at t = 0.1, then at 0.2. Only the last step is
/// a step, and its bound is the gap itself, `(2 + 2 - 0) / 2`.
#[test]
fn a_partial_or_repeated_sample_starts_afresh() {
    let mut j = judge(&[disc(0.5), disc(0.5)]);
    let (a, b) = (
        moving([0.0, 0.0], [0.0, 0.0]),
        moving([3.0, 0.0], [0.0, 0.0]),
    );
    j.observe(0.0, &[a.at(0.0)], &[]);
    for t in [0.1, 0.1, 0.2] {
        j.observe(t, &[a.at(t), b.at(t)], &[]);
    }
    let c = j.certificate();
    assert_eq!(c.verdict, Verdict::Certified, "{c:#?}");
    assert_eq!(c.unproven_steps, 0);
    assert!((c.min_clearance - 2.0).abs() < 1e-12, "{c:#?}");
    assert!((c.min_swept_bound - 2.0).abs() < 1e-12, "{c:#?}");
    // One pair at each of the three full samples; none at the one with a single body.
    assert_eq!(c.pair_samples, 3);
    // A judge that saw no sample proves nothing.
    let c = judge(&[disc(0.5), disc(0.5)]).certificate();
    assert_eq!(c.verdict, Verdict::Inconclusive);
    assert_eq!(c.reasons, ["no sample was judged"]);
}

/// Balls that are not finite (a NaN pose) prove nothing: each is paired with every other body,
/// and two of them with each other once, never with themselves.
#[test]
fn nan_balls_are_paired_with_everyone_once() {
    use vcz::certify::pairs::{SweptBall, candidates};
    let mut balls: Vec<SweptBall> = (0..5)
        .map(|k| SweptBall {
            center: Vector2::new(10.0 * k as f64, 0.0),
            radius: 0.1,
        })
        .collect();
    balls[1].center.y = f64::NAN;
    balls[3].radius = f64::INFINITY;
    let (mut order, mut out) = (Vec::new(), Vec::new());
    candidates(&balls, 0.5, &mut order, &mut out);
    assert_eq!(
        out,
        [(0, 1), (0, 3), (1, 2), (1, 3), (1, 4), (2, 3), (3, 4)]
    );
}

/// Two pairs met at the same sample: the first violation names the first pair. A pair that
/// met earlier, between the samples, wins over one met at the sample, whatever the order the
/// pairs are judged in. Discs of radius 0.5 at x = -+1 closing at 1 m/s each meet at the
/// sample t = 0.5; discs of radius 0.1 at x = -+1.5 closing at 10 m/s each (30 m away) meet
/// when their centres are 0.2 apart, at `t = 2.8 / 20 = 0.14`, and are clear again by 0.5.
#[test]
fn the_first_pair_met_is_the_earliest_then_the_lowest() {
    let head_on = |y: f64, r: f64, x: f64, v: f64| {
        (
            disc(r),
            [moving([-x, y], [v, 0.0]), moving([x, y], [-v, 0.0])],
        )
    };
    let slow = head_on(0.0, 0.5, 1.0, 1.0);
    for (far, pair, time) in [
        (head_on(30.0, 0.5, 1.0, 1.0), (0, 1), 0.5),
        (head_on(30.0, 0.1, 1.5, 10.0), (2, 3), 0.14),
    ] {
        let geometry = [slow.0.clone(), slow.0.clone(), far.0.clone(), far.0.clone()];
        let bodies = [slow.1[0], slow.1[1], far.1[0], far.1[1]];
        let c = run(judge(&geometry), &bodies, 0.5, 1);
        let v = c.first_violation.expect("a touch");
        assert_eq!(v.pair, pair, "{v:?}");
        assert!((v.time - time).abs() < 1e-6, "{v:?}");
    }
}

/// Whether a pair-step needs a time of impact: only when its bound is within the step's
/// travel, `bound <= L h`. Discs 2 m apart moving side by side at 2 m/s over 10 ms
/// (`L h = 0.04`) need none; closing head on to within 1 mm they need one.
#[test]
fn a_comfortable_pair_step_needs_no_time_of_impact() {
    let side = [
        moving([0.0, 0.0], [2.0, 0.0]),
        moving([0.0, 3.0], [2.0, 0.0]),
    ];
    let c = run(judge(&[disc(0.5), disc(0.5)]), &side, 0.01, 1);
    assert_eq!((c.verdict, c.toi_checks), (Verdict::Certified, 0), "{c:#?}");
    let closing = [
        moving([-1.0, 0.0], [49.95, 0.0]),
        moving([1.0, 0.0], [-49.95, 0.0]),
    ];
    let c = run(judge(&[disc(0.5), disc(0.5)]), &closing, 0.01, 1);
    assert_eq!(c.toi_checks, 1, "{c:#?}");
}

/// Exact zeros at pair samples, as for the body–obstacle judge. A disc of radius 0.5 passes
/// through a still one from x = -3 to x = 1 in 1 s and stops touching its far side (gap 0
/// exactly): a touch at the sample, dated to the entry at x = -1, t = 0.5. Two discs that
/// start exactly touching, then part or press in, touched at the first sample, and the step
/// that starts in contact gets no time of impact.
#[test]
fn pair_samples_exactly_touching_are_touches_at_the_sample() {
    let still = moving([0.0, 0.0], [0.0, 0.0]);
    let c = run(
        judge(&[disc(0.5), disc(0.5)]),
        &[still, moving([-3.0, 0.0], [4.0, 0.0])],
        1.0,
        1,
    );
    let v = c.first_violation.expect("a touch");
    assert_eq!(
        (v.witness, v.witness_time, v.depth),
        (Witness::Sample, 1.0, 0.0),
        "{v:?}"
    );
    assert!((v.time - 0.5).abs() < 1e-9, "{v:?}");
    assert!(
        v.depth.is_sign_positive() && v.gap.is_sign_positive(),
        "+0, not -0: {v:?}"
    );
    for vx in [1.0, -0.5] {
        let c = run(
            judge(&[disc(0.5), disc(0.5)]),
            &[still, moving([1.0, 0.0], [vx, 0.0])],
            1.0,
            1,
        );
        let v = c.first_violation.as_ref().expect("a touch");
        assert_eq!((v.witness, v.time), (Witness::Sample, 0.0), "{v:?}");
        assert_eq!(c.toi_checks, 0, "{c:#?}");
    }
}

/// A pair overlapping at a sample reports its signed gap (minus the depth); a graze closer
/// than the proof's tolerance cannot be proven and leaves the pair `inconclusive`, never
/// certified: discs of radius 0.5 whose centres pass 1 + 1e-12 apart.
#[test]
fn overlaps_report_their_gap_and_an_unprovable_graze_is_inconclusive() {
    let still = moving([0.0, 0.0], [0.0, 0.0]);
    let c = run(
        judge(&[disc(0.5), disc(0.5)]),
        &[still, moving([0.75, 0.0], [0.0, 0.0])],
        1.0,
        1,
    );
    let v = c.first_violation.expect("a touch");
    assert_eq!((v.gap, v.depth, v.time), (-0.25, 0.25, 0.0), "{v:?}");
    let graze = moving([-1.0, 1.0 + 1e-12], [2.0, 0.0]);
    let c = run(judge(&[disc(0.5), disc(0.5)]), &[still, graze], 1.0, 1);
    assert!(c.first_violation.is_none(), "{c:#?}");
    assert_eq!(
        (c.verdict, c.unproven_steps),
        (Verdict::Inconclusive, 1),
        "{c:#?}"
    );
}

/// Engine reports that name a body the judge does not have are ignored, not counted: two
/// bodies, and the engine says (0, 2), (2, 1) and (2, 2).
#[test]
fn engine_reports_out_of_range_are_ignored() {
    let mut j = judge(&[disc(0.5), disc(0.5)]);
    let (a, b) = (
        moving([0.0, 0.0], [0.0, 0.0]),
        moving([3.0, 0.0], [0.0, 0.0]),
    );
    j.observe(0.0, &[a.at(0.0), b.at(0.0)], &[(0, 2), (2, 1), (2, 2)]);
    let c = j.certificate();
    assert_eq!(
        (c.engine_contacts, c.verdict),
        (0, Verdict::Certified),
        "{c:#?}"
    );
}

/// An engine report on a pair that truly touches is a touch, taken from the exact distance,
/// and not an engine-only contact: two discs exactly touching (gap 0), reported by the engine.
#[test]
fn an_engine_report_on_a_true_touch_is_not_engine_only() {
    let mut j = judge(&[disc(0.5), disc(0.5)]);
    let (a, b) = (
        moving([0.0, 0.0], [0.0, 0.0]),
        moving([1.0, 0.0], [0.0, 0.0]),
    );
    j.observe(0.0, &[a.at(0.0), b.at(0.0)], &[(1, 0)]);
    let c = j.certificate();
    assert_eq!(c.engine_contacts, 1);
    assert!(c.first_engine_contact.is_none(), "{c:#?}");
    assert_eq!(c.first_violation.map(|v| v.pair), Some((0, 1)));
}

/// Tied minima keep the first: three still discs of radius 0.5 in a row, 1 m between
/// neighbours, seen at two samples. The pairs (0, 1) and (1, 2) tie at every sample and
/// step: the certificate names (0, 1) at t = 0 for both minima.
#[test]
fn tied_pair_minima_keep_the_first_pair_and_sample() {
    let row: Vec<Uniform> = (0..3)
        .map(|k| moving([2.0 * k as f64, 0.0], [0.0, 0.0]))
        .collect();
    let c = run(judge(&[disc(0.5), disc(0.5), disc(0.5)]), &row, 0.1, 2);
    assert_eq!(c.verdict, Verdict::Certified, "{c:#?}");
    assert_eq!((c.min_clearance, c.min_clearance_time), (1.0, 0.0));
    assert_eq!(c.min_clearance_pair, Some((0, 1)));
    assert_eq!((c.min_swept_bound, c.min_swept_time), (1.0, 0.0));
    assert_eq!(c.min_swept_pair, Some((0, 1)));
}
