//! The controller-side broad phase (`src/control/broad.rs`, issue #28): a peer row it leaves
//! out holds at every input in the zone speed limit's box (checked against every row on random
//! crowds, with an understated reach as the negative twin), the QP answers what it answered with
//! every peer's row, and a dense crossing still certifies.

use nalgebra::{Matrix2, Vector2};
use std::path::Path;
use vcz::certify::Verdict;
use vcz::control::barrier::ReachSchedule;
use vcz::control::broad::{Near, PeerReach, keeps, kept_bound, reach, seen_at};
use vcz::control::confine::FirstOrder;
use vcz::control::peers::{PeerRule, PeerZone, peer_row};
use vcz::control::qp::{QpConfig, QpSolver};
use vcz::control::vcz::{Confinement, VczConfig, VczController};
use vcz::control::{Controller, Observation, PeerView, QpPath};
use vcz::sim::RunOptions;
use vcz::world::bodies::{Communication, Fleet};

use crate::support::grid::grid_text;

/// xorshift: the same cases every run, no crate.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

const PERIOD: f64 = 1.0 / 240.0;

/// One random crowd: zones (centres at least their radii apart), each body's reach.
struct Crowd {
    zones: Vec<PeerZone>,
    own: Vec<f64>,
    /// `(alpha, u_max)` of each body.
    gains: Vec<(f64, f64)>,
}

fn crowd(rng: &mut Rng, n: usize, side: f64) -> Crowd {
    let mut zones: Vec<PeerZone> = Vec::new();
    while zones.len() < n {
        let radius = rng.range(0.2, 0.7);
        let center = Vector2::new(rng.range(0.0, side), rng.range(0.0, side));
        if zones
            .iter()
            .all(|z| (z.center - center).norm() > z.radius + radius)
        {
            let velocity = Vector2::new(rng.range(-1.5, 1.5), rng.range(-1.5, 1.5));
            zones.push(PeerZone {
                center,
                velocity,
                radius,
            });
        }
    }
    let own = zones.iter().map(|z| z.radius).collect();
    let gains = (0..n)
        .map(|_| (rng.range(0.5, 5.0), rng.range(0.3, 3.0)))
        .collect();
    Crowd { zones, own, gains }
}

/// Body `i`'s zone centre now: its published centre stepped by its input (as the controller
/// steps it).
fn center(c: &Crowd, i: usize) -> Vector2<f64> {
    c.zones[i].center + c.zones[i].velocity * PERIOD
}

/// Each body's stated reach, shrunk by `understate` (1: the sound one).
fn reaches(c: &Crowd, understate: f64) -> Vec<Option<PeerReach>> {
    (0..c.zones.len())
        .map(|i| {
            let (alpha, m) = c.gains[i];
            Some(PeerReach {
                center: center(c, i),
                reach: reach(alpha, m) * understate,
                period: PERIOD,
            })
        })
        .collect()
}

/// Left-out rows that some input in the box `|u_k| <= u_max` violates, over every body.
fn binding_left_out(c: &Crowd, near: &Near, rule: PeerRule) -> usize {
    let mut bad = 0;
    for i in 0..c.zones.len() {
        let kept = near.of(i).expect("every body states its reach");
        assert!(kept.windows(2).all(|w| w[0] < w[1]), "file order");
        assert!(!kept.contains(&(i as u32)), "never itself");
        let (alpha, m) = c.gains[i];
        for (j, z) in c.zones.iter().enumerate() {
            if j == i || kept.contains(&(j as u32)) {
                continue;
            }
            let row = peer_row(center(c, i), c.own[i], z, PERIOD, alpha, rule);
            // The row's least value over the box is at a corner.
            let least = row.offset - (row.coef.x.abs() + row.coef.y.abs()) * m;
            bad += usize::from(least.is_nan() || least <= 0.0);
        }
    }
    bad
}

#[test]
fn a_peer_row_left_out_holds_at_every_input_of_the_box() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut near = Near::default();
    let (mut kept, mut pairs) = (0, 0);
    for case in 0..200 {
        let n = 2 + case % 60;
        let c = crowd(&mut rng, n, 4.0 + 0.4 * n as f64);
        for rule in [PeerRule::Reciprocal, PeerRule::Static] {
            near.update(&c.zones, &c.own, &reaches(&c, 1.0), (PERIOD, rule));
            assert_eq!(binding_left_out(&c, &near, rule), 0, "case {case} {rule:?}");
            kept += near.kept();
            pairs += n * (n - 1);
        }
    }
    // It does leave rows out (else the test proves nothing).
    assert!(kept * 2 < pairs, "kept {kept} of {pairs}");
}

#[test]
fn an_understated_reach_is_caught_leaving_out_a_row_that_binds() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut near = Near::default();
    let mut bad = 0;
    for case in 0..50 {
        let c = crowd(&mut rng, 2 + case % 60, 4.0 + 0.4 * (2 + case % 60) as f64);
        near.update(
            &c.zones,
            &c.own,
            &reaches(&c, 0.5),
            (PERIOD, PeerRule::Reciprocal),
        );
        bad += binding_left_out(&c, &near, PeerRule::Reciprocal);
    }
    assert!(bad > 0, "half the reach must leave out binding rows");
}

/// The grid visits every zone the exact test keeps: each body's list is exactly the brute
/// force's, on crowds square, spread thin along a line, and far from the origin.
#[test]
fn the_grid_keeps_exactly_what_the_test_keeps_over_every_pair() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut near = Near::default();
    for case in 0..120 {
        let n = 2 + case % 80;
        let mut c = crowd(&mut rng, n, 4.0 + 0.4 * n as f64);
        for z in &mut c.zones {
            match case % 3 {
                1 => z.center.y *= 1e-3,
                2 => z.center += Vector2::new(-3.0e5, 7.0e5),
                _ => {}
            }
        }
        let rs = reaches(&c, 1.0);
        for rule in [PeerRule::Reciprocal, PeerRule::Static] {
            near.update(&c.zones, &c.own, &rs, (PERIOD, rule));
            for (i, r) in rs.iter().enumerate() {
                let r = r.expect("a reach");
                let brute: Vec<u32> = (0..n)
                    .filter(|&j| {
                        let p = seen_at(&c.zones[j], PERIOD, rule).0;
                        j != i && keeps(&r, c.own[i], c.zones[j].radius, p)
                    })
                    .map(|j| j as u32)
                    .collect();
                assert_eq!(
                    near.of(i),
                    Some(&brute[..]),
                    "case {case} body {i} {rule:?}"
                );
            }
        }
    }
}

#[test]
fn zones_that_are_not_finite_or_bodies_without_a_reach_keep_every_row() {
    let mut rng = Rng(7);
    let mut c = crowd(&mut rng, 30, 40.0);
    c.zones[3].center.x = f64::NAN;
    let mut r = reaches(&c, 1.0);
    r[5] = None;
    let mut near = Near::default();
    near.update(&c.zones, &c.own, &r, (PERIOD, PeerRule::Reciprocal));
    assert!(near.of(5).is_none(), "no reach: every zone");
    for i in (0..30).filter(|&i| i != 3 && i != 5) {
        assert!(
            near.of(i).expect("a list").contains(&3),
            "body {i} keeps the NaN zone"
        );
    }
}

fn controller(c: &Crowd, i: usize) -> VczController {
    let (alpha, m) = c.gains[i];
    let config = VczConfig {
        zone_radius: c.own[i],
        target: Vector2::new(50.0, 50.0),
        reach: ReachSchedule {
            start: 200.0,
            end: 100.0,
            horizon: 10.0,
        },
        alpha_avoid: alpha,
        alpha_reach: 1.0,
        nominal: Some((1.0, 2.0 * m)),
        right_hand: None,
        period: PERIOD,
        confinement: Confinement::FirstOrder(FirstOrder {
            gain: 1.0,
            zone_radius: c.own[i],
        }),
    };
    let qp = QpConfig {
        cost: Matrix2::identity(),
        slack_penalty: 1e6,
        speed_limit: Some(m),
        solver: QpSolver::Auto,
    };
    VczController::new(config, qp, 0, center(c, i))
        .and_then(|v| v.with_peers(c.zones.len() - 1))
        .expect("controller")
}

#[test]
fn the_qp_answers_with_the_near_rows_what_it_answers_with_every_row() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut near = Near::default();
    let (mut same, mut constrained) = (0, 0);
    for case in 0..40 {
        let n = 10 + case % 30;
        let c = crowd(&mut rng, n, 1.5 * n as f64);
        let rule = PeerRule::Reciprocal;
        near.update(&c.zones, &c.own, &reaches(&c, 1.0), (PERIOD, rule));
        for i in 0..n {
            let view = |near| PeerView {
                zones: &c.zones,
                index: i,
                near,
                own: c.own[i],
                rule,
            };
            let obs = |peers| Observation {
                t: 0.0,
                position: center(&c, i),
                velocity: Vector2::zeros(),
                spin: 0.0,
                obstacles: &[],
                rewritten: None,
                poses: &[],
                peers,
            };
            let (mut p, mut w) = (controller(&c, i), controller(&c, i));
            let pruned = p.act(&obs(view(near.of(i))));
            let whole = w.act(&obs(view(None)));
            let (a, b) = (pruned.zone_velocity, whole.zone_velocity);
            constrained += usize::from(whole.qp_path != QpPath::Unconstrained);
            // The screen (more than 16 rows) sums its working set in its own order, and
            // clarabel answers to its tolerance; the exact path on both sides, bit for bit.
            let screened = w.qp().screen_stats().samples + p.qp().screen_stats().samples > 0;
            let tolerance = match whole.qp_path {
                QpPath::Clarabel => 1e-6,
                _ if screened => 1e-12,
                _ => 0.0,
            };
            assert!(
                (a - b).norm() <= tolerance * (1.0 + b.norm()),
                "case {case} body {i}: {a} vs {b}"
            );
            assert_eq!(pruned.qp_status, whole.qp_status, "case {case} body {i}");
            same += usize::from(tolerance == 0.0 && whole.qp_path == QpPath::Exact);
        }
    }
    assert!(
        constrained > 50,
        "rows must bind in some samples: {constrained}"
    );
    assert!(same > 0, "some answers compared bit for bit");
}

fn grid_run(n: usize, communication: Communication) -> vcz::report::summary::Summary {
    let mut fleet = Fleet::parse(&grid_text(n, 2400), Path::new("grid.toml")).expect("parses");
    fleet.communication = communication;
    vcz::sim::run_fleet(&fleet, &RunOptions::default(), None).expect("runs")
}

/// 16 discs on a 2 m grid, every row's pairs swapping places (10 s at 240 Hz): certified, the
/// zones never closer than their radii. Its twin without communication comes within 3 cm.
#[test]
fn a_dense_crossing_still_certifies_and_its_twin_without_communication_does_not_keep_apart() {
    let on = grid_run(16, Communication::On);
    assert_eq!(
        on.verdict,
        Verdict::Certified,
        "{:?}",
        on.why_not_certified()
    );
    let gap = |s: &vcz::report::summary::Summary| s.pairs.as_ref().map(|p| p.min_clearance);
    assert!(gap(&on).is_some_and(|g| g > 0.7), "{:?}", gap(&on));
    let off = grid_run(16, Communication::Off);
    assert!(gap(&off).is_some_and(|g| g < 0.1), "{:?}", gap(&off));
}

/// The limit's bound (`kept_bound`, a packing of disjoint zones) is never below what the broad
/// phase keeps while the zones are apart; halved, it is.
#[test]
fn the_broad_phase_keeps_no_more_peers_than_the_limits_bound() {
    let mut rng = Rng(0x51_7cc1_b727_220a);
    let mut near = Near::default();
    let (mut most, mut over_half) = (0, 0);
    for case in 0..60 {
        let n = 20 + case;
        // Dense crowds: the bound is reached where zones pack.
        let c = crowd(&mut rng, n, 0.9 * (n as f64).sqrt());
        let r_min = c.own.iter().copied().fold(f64::INFINITY, f64::min);
        let r_max = c.own.iter().copied().fold(0.0, f64::max);
        near.update(
            &c.zones,
            &c.own,
            &reaches(&c, 1.0),
            (PERIOD, PeerRule::Static),
        );
        for i in 0..n {
            let kept = near.of(i).expect("a list").len();
            let (alpha, m) = c.gains[i];
            let bound = kept_bound(c.own[i], reach(alpha, m), (r_min, r_max), n - 1);
            assert!(kept <= bound, "case {case} body {i}: {kept} > {bound}");
            most = most.max(kept);
            over_half += usize::from(kept > bound / 2);
        }
    }
    assert!(
        most > 10 && over_half > 0,
        "dense enough to test: {most}, {over_half}"
    );
}

/// One QP reused over samples of 3 to 40 avoid rows (grown, shrunk, grown again: clarabel then
/// sees its rows padded with vacuous ones, the screen its scratch grown) answers as a QP built
/// for each sample's size: the same status, the same input to clarabel's tolerance (bit for bit
/// on the exact path).
#[test]
fn a_qp_that_grows_and_shrinks_answers_as_one_built_for_each_size() {
    use vcz::control::qp::{CbfQp, Constraint};
    let mut rng = Rng(0xd1b5_4a32_d192_ed03);
    for solver in [QpSolver::Clarabel, QpSolver::Auto] {
        let config = QpConfig {
            cost: Matrix2::identity(),
            slack_penalty: 1e4,
            speed_limit: Some(2.0),
            solver,
        };
        let mut reused = CbfQp::new(0, config).expect("solver");
        let (mut padded, mut constrained) = (0, 0);
        for size in [3, 10, 4, 25, 7, 40, 12, 1, 40, 18] {
            let avoid: Vec<Constraint> = (0..size)
                .map(|_| {
                    let a = rng.range(0.0, std::f64::consts::TAU);
                    Constraint {
                        coef: Vector2::new(a.cos(), a.sin()),
                        offset: rng.range(-0.5, 3.0),
                    }
                })
                .collect();
            let reach = Constraint::vacuous();
            let nominal = Vector2::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
            let mut fresh = CbfQp::new(size, config).expect("solver");
            let a = reused.solve(&avoid, &reach, nominal, Vector2::zeros());
            let b = fresh.solve(&avoid, &reach, nominal, Vector2::zeros());
            assert_eq!(a.status, b.status, "{solver:?} {size} rows");
            let tolerance = if b.path == QpPath::Clarabel {
                1e-6
            } else {
                0.0
            };
            assert!(
                (a.input - b.input).norm() <= tolerance * (1.0 + b.input.norm()),
                "{solver:?} {size} rows: {} vs {}",
                a.input,
                b.input
            );
            padded += usize::from(b.path == QpPath::Clarabel && size < 40);
            constrained += usize::from(b.path != QpPath::Unconstrained);
        }
        assert!(constrained > 5, "{solver:?}: rows must bind");
        if solver == QpSolver::Clarabel {
            assert!(padded > 0, "clarabel must meet padded rows");
        }
    }
}
