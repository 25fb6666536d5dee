//! Assumption checks that scale (issue #11): the separation check's broad phase finds exactly
//! the violations of sampling every pair, and `check` on 2,000 small static discs (once about
//! 20 minutes) finishes in seconds.

use crate::support::crowds::{disc_grid, random_crowd};
use std::time::{Duration, Instant};
use vcz::world::assumptions::{self, SEPARATION, separation_violations};

#[test]
fn the_broad_phase_finds_exactly_the_violations_of_every_pair() {
    let (mut some, mut none) = (0, 0);
    for seed in 0..40 {
        let w = random_crowd(seed, 12 + (seed as usize % 4) * 10);
        let pruned = separation_violations(&w, true);
        let every = separation_violations(&w, false);
        assert_eq!(pruned, every, "seed {seed}");
        let n = w.obstacles.len();
        // Crowds where some pairs are too close, and some far apart: the pruning is exercised.
        some += usize::from(!every.is_empty());
        none += usize::from(every.len() < n * (n - 1) / 2);
    }
    assert!(
        some >= 30 && none >= 30,
        "{some} crowds with violations, {none} with some clear pairs"
    );
}

#[test]
fn static_discs_close_together_are_all_reported() {
    // Spacing 1.0 < 2 r_c + 2 r = 1.1: each of the 40 grid neighbours is a violation.
    let w = disc_grid(25, 1.0);
    let v = separation_violations(&w, true);
    assert_eq!(v, separation_violations(&w, false));
    assert_eq!(v.len(), 40);
    assert!(
        v.iter()
            .all(|v| v.rule == SEPARATION && v.message.contains("at t = 0.000"))
    );
}

#[test]
fn check_on_two_thousand_static_discs_takes_seconds() {
    let w = disc_grid(2_000, 1.2);
    let t0 = Instant::now();
    let v = assumptions::check(&w);
    let took = t0.elapsed();
    assert!(v.iter().all(|v| v.rule != SEPARATION), "{v:?}");
    assert!(took < Duration::from_secs(5), "check took {took:?}");
}
