//! One failing world per assumption check, asserting the words and numbers of its message,
//! and a twin that passes (issue #17). Fixtures: `tests/fixtures/assumptions/`; each world's
//! description says which number breaks which rule. Expected numbers are computed here from
//! the world's own numbers (positions, radii, velocities), formatted the way the message
//! does, so a wrong formula in the check changes the text and fails the test.

use std::path::PathBuf;
use std::process::Command;
use vcz::world::assumptions::{self, Violation};
use vcz::world::rigid::GainMatrix;
use vcz::world::values::Num;
use vcz::world::{PlantSpec, World};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/assumptions")
        .join(format!("{name}.toml"))
}

fn load(name: &str) -> World {
    World::load(fixture(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn rules(v: &[Violation]) -> Vec<&'static str> {
    v.iter().map(|x| x.rule).collect()
}

/// The single violation of `world`, which must be `rule`.
fn only(world: &World, rule: &str) -> String {
    let v = assumptions::check(world);
    assert_eq!(rules(&v), [rule], "{:#?}", v);
    v[0].message.clone()
}

fn admissible(name: &str) {
    let v = assumptions::check(&load(name));
    assert!(v.is_empty(), "{name} should be admissible: {v:#?}");
}

fn has(message: &str, words: &[&str]) {
    for w in words {
        assert!(message.contains(w), "missing {w:?} in {message:?}");
    }
}

fn radius(world: &World, j: usize) -> f64 {
    world.obstacles[j].shape.bounding_ball().1
}

#[test]
fn the_bases_are_admissible() {
    admissible("admissible_ode");
    admissible("admissible_rigid");
}

#[test]
fn separation() {
    let w = load("separation");
    let msg = only(&w, assumptions::SEPARATION);
    let tf = w.horizon.0;
    // The lower obstacle rises at constant speed, so the gap is smallest at t_f.
    let gap =
        (w.obstacles[0].kinematics(tf).position - w.obstacles[1].kinematics(tf).position).norm();
    let need = 2.0 * w.controller.zone_radius.0 + radius(&w, 0) + radius(&w, 1);
    assert!(gap < need);
    has(
        &msg,
        &[
            "obstacles upper and lower",
            &format!("within {gap:.4} of each other at t = {tf:.3}"),
            &format!("needs {need:.4} (2 r_c + both bounding radii)"),
        ],
    );
    admissible("separation_ok");
}

#[test]
fn free_target() {
    let w = load("free_target");
    let msg = only(&w, assumptions::FREE_TARGET);
    let tf = w.horizon.0;
    let d = (w.obstacles[1].kinematics(tf).position - w.target_center()).norm();
    let need = radius(&w, 1) + w.target.radius.0;
    assert!(d < need);
    has(
        &msg,
        &[
            &format!("obstacle mover overlaps the target at t_f = {tf}"),
            &format!("{d:.4} from the target center, less than {need:.4}"),
        ],
    );
    admissible("free_target_ok");
}

#[test]
fn zone_in_target() {
    let w = load("zone_in_target");
    let msg = only(&w, assumptions::ZONE_IN_TARGET);
    let (rc, rr) = (w.controller.zone_radius.0, w.target.radius.0);
    assert!(rc >= rr);
    has(
        &msg,
        &[&format!(
            "the zone radius {rc:.4} is not smaller than the target radius {rr:.4}"
        )],
    );
    admissible("zone_in_target_ok");
}

#[test]
fn reach_end() {
    let w = load("reach_end");
    let msg = only(&w, assumptions::REACH_END);
    let end = w.controller.reach_radius_end.unwrap().0;
    let room = w.target.radius.0 - w.controller.zone_radius.0;
    has(
        &msg,
        &[&format!(
            "reach_radius_end {end:.4} exceeds r_R - r_c = {room:.4}, so the zone could end outside the target"
        )],
    );
    // The twin sits on the boundary r_rf = r_R - r_c, which is allowed.
    let ok = load("reach_end_ok");
    assert_eq!(ok.controller.reach_radius_end.unwrap().0, room);
    admissible("reach_end_ok");
}

#[test]
fn initial_zone() {
    let w = load("initial_zone");
    let msg = only(&w, assumptions::INITIAL_ZONE);
    let d = (w.start() - w.obstacles[0].kinematics(0.0).position).norm();
    let need = radius(&w, 0) + w.controller.zone_radius.0;
    assert!(d < need);
    has(
        &msg,
        &[
            "the initial zone around x(0) = (0.000, 0.000) overlaps obstacle rock",
            &format!("center distance {d:.4} < {need:.4} (its bounding radius plus r_c)"),
        ],
    );
    // A point body: no "plus the body radius".
    assert!(!msg.contains("body radius"), "{msg}");
    admissible("initial_zone_ok");
}

/// A body overlapping an obstacle always has its zone overlapping it too (the zone is the
/// body's bounding ball grown by r_c), so `BODY_CLEAR` comes with `INITIAL_ZONE`; the twin
/// with only the zone overlapping shows the two are separate checks.
#[test]
fn body_clear() {
    let w = load("body_clear");
    let v = assumptions::check(&w);
    assert_eq!(
        rules(&v),
        [assumptions::INITIAL_ZONE, assumptions::BODY_CLEAR],
        "{v:#?}"
    );
    let ra = w.body_radius();
    let d = (w.start() - w.obstacles[0].kinematics(0.0).position).norm();
    let depth = ra + radius(&w, 0) - d;
    assert!(depth > 0.0);
    has(
        &v[1].message,
        &[&format!(
            "the body starts overlapping obstacle rock (penetration depth {depth:.4})"
        )],
    );
    has(&v[0].message, &["plus the body radius plus r_c"]);

    let zone_only = load("body_clear_zone_only");
    let d = (zone_only.start() - zone_only.obstacles[0].kinematics(0.0).position).norm();
    assert!(d > ra + radius(&zone_only, 0));
    let msg = only(&zone_only, assumptions::INITIAL_ZONE);
    let need = radius(&zone_only, 0) + ra + zone_only.controller.zone_radius.0;
    has(&msg, &[&format!("center distance {d:.4} < {need:.4}")]);
    admissible("body_clear_ok");
}

#[test]
fn reach_start() {
    let w = load("reach_start");
    let msg = only(&w, assumptions::REACH_START);
    let start = w.controller.reach_radius_start.unwrap().0;
    let d0 = (w.start() - w.target_center()).norm();
    assert!(start < d0);
    has(
        &msg,
        &[&format!(
            "reach_radius_start {start:.4} is smaller than the initial distance to the target {d0:.4}"
        )],
    );
    // The twin: r_r0 = |x(0) - b_R| exactly.
    let ok = load("reach_start_ok");
    assert_eq!(ok.controller.reach_radius_start.unwrap().0, d0);
    admissible("reach_start_ok");
}

#[test]
fn reach_feasible() {
    let w = load("reach_feasible");
    let msg = only(&w, assumptions::REACH_FEASIBLE);
    let alpha = w.controller.alpha_reach.unwrap().0;
    // The defaults: r_r0 = |x(0) - b_R| + r_c, r_rf = 0.9 (r_R - r_c).
    let rc = w.controller.zone_radius.0;
    let r0 = (w.start() - w.target_center()).norm() + rc;
    let rf = 0.9 * (w.target.radius.0 - rc);
    let need = 2.0 * ((r0 - rf) / w.horizon.0).abs() / rf;
    assert!(alpha < need);
    has(
        &msg,
        &[
            &format!("alpha_reach = {alpha:.4} is below 2 |r_r'| / r_rf = {need:.4}"),
            "cannot be met without slack",
        ],
    );
    let ok = load("reach_feasible_ok");
    assert!(ok.controller.alpha_reach.unwrap().0 >= need);
    admissible("reach_feasible_ok");
}

#[test]
fn sign_g() {
    let w = load("sign_g");
    let msg = only(&w, assumptions::SIGN_G);
    // g = [[1, b], [b, 1]]: symmetric, eigenvalues 1 +- b.
    let PlantSpec::Ode(o) = &w.plant else {
        panic!()
    };
    let b = o.g[0][1].eval(0.0, 0.0, 0.0);
    let k = w.controller.gain.unwrap().0;
    has(
        &msg,
        &[
            "(g + g^T)/2 is not positive definite",
            &format!("smallest eigenvalue of sign(k) g_s is {:.4}", 1.0 - b),
            &format!("the gain k = {k} is wrong"),
        ],
    );
    admissible("sign_g_ok");
}

#[test]
fn initial_velocity() {
    let w = load("initial_velocity");
    let msg = only(&w, assumptions::INITIAL_VELOCITY);
    let PlantSpec::Rigid(r) = &w.plant else {
        panic!()
    };
    let v0 = r.velocity[0].0.hypot(r.velocity[1].0);
    let rho0 = w.controller.cascade.as_ref().unwrap().rho0.0;
    assert!(v0 >= rho0);
    has(
        &msg,
        &[&format!(
            "|v(0) - v_d(0)| = {v0:.4} is not below rho0 = {rho0:.4}"
        )],
    );
    admissible("initial_velocity_ok");
}

/// `B + B^T` not positive definite is refused at parse time, so the failing world is the
/// admissible twin with `B` made symmetric in code: `[[1, 2], [2, 1]]`, eigenvalues 3, -1.
#[test]
fn sign_b() {
    admissible("sign_b_ok");
    let mut w = load("sign_b_ok");
    let PlantSpec::Rigid(r) = &mut w.plant else {
        panic!()
    };
    let off = r.actuator.gain.0[0][1].0;
    r.actuator.gain = GainMatrix([[Num(1.0), Num(off)], [Num(off), Num(1.0)]]);
    let msg = only(&w, assumptions::SIGN_B);
    has(
        &msg,
        &[&format!(
            "(B + B^T)/2 has smallest eigenvalue {:.4}, so a force along the command can push against it",
            1.0 - off
        )],
    );

    // The same B written in the file is refused before any check.
    let text = std::fs::read_to_string(fixture("sign_b_ok")).unwrap();
    let bad = text.replace("[-2.0, 1.0]", "[2.0, 1.0]");
    assert_ne!(bad, text);
    let e = World::parse(&bad, &fixture("sign_b"))
        .unwrap_err()
        .to_string();
    has(&e, &["B + B^T positive definite", "-1.0000"]);
}

fn vcz_check(name: &str) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_vcz"))
        .arg("check")
        .arg(fixture(name))
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

#[test]
fn the_binary_refuses_with_the_rule_name() {
    for (name, rule) in [
        ("separation", assumptions::SEPARATION),
        ("reach_start", assumptions::REACH_START),
    ] {
        let (ok, text) = vcz_check(name);
        assert!(!ok, "vcz check {name} exited with success:\n{text}");
        has(&text, &[rule, "1 violation(s)"]);
        let (ok, text) = vcz_check(&format!("{name}_ok"));
        assert!(ok, "vcz check {name}_ok failed:\n{text}");
        has(&text, &[": ok"]);
        assert!(!text.contains(rule), "{text}");
    }
}

/// With a plain `r_c > r_R` the default `r_rf = 0.9 (r_R - r_c)` is negative and above
/// `r_R - r_c`, so `REACH_END` fires with `ZONE_IN_TARGET` (the fixture above needs a
/// 5e-12 sliver to break the zone rule alone).
#[test]
fn zone_larger_than_target_also_breaks_the_reach_end() {
    let text = std::fs::read_to_string(fixture("zone_in_target_ok")).unwrap();
    let bad = text
        .replace("radius = 1.0", "radius = 0.5")
        .replace("zone_radius = 0.5", "zone_radius = 0.6");
    let w = World::parse(&bad, &fixture("zone_in_target_plain")).unwrap();
    let v = assumptions::check(&w);
    assert_eq!(
        rules(&v),
        [assumptions::ZONE_IN_TARGET, assumptions::REACH_END],
        "{v:#?}"
    );
    let (rc, rr) = (0.6, 0.5);
    has(
        &v[1].message,
        &[&format!(
            "reach_radius_end {:.4} exceeds r_R - r_c = {:.4}",
            0.9 * (rr - rc),
            rr - rc
        )],
    );
}

/// `check` reports violations in the table's order, the order summaries list the rules in:
/// a rigid world breaking both its rules has `INITIAL_VELOCITY` before `SIGN_B`, as in
/// `assess` and in `rules`.
#[test]
fn violations_follow_the_table_order() {
    let mut w = load("initial_velocity");
    let PlantSpec::Rigid(r) = &mut w.plant else {
        panic!()
    };
    r.actuator.gain = GainMatrix([[Num(1.0), Num(2.0)], [Num(2.0), Num(1.0)]]);
    let broken = rules(&assumptions::check(&w));
    assert_eq!(broken, [assumptions::INITIAL_VELOCITY, assumptions::SIGN_B]);
    let failing: Vec<String> = (assumptions::assess(&w).into_iter())
        .filter(|a| !a.holds)
        .map(|a| a.rule.into_owned())
        .collect();
    assert_eq!(failing, broken);
    let listed = assumptions::rules(&w);
    let at = |rule| listed.iter().position(|r| *r == rule);
    assert!(at(broken[0]) < at(broken[1]), "{listed:?}");
}

/// Every row of the table has its own rule name and a place it comes from.
#[test]
fn table_rows_are_named_once() {
    let rows: Vec<_> = assumptions::table().collect();
    for (i, c) in rows.iter().enumerate() {
        assert!(!c.paper.is_empty(), "{}", c.rule);
        assert!(rows[..i].iter().all(|d| d.rule != c.rule), "{}", c.rule);
    }
    let ode = load("admissible_ode");
    let rigid = load("admissible_rigid");
    for c in &rows {
        assert!(
            (c.applies)(&ode) || (c.applies)(&rigid),
            "{} applies nowhere",
            c.rule
        );
    }
}
