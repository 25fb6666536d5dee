//! The alternative cascade laws (`[controller.cascade]` `widening` and `feedforward`) do what
//! they claim against today's law on the same world, and change nothing when absent (the
//! golden test pins that every world's trace is today's).

use std::path::Path;
use vcz::World;

fn fixture(name: &str) -> World {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/laws")
        .join(name);
    World::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn run(w: &World) -> vcz::Summary {
    vcz::sim::run(w, &vcz::sim::RunOptions::default())
        .expect("runs")
        .summary
}

/// The saturating world at its nominal parameters, with a heavier body (3 kg) so that the
/// 40 N limit cuts the command for long.
fn heavy(name: &str) -> World {
    let mut w = fixture(name);
    if let vcz::world::PlantSpec::Rigid(r) = &mut w.plant {
        r.mass = vcz::world::values::Num(3.0);
    }
    w
}

#[test]
fn the_widening_funnel_keeps_confinement_where_the_fixed_one_loses_it() {
    let fixed = run(&heavy("saturating.toml"));
    assert!(
        fixed.confinement_lost,
        "the fixed funnel should lose it: {fixed:?}"
    );
    let widening = run(&heavy("saturating_widening.toml"));
    assert!(!widening.confinement_lost);
    assert!(widening.reached);
    assert_eq!(widening.verdict, vcz::Verdict::Certified);
    // Saturated is saturated: the law survives it, the guarantee does not claim to.
    assert!(widening.saturated_steps > 0);
    assert!(!widening.guarantee.is_intact());
}

#[test]
fn feeding_the_zone_velocity_forward_lowers_the_zone_error() {
    let plain = fixture("saturating.toml");
    let mut ff = plain.clone();
    if let Some(c) = ff.controller.cascade.as_mut() {
        c.feedforward = Some(vcz::world::values::Num(0.1));
    }
    let (a, b) = (run(&plain), run(&ff));
    assert!(
        b.max_zone_error < 0.8 * a.max_zone_error,
        "xi1 {} -> {}",
        a.max_zone_error,
        b.max_zone_error
    );
}

#[test]
fn the_laws_are_checked_like_every_key() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/laws/saturating_widening.toml"),
    )
    .expect("fixture");
    let bad = text.replace("gain = 20.0 }", "gain = 20.0, rate = 1.0 }");
    let e = World::parse(&bad, Path::new("bad.toml")).expect_err("unknown key refused");
    assert!(e.to_string().contains("unknown field `rate`"), "{e}");
    let neg = text.replace(
        "widening = { force_limit = 40.0",
        "widening = { force_limit = -40.0",
    );
    assert!(World::parse(&neg, Path::new("neg.toml")).is_err());
}
