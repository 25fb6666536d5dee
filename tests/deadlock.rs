//! The right-hand rule (`control::deadlock`, issue #28 item 1): fleets that swap places reach
//! their targets by the deadline with no reach slack, certified by the judge, and their
//! negative twins (the same grids without the rule) deadlock.

use std::path::Path;
use vcz::report::summary::{GuaranteeStatus, Summary};
use vcz::sim::RunOptions;
use vcz::world::bodies::Fleet;

use crate::support::cli::{root, vcz_ok};
use crate::support::grid::{RIGHT_HAND, swap_grid_text};

/// The deadline the swap grids are given (s): 960 steps at 240 Hz, as `benches/swarm.rs`.
const DEADLINE: f64 = 4.0;

/// The 1,024-body world (`vcz certify` it; about 5 s of CPU).
const SWAP1024: &str = "tests/fixtures/scale/swap1024.toml";

/// The 256-body world, certified with every world by the `worlds` test binary and pinned by
/// `tests/golden.rs`.
const SWAP256: &str = "worlds/swap256.toml";

fn run(n: usize, right_hand: Option<f64>) -> Summary {
    let text = swap_grid_text(n, DEADLINE, right_hand);
    let fleet = Fleet::parse(&text, Path::new("swap.toml")).expect("the grid parses");
    vcz::sim::run_fleet(&fleet, &RunOptions::default(), None).expect("runs")
}

/// Every body reached its target at `t_f` with no slack at any sample, the judge certified
/// every body and pair, and every part of the guarantee is intact.
fn assert_certified_without_slack(s: &Summary, n: usize) {
    assert_eq!(s.body_count(), n);
    assert_eq!(s.verdict, vcz::Verdict::Certified, "{}", s.to_text());
    assert_eq!(
        s.guarantee.status,
        GuaranteeStatus::Intact,
        "{}",
        s.to_text()
    );
    assert!(s.certified(), "{:?}", s.why_not_certified());
    assert_eq!(s.slack_steps, 0);
    for b in &s.bodies {
        let one = &b.summary;
        assert!(
            one.reached && one.slack_steps == 0,
            "{}: {}",
            b.label,
            s.to_text()
        );
        assert_eq!(one.qp_failures, 0, "{}", b.label);
    }
    let pairs = s.pairs.as_ref().expect("a pair certificate");
    assert_eq!(pairs.verdict, vcz::Verdict::Certified);
}

/// The twin without the rule: the exact head-on swaps deadlock (every row's nominal and normal
/// lie on the row's line), so the shrinking reach row takes slack and voids the promise.
fn assert_deadlocked(s: &Summary) {
    assert!(s.slack_steps > 0, "{}", s.to_text());
    assert_eq!(s.guarantee.status, GuaranteeStatus::Void);
    assert!(!s.certified() || s.verdict != vcz::Verdict::Certified);
}

#[test]
fn sixteen_bodies_swap_with_the_rule_and_deadlock_without_it() {
    assert_certified_without_slack(&run(16, Some(RIGHT_HAND)), 16);
    let twin = run(16, None);
    assert_deadlocked(&twin);
    assert!(
        twin.bodies.iter().any(|b| !b.summary.reached),
        "{}",
        twin.to_text()
    );
}

#[test]
fn sixty_four_bodies_swap_with_the_rule_and_deadlock_without_it() {
    assert_certified_without_slack(&run(64, Some(RIGHT_HAND)), 64);
    assert_deadlocked(&run(64, None));
}

#[test]
fn two_hundred_fifty_six_bodies_swap_with_the_rule() {
    assert_certified_without_slack(&run(256, Some(RIGHT_HAND)), 256);
}

/// A turn of a right angle or more is refused where it is written.
#[test]
fn a_turn_of_a_right_angle_is_refused() {
    for bad in ["1.5707963267948966", "2.0", "0.0", "-0.5"] {
        let text = swap_grid_text(4, DEADLINE, Some(0.6)).replacen(
            "right_hand = 0.6",
            &format!("right_hand = {bad}"),
            1,
        );
        let e = Fleet::parse(&text, Path::new("swap.toml")).expect_err(bad);
        let m = e.to_string();
        assert!(m.contains("right_hand") && m.contains("pi/2"), "{m}");
        assert!(m.contains("swap.toml:"), "{m}");
    }
}

/// The 1,024- and 256-body world files are what the generator writes, so that they cannot
/// drift (`VCZ_BLESS=1` writes them again).
#[test]
fn the_large_grid_files_are_the_generated_grids() {
    for (n, file) in [(1024, SWAP1024), (256, SWAP256)] {
        let path = root().join(file);
        let text = swap_grid_text(n, DEADLINE, Some(RIGHT_HAND));
        if std::env::var_os("VCZ_BLESS").is_some() {
            std::fs::write(&path, &text).expect("write the grid");
        }
        let on_disk = std::fs::read_to_string(&path).expect("the grid file");
        assert!(on_disk == text, "{file} is not the generated grid");
    }
}

/// `vcz certify` on the 1,024-body world: certified, every guarantee intact (exit 0). About
/// 5 s of CPU in release: not in the default suite.
#[test]
#[ignore]
fn a_thousand_bodies_are_certified_by_vcz_certify() {
    let text = vcz_ok(&["certify", SWAP1024]);
    assert!(
        text.contains("certified") && !text.contains("void"),
        "{text}"
    );
}
