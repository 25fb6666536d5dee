//! The pre-flight warnings (`vcz check`) predict failures before the run, and the README's
//! example world is certified as printed.
//!
//! Each warning has a twin: the same world with the stated remedy, which is silent and runs.

use std::path::Path;
use vcz::World;
use vcz::world::preflight::{self, DETOUR, FORCE_BUDGET, GAIN_WINDOW, RATE, SAMPLING_MARGIN};

use crate::support::cli;

/// The README's "Writing a world" TOML block, as printed.
fn readme_world() -> String {
    let readme = std::fs::read_to_string(cli::root().join("README.md")).expect("README.md");
    let from = readme
        .find("## Writing a world")
        .expect("README has a \"Writing a world\" section");
    let rest = &readme[from..];
    let start = rest.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let len = rest[start..].find("```").expect("the block ends");
    rest[start..start + len].to_string()
}

fn parse(text: &str) -> World {
    World::parse(text, Path::new("test.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn rules(w: &World) -> Vec<&'static str> {
    preflight::warnings(w).into_iter().map(|w| w.rule).collect()
}

fn certified(w: &World) -> bool {
    let r = vcz::sim::run(w, &vcz::sim::RunOptions::default()).expect("runs");
    vcz::check_certified(&r.summary).is_ok()
}

fn replace(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "`{from}` not in the world");
    text.replace(from, to)
}

#[test]
fn the_readme_world_is_admissible_silent_and_certified() {
    let w = parse(&readme_world());
    assert_eq!(vcz::world::assumptions::check(&w), vec![]);
    assert_eq!(preflight::warnings(&w), vec![]);
    let r = vcz::sim::run(&w, &vcz::sim::RunOptions::default()).expect("runs");
    vcz::check_certified(&r.summary).unwrap_or_else(|e| panic!("README world: {e}"));
}

#[test]
fn a_weak_actuator_is_warned_and_fails() {
    let text = replace(&readme_world(), "force_limit = 80.0", "force_limit = 30.0");
    let w = parse(&text);
    assert!(vcz::world::assumptions::check(&w).is_empty());
    assert_eq!(rules(&w), vec![FORCE_BUDGET]);
    let message = preflight::warnings(&w)[0].message.clone();
    assert!(message.contains("raise force_limit"), "{message}");
    assert!(
        !certified(&w),
        "the warning predicted a failure that did not come"
    );
}

#[test]
fn a_narrow_zone_is_warned_and_fails() {
    let text = replace(&readme_world(), "zone_radius = 0.3 ", "zone_radius = 0.1 ");
    let w = parse(&text);
    assert!(vcz::world::assumptions::check(&w).is_empty());
    assert!(rules(&w).contains(&FORCE_BUDGET), "{:?}", rules(&w));
    assert!(!certified(&w));
}

/// A rigid world with two static discs at `x = 6` whose balls leave `excess` more than the
/// zone needs (Assumption 2.2 holds with any `excess >= 0`).
fn gap_world(excess: f64) -> World {
    let base = readme_world();
    let cut = base.find("[[obstacles]]").expect("obstacles");
    let end = base.find("[target]").expect("target");
    // r_c = 0.3, R_a = 0.2, discs of 0.5: the centres must be 2 (0.3 + 0.2 + 0.5) apart.
    let y = 1.0 + excess / 2.0;
    let discs = format!(
        "[[obstacles]]\nname = \"upper\"\nshape = {{ type = \"circle\", radius = 0.5 }}\n\
         motion = {{ type = \"static\", position = [6.0, {y}] }}\n\n\
         [[obstacles]]\nname = \"lower\"\nshape = {{ type = \"circle\", radius = 0.5 }}\n\
         motion = {{ type = \"static\", position = [6.0, {}] }}\n\n",
        -y
    );
    parse(&format!("{}{discs}{}", &base[..cut], &base[end..]))
}

#[test]
fn a_gap_that_fits_only_without_the_sampling_inflation_is_warned() {
    let tight = gap_world(0.001);
    assert!(vcz::world::assumptions::check(&tight).is_empty());
    let w = preflight::warnings(&tight);
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].rule, SAMPLING_MARGIN);
    assert!(w[0].message.contains("upper") && w[0].message.contains("lower"));
    // The controller grows each ball by (1.5 m/s) (1 ms) / 2: 1.5 mm in all, so 2 mm is enough.
    assert_eq!(preflight::warnings(&gap_world(0.002)), vec![]);
}

/// `worlds/misaligned.toml` with the actuator rotated by `deg` degrees (equal gains), at `dt`.
fn rotated(deg: f64, dt: Option<f64>) -> World {
    let mut out = cli::rotated_misaligned(deg);
    if let Some(dt) = dt {
        out = replace(
            &out,
            "horizon = 12.0\n",
            &format!("horizon = 12.0\ndt = {dt}\n"),
        );
    }
    parse(&out)
}

#[test]
fn a_misaligned_actuator_needs_the_rate_and_the_check_says_so() {
    let slow = rotated(80.0, None);
    assert!(vcz::world::assumptions::check(&slow).is_empty());
    assert!(
        !rules(&slow).is_empty(),
        "no warning at 80 degrees and 240 Hz"
    );
    assert!(
        rules(&slow).iter().all(|r| *r == GAIN_WINDOW),
        "{:?}",
        rules(&slow)
    );
    assert!(!certified(&slow), "predicted to fail at 240 Hz");
    let fast = rotated(80.0, Some(0.001));
    assert_eq!(preflight::warnings(&fast), vec![]);
    assert!(certified(&fast), "predicted to hold at 1 ms");
}

#[test]
fn the_rotation_narrows_the_window_by_its_cosine() {
    let r = |deg: f64| {
        let a: f64 = deg.to_radians();
        preflight::reach(&nalgebra::Matrix2::new(a.cos(), -a.sin(), a.sin(), a.cos()))
    };
    assert!((r(0.0) - 1.0).abs() < 1e-12);
    assert!((r(60.0) - 0.5).abs() < 1e-12);
    assert!(r(95.0) <= 0.0);
}

#[test]
fn every_world_is_silent_or_explains_its_warning() {
    for p in cli::worlds() {
        // A multi-body world's bodies are each one world, with its description.
        let each = vcz::world::bodies::Fleet::load(&p)
            .expect("world loads")
            .bodies;
        for w in each {
            let warnings = preflight::warnings(&w);
            assert!(
                warnings.is_empty() || w.description.contains("warns"),
                "{}: warnings its description does not explain: {warnings:?}",
                p.display()
            );
        }
    }
}

#[test]
fn strict_check_refuses_warnings_and_plain_check_does_not() {
    let dir = cli::tmp("preflight-strict");
    let path = dir.join("weak.toml");
    let text = replace(&readme_world(), "force_limit = 80.0", "force_limit = 30.0");
    std::fs::write(&path, text).expect("scratch world");
    let plain = cli::vcz(&["check", cli::s(&path)]);
    assert_eq!(cli::code(&plain), 0, "{}", cli::stderr(&plain));
    let out = String::from_utf8_lossy(&plain.stdout).into_owned();
    assert!(out.contains("warning: force budget"), "{out}");
    let strict = cli::vcz(&["check", "--strict", cli::s(&path)]);
    assert_eq!(cli::code(&strict), 1);
    let ok = cli::vcz(&["check", "--strict", "worlds/paper.toml"]);
    assert_eq!(cli::code(&ok), 0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Two doors in a row, the default reach start radius: `vcz check` warns before the run that
/// the reach ball catches the zone on its way, with the start radius that holds, and the run
/// does take reach slack. The twin in `worlds/` has a larger `reach_radius_start`: silent,
/// and certified with its guarantee intact.
#[test]
fn a_detour_the_reach_ball_cannot_wait_for_is_warned_and_takes_slack() {
    let tight = World::load(cli::root().join("tests/fixtures/worlds/two_doors.toml")).expect("w");
    let fixed = World::load(cli::root().join("worlds/two_doors.toml")).expect("twin");
    let w = preflight::warnings(&tight);
    assert_eq!(rules(&tight), vec![DETOUR], "{w:?}");
    let m = &w[0].message;
    assert!(m.contains("reach_radius_start to at least 14.6"), "{m}");
    assert!(m.contains("m against 10.40 m straight"), "{m}");
    let run = vcz::sim::run(&tight, &vcz::sim::RunOptions::default()).expect("runs");
    assert!(run.summary.slack_steps > 0, "the warned run takes slack");
    assert!(!certified(&tight));
    assert!(
        rules(&fixed).is_empty(),
        "{:?}",
        preflight::warnings(&fixed)
    );
    assert!(certified(&fixed));
    // The CLI says so before anything runs.
    let out = cli::vcz(&["check", "tests/fixtures/worlds/two_doors.toml"]);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(text.contains("warning: detour:"), "{text}");
}

/// The same room with the fence and the partition taken away is a straight way: silent at
/// the default start radius (the warning is about the way, not the distance).
#[test]
fn a_straight_way_is_not_a_detour() {
    let text = std::fs::read_to_string(cli::root().join("tests/fixtures/worlds/two_doors.toml"))
        .expect("fixture");
    let from = text.find("[[obstacles]]").expect("obstacles");
    let to = text.find("[target]").expect("target");
    let open = format!("{}{}", &text[..from], &text[to..]);
    assert!(rules(&parse(&open)).is_empty());
}

/// The detour warning against runs over a sweep of the two-door room: the horizon (16 and
/// 20 s) by the reach start radius (the default 10.7, 12, 14, 16, 18, 22 m). Prints the
/// table the README quotes; asserts what it claims there: no warned case is certified, and at
/// 20 s the warning and the outcome agree in every case.
#[test]
#[ignore = "twelve runs of the two-door room: cargo test --release --test integration preflight:: -- --ignored --nocapture"]
fn the_detour_warning_against_a_sweep_of_the_two_door_room() {
    let text = std::fs::read_to_string(cli::root().join("tests/fixtures/worlds/two_doors.toml"))
        .expect("fixture");
    let mut table = String::from("| horizon | reach_radius_start | detour warning | outcome |\n");
    table.push_str("|---|---|---|---|\n");
    for horizon in [16.0, 20.0] {
        for r0 in [
            None,
            Some(12.0),
            Some(14.0),
            Some(16.0),
            Some(18.0),
            Some(22.0),
        ] {
            let mut t = replace(&text, "horizon = 20.0", &format!("horizon = {horizon:.1}"));
            if let Some(r) = r0 {
                t = replace(
                    &t,
                    "alpha_avoid = 3.0\n",
                    &format!("alpha_avoid = 3.0\nreach_radius_start = {r:.1}\n"),
                );
            }
            let w = parse(&t);
            let warned = rules(&w).contains(&DETOUR);
            let run = vcz::sim::run(&w, &vcz::sim::RunOptions::default()).expect("runs");
            let ok = vcz::check_certified(&run.summary).is_ok();
            assert!(!(warned && ok), "a false alarm at {horizon} s, {r0:?}");
            if horizon == 20.0 {
                assert_eq!(
                    warned, !ok,
                    "the warning and the run disagree at 20 s, {r0:?}"
                );
            }
            let start = r0.map_or("default".to_string(), |r| format!("{r:.0}"));
            let outcome = if ok {
                "certified".to_string()
            } else {
                format!(
                    "not certified, slack at {} samples",
                    run.summary.slack_steps
                )
            };
            let said = if warned { "warns" } else { "silent" };
            table.push_str(&format!(
                "| {horizon:.0} s | {start} | {said} | {outcome} |\n"
            ));
        }
    }
    println!("{table}");
}

/// A first-order world for the rate rule: `g = diag(2, 1)` (`g_min = 1`, `g_max = 2`), `f = (0,
/// 0.1 x2)`, no obstacle. The pre-flight region is the target's square of half-width
/// `max(r_r0, |x0 - b_R|) + r_c = 5`, so `f_bar = 0.1 * 5 = 0.5` and `D = f_bar + c_bar = 0.5 +
/// 1.5 = 2`.
fn rate_world(dt: f64) -> World {
    parse(&format!(
        r#"name = "rate"
horizon = 10.0
dt = {dt:?}

[plant]
kind = "ode"
x0 = [0.0, 0.0]
f = ["0", "0.1*x2"]
g = [[2.0, 0.0], [0.0, 1.0]]

[target]
center = [4.0, 0.0]
radius = 1.0

[controller]
zone_radius = 0.5
gain = 5.0
reach_radius_start = 4.5
reach_radius_end = 0.4
nominal = {{ gain = 1.0, max_speed = 1.5 }}
"#
    ))
}

/// Mutation survivors (issue #23, `preflight/mod.rs` `rate_bound` and `sup_over_region`): the
/// rate rule `h D <= 0.9 r_c g_min / g_max` with its numbers worked by hand (`h_max = 0.9 *
/// 0.5 * 1 / (2 * 2) = 0.1125 s`; at `dt = 0.25` one step's change is `0.25 * 2 = 0.5 m`
/// against room `0.9 * 0.5 / 2 = 0.225 m`), and its twin inside the bound is free of it.
#[test]
fn a_step_past_the_rate_bound_is_warned_with_its_numbers() {
    let long = preflight::warnings(&rate_world(0.25));
    let rate: Vec<_> = long.iter().filter(|w| w.rule == RATE).collect();
    assert_eq!(rate.len(), 1, "{long:?}");
    let m = &rate[0].message;
    for words in [
        "at dt = 2.500e-1 s no gain keeps the zone",
        "one step (0.500 m)",
        "0.9 r_c g_min/g_max = 0.225 m",
        "use dt <= 1.125e-1 s",
    ] {
        assert!(m.contains(words), "`{words}` not in: {m}");
    }
    assert!(
        !rules(&rate_world(0.1)).contains(&RATE),
        "dt = 0.1 s is inside the bound"
    );
}

/// Mutation survivor (issue #23, `preflight/detour.rs`): a reach ball that starts exactly on
/// the start (`r_r0 = |x(0) - b_R|` to the last bit, which the reach-start rule allows) still
/// gets the detour check: the two-door room (10.40 m straight, a longer way round the fence)
/// with `reach_radius_start` written as that distance, round-tripped through `{:?}`.
#[test]
fn a_reach_ball_starting_on_the_start_is_checked_for_a_detour() {
    let text = std::fs::read_to_string(cli::root().join("tests/fixtures/worlds/two_doors.toml"))
        .expect("fixture");
    let straight = (parse(&text).start() - parse(&text).target_center()).norm();
    let text = replace(
        &text,
        "zone_radius = 0.3\n",
        &format!("zone_radius = 0.3\nreach_radius_start = {straight:?}\n"),
    );
    let w = parse(&text);
    assert_eq!(w.schedule().reach_start, straight);
    assert!(vcz::world::assumptions::check(&w).is_empty());
    let warned = preflight::warnings(&w);
    assert_eq!(rules(&w), vec![DETOUR], "{warned:?}");
    assert!(
        warned[0].message.contains("against 10.40 m straight"),
        "{warned:?}"
    );
}
