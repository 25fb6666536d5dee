//! `--trace-distances near` (issue #28): a far obstacle's `d<j>`, `s<j>` are NaN, every other
//! cell and the certificate are those of the full trace.

use vcz::report::trace::{Distances, Trace};
use vcz::sim::{self, RunOptions};
use vcz::world::World;

use crate::support::cli::root;
use crate::support::script::{circle, obstacle, still};

/// The paper's rigid world with 24 static discs 30 m and more away.
fn crowded() -> World {
    let mut w = World::load(root().join("worlds/paper_rigid.toml")).expect("paper world");
    for k in 0..24 {
        let (x, y) = (-30.0 - 3.0 * (k % 6) as f64, -30.0 - 3.0 * (k / 6) as f64);
        w.obstacles
            .push(obstacle(circle(0.2), still(x, y), 0.0, 0.0));
    }
    w
}

fn run(w: &World, trace_distances: Distances) -> (String, Trace) {
    let options = RunOptions {
        trace_distances,
        ..RunOptions::default()
    };
    let mut trace = Trace::new(0, 0, 0);
    let s = sim::run_into(w, &options, &mut trace).expect("runs");
    let cert = serde_json::to_string(&s.certificate).expect("serializes");
    (cert, trace)
}

/// Near keeps the certificate and every cell but the far obstacles' distances, which are NaN
/// (the discs' from the third row on, the paper's obstacles while they are far); the full trace
/// has no NaN there.
#[test]
fn near_drops_only_far_distances() {
    let w = crowded();
    let ((all_cert, all), (near_cert, near)) = (run(&w, Distances::All), run(&w, Distances::Near));
    assert_eq!(near_cert, all_cert);
    assert_eq!(near.header(), all.header());
    assert_eq!(near.len(), all.len());
    let header = all.header();
    let numeric: Vec<&String> = header
        .iter()
        .filter(|h| !h.starts_with("qp_s") && !h.starts_with("qp_p"))
        .collect();
    let distance = |name: &str| {
        let rest = name.strip_prefix('d').or_else(|| name.strip_prefix('s'));
        rest.is_some_and(|r| r.parse::<usize>().is_ok())
    };
    let (mut dropped, mut disc_cells) = (0, 0);
    for i in 0..all.len() {
        for (c, name) in numeric.iter().enumerate() {
            let (a, b) = (all.row(i)[c], near.row(i)[c]);
            if distance(name) && b.is_nan() && !a.is_nan() {
                dropped += 1;
            } else {
                assert_eq!(a.to_bits(), b.to_bits(), "row {i} {name}");
            }
            let disc = distance(name) && name[1..].parse::<usize>().is_ok_and(|j| j >= 2);
            // The first two rows measure everything (no step yet, then no step bound yet).
            if disc && i > 1 {
                disc_cells += 1;
                assert!(b.is_nan(), "row {i} {name}: a far disc measured");
            }
        }
    }
    assert!(
        dropped >= disc_cells && disc_cells > 0,
        "{dropped} {disc_cells}"
    );
}
