//! The obstacle judge's broad phase (issue #28): pruning far obstacles changes neither the
//! certificate nor the distances and step bounds the trace shows, and a touch among many far
//! obstacles is still caught. Scripted samples fed straight to the judge (`support::script`).

use std::f64::consts::PI;
use vcz::certify::{Certificate, Judge, Verdict};
use vcz::world::motion::MotionLaw;
use vcz::world::values::Num;
use vcz::world::{Kinematics, Obstacle, World};

use crate::support::oracle::v;
use crate::support::script::*;

/// A field of `n` obstacles of every convex shape, some moving, spread over 60 m x 60 m, and
/// a few near the body's path (an arch from (0, 0) to (12, 0)).
fn field(n: usize) -> Vec<Obstacle> {
    let shapes = [
        circle(0.3),
        cuboid(0.4, 0.2),
        capsule(0.3, 0.1),
        hexagon(0.35),
        polygon(&[(0.0, 0.0), (0.5, 0.0), (0.2, 0.4)]),
    ];
    let mut out: Vec<Obstacle> = (0..n)
        .map(|k| {
            let (x, y) = (-30.0 + 4.0 * (k % 16) as f64, -30.0 + 4.0 * (k / 16) as f64);
            let (x, y) = if y.abs() < 3.0 { (x, y + 6.0) } else { (x, y) };
            let motion = match k % 3 {
                0 => still(x, y),
                1 => MotionLaw::Linear {
                    start: v(x, y),
                    velocity: v(0.3, -0.2),
                },
                _ => MotionLaw::Circular {
                    center: v(x, y),
                    radius: Num(0.5),
                    angular_speed: Num(1.0),
                    phase: Num(0.1 * k as f64),
                },
            };
            obstacle(
                shapes[k % 5].clone(),
                motion,
                0.3 * k as f64,
                0.2 * (k % 4) as f64,
            )
        })
        .collect();
    // Near the path: one passed at about 0.4 m, one crossing it behind the body.
    out.push(obstacle(cuboid(0.3, 0.3), still(6.0, 1.2), 0.2, 0.0));
    out.push(obstacle(
        circle(0.2),
        MotionLaw::Linear {
            start: v(3.0, -3.0),
            velocity: v(0.0, 1.0),
        },
        0.0,
        0.0,
    ));
    out
}

/// The body's samples at 60 Hz over 6 s: a turning box on an arch of height `a` (its crest
/// at (6, a)).
fn path(a: f64) -> Vec<(f64, Kinematics)> {
    (0..=360)
        .map(|i| {
            let t = i as f64 / 60.0;
            let (x, y) = (2.0 * t, a * (PI * t / 6.0).sin());
            let vy = a * PI / 6.0 * (PI * t / 6.0).cos();
            (t, pose(x, y, 0.4 * t, (2.0, vy), 0.4))
        })
        .collect()
}

struct Judged {
    cert: Certificate,
    distances: Vec<Vec<f64>>,
    swept: Vec<Vec<f64>>,
    measured: Vec<Vec<bool>>,
    pruned: u64,
    /// The most obstacles the far index skipped at one sample.
    skipped: usize,
}

fn run(w: &World, samples: &[(f64, Kinematics)], judge: Judge) -> Judged {
    let mut judge = judge;
    let engine = vec![false; w.obstacles.len()];
    let mut out = Judged {
        cert: Certificate::default(),
        distances: Vec::new(),
        swept: Vec::new(),
        measured: Vec::new(),
        pruned: 0,
        skipped: 0,
    };
    for (t, body) in samples {
        let obs: Vec<Kinematics> = w.obstacles.iter().map(|o| o.kinematics(*t)).collect();
        judge.observe(*t, body, &obs, &engine);
        out.distances.push(judge.distances().to_vec());
        out.swept.push(judge.swept_bounds().to_vec());
        out.measured.push(judge.measured().to_vec());
        out.skipped = out.skipped.max(judge.skipped_far());
    }
    out.pruned = judge.pruned_steps();
    out.cert = judge.finish();
    out
}

fn bits(rows: &[Vec<f64>]) -> Vec<Vec<u64>> {
    rows.iter()
        .map(|r| r.iter().map(|x| x.to_bits()).collect())
        .collect()
}

/// The three judges of one world: with the broad phase, without it, and with it and far
/// distances off. The first two agree bit for bit on the certificate and on every distance and
/// step bound; the third on the certificate and on every value it measured.
fn compare(w: &World, samples: &[(f64, Kinematics)]) -> Judged {
    let pruned = run(w, samples, Judge::new(w).expect("judge"));
    let brute = run(
        w,
        samples,
        Judge::new(w).expect("judge").with_margin(f64::INFINITY),
    );
    let near = run(
        w,
        samples,
        Judge::new(w).expect("judge").with_far_distances(false),
    );
    assert_eq!(brute.pruned, 0);
    let cells = (w.obstacles.len() * (samples.len() - 1)) as u64;
    assert!(
        pruned.pruned * 10 > cells * 9,
        "{} of {cells}",
        pruned.pruned
    );
    assert_eq!(near.pruned, pruned.pruned);
    // The far index holds only still obstacles whose distances are not measured.
    assert_eq!(pruned.skipped, 0);
    // (Of the 200, the 17 still ones without spin: `k % 12 == 0`.)
    assert!(near.skipped > 8, "{}", near.skipped);
    let json = |c: &Certificate| serde_json::to_string(c).expect("serializes");
    assert_eq!(json(&pruned.cert), json(&brute.cert));
    assert_eq!(json(&near.cert), json(&brute.cert));
    assert_eq!(bits(&pruned.distances), bits(&brute.distances));
    assert_eq!(bits(&pruned.swept), bits(&brute.swept));
    let mut skipped = 0;
    for (i, row) in near.measured.iter().enumerate() {
        for (j, &m) in row.iter().enumerate() {
            if m {
                assert_eq!(
                    near.distances[i][j].to_bits(),
                    brute.distances[i][j].to_bits()
                );
            } else {
                skipped += 1;
                assert!(near.distances[i][j].is_nan() && near.swept[i][j].is_nan());
            }
        }
    }
    assert!(skipped as u64 * 10 > cells * 9, "{skipped} of {cells}");
    brute
}

/// 200 obstacles, two near the path: the body passes clear, the certificate is the brute
/// force's, and nine in ten obstacle-steps are pruned.
#[test]
fn pruning_keeps_the_certificate_and_the_trace_values() {
    let w = world(Some(cuboid(0.3, 0.15)), field(200), 6.0);
    let c = compare(&w, &path(0.0)).cert;
    assert_eq!(c.verdict, Verdict::Certified, "{c:#?}");
    assert!(c.min_clearance > 0.1 && c.min_clearance < 1.0, "{c:#?}");
    assert_eq!(c.min_clearance_obstacle, Some(200));
}

/// The negative twin: the arch's crest runs the body into the box at (6, 1.2), one obstacle
/// among 200 far ones. Both judges catch it, with the same witness.
#[test]
fn a_touch_among_many_far_obstacles_is_caught() {
    let w = world(Some(cuboid(0.3, 0.15)), field(200), 6.0);
    let c = compare(&w, &path(1.2)).cert;
    assert_eq!(c.verdict, Verdict::Violated, "{c:#?}");
    let v = c.first_violation.as_ref().expect("a touch");
    assert_eq!(v.obstacle, 200);
    assert!(c.min_clearance < 0.0);
}

/// The far index's negative twin: a still disc 9.5 m down the body's straight path is skipped
/// while far (a moving obstacle near the start keeps every minimum low), then run into; the
/// indexed judge pops it in time and gives the brute force's certificate, the touch included.
/// Its twin 1 m off the path is passed clear, with the same certificate as the brute force.
#[test]
fn an_indexed_still_disc_that_comes_near_is_caught() {
    let line: Vec<(f64, Kinematics)> = (0..=360)
        .map(|i| {
            let t = i as f64 / 60.0;
            (t, pose(2.0 * t, 0.0, 0.0, (2.0, 0.0), 0.0))
        })
        .collect();
    for (y, verdict) in [(0.0, Verdict::Violated), (1.0, Verdict::Certified)] {
        let near_start = obstacle(
            circle(0.2),
            MotionLaw::Linear {
                start: v(0.5, 0.75),
                velocity: v(0.0, 0.0),
            },
            0.0,
            0.0,
        );
        let w = world(
            Some(cuboid(0.3, 0.15)),
            vec![near_start, obstacle(circle(0.3), still(9.5, y), 0.0, 0.0)],
            6.0,
        );
        let brute = run(
            &w,
            &line,
            Judge::new(&w).expect("judge").with_margin(f64::INFINITY),
        );
        let near = run(
            &w,
            &line,
            Judge::new(&w).expect("judge").with_far_distances(false),
        );
        assert!(near.skipped > 0, "the still disc was never skipped");
        let json = |c: &Certificate| serde_json::to_string(c).expect("serializes");
        assert_eq!(json(&near.cert), json(&brute.cert));
        assert_eq!(near.cert.verdict, verdict, "{:#?}", near.cert);
        if verdict == Verdict::Violated {
            let v = near.cert.first_violation.as_ref().expect("a touch");
            assert_eq!(v.obstacle, 1);
        }
    }
}
