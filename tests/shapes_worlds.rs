//! The `shape` model's worlds: the judge catches a body that ignores the wall, the generalised
//! Assumption 2.2 refuses a gap the zone cannot pass and says where and how to fix it, and
//! walls and compounds are checked as they are read.

use std::path::{Path, PathBuf};
use vcz::sim::{self, ControllerKind, RunOptions};
use vcz::world::assumptions::{self, SEPARATION};
use vcz::{Verdict, World};

fn world_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("worlds")
        .join(name)
}

fn load(name: &str) -> (World, String) {
    let path = world_file(name);
    let text = std::fs::read_to_string(&path).expect("world file");
    (World::parse(&text, &path).expect("parses"), text)
}

fn parse(text: &str) -> Result<World, String> {
    World::parse(text, Path::new("test.toml")).map_err(|e| e.to_string())
}

/// The negative twin of worlds/doorway.toml: the nominal goal-seeker drives into the wall,
/// and the judge (parry, on the wall's compound of boxes) sees the touch.
#[test]
fn nominal_on_the_doorway_hits_the_wall_and_the_judge_catches_it() {
    let (w, _) = load("doorway.toml");
    let options = RunOptions {
        controller: ControllerKind::Nominal,
        ..RunOptions::default()
    };
    let s = sim::run(&w, &options).expect("runs").summary;
    assert_eq!(s.verdict, Verdict::Violated, "{s:?}");
    assert!(s.min_clearance <= 0.0, "min clearance {}", s.min_clearance);
    // And the VCZ controller on the same world keeps the wall at a distance.
    let v = sim::run(&w, &RunOptions::default()).expect("runs").summary;
    assert_eq!(v.verdict, Verdict::Certified);
    assert!(v.min_clearance > 0.0);
}

/// A door narrower than `2 (r_c + R_a)` is refused, with the two walls, the time, the gap,
/// where it is and the remedy; the doorway as written passes.
#[test]
fn a_gap_too_small_for_the_zone_is_refused_with_place_and_remedy() {
    let (w, text) = load("doorway.toml");
    assert!(
        assumptions::check(&w).is_empty(),
        "{:?}",
        assumptions::check(&w)
    );
    let narrow = parse(&text.replace("0.5625", "0.4")).expect("parses");
    let v = assumptions::check(&narrow);
    assert_eq!(v.len(), 1, "{v:?}");
    let m = &v[0].message;
    assert_eq!(v[0].rule, SEPARATION);
    for needed in [
        "wall_south",
        "wall_north",
        "gap of 0.8000",
        "t = 0.000",
        "near (3.000, 0.000)",
        "Widen the gap to at least 0.9000",
        "join",
    ] {
        assert!(m.contains(needed), "missing {needed:?} in: {m}");
    }
    // Joined walls (touching) leave no gap to refuse.
    let closed = parse(&text.replace("-0.5625", "0.5625")).expect("parses");
    assert!(assumptions::check(&closed).is_empty());
}

/// Under the ball model the same door is closed by the walls' bounding balls.
#[test]
fn the_ball_model_refuses_the_doorway() {
    let (_, text) = load("doorway.toml");
    let ball =
        parse(&text.replace("obstacles = \"shape\"", "obstacles = \"ball\"")).expect("parses");
    assert!(!assumptions::check(&ball).is_empty());
}

#[test]
fn bad_walls_and_compounds_are_refused_as_they_are_read() {
    let (_, text) = load("doorway.toml");
    let one_point = text.replace("[[3.0, -6.0], [3.0, -0.5625]]", "[[3.0, -6.0]]");
    let e = parse(&one_point).unwrap_err();
    assert!(e.contains("at least 2 points"), "{e}");
    let repeated = text.replace(
        "[[3.0, -6.0], [3.0, -0.5625]]",
        "[[3.0, -6.0], [3.0, -6.0]]",
    );
    let e = parse(&repeated).unwrap_err();
    assert!(e.contains("coincide"), "{e}");
    let (_, rot) = load("rotating.toml");
    let nested = rot.replace(
        "{ shape = { type = \"box\", half_extents = [0.6, 0.1] } },",
        "{ shape = { type = \"wall\", points = [[0.0, 0.0], [1.0, 0.0]], thickness = 0.1 } },",
    );
    let e = parse(&nested).unwrap_err();
    assert!(e.contains("compound part 1"), "{e}");
    let body = text.replace(
        "shape = { type = \"circle\", radius = 0.15 }",
        "shape = { type = \"wall\", points = [[0.0, 0.0], [1.0, 0.0]], thickness = 0.1 }",
    );
    let e = parse(&body).unwrap_err();
    assert!(e.contains("walls and compounds are for obstacles"), "{e}");
}

/// A wall's boxes close its corners: the outline's parts overlap at every inner joint, and the
/// room as drawn has exactly one way in (its door), which the judge's compound shares.
#[test]
fn a_wall_is_one_box_per_segment_closed_at_corners() {
    let (w, _) = load("room.toml");
    let room = &w.obstacles[0].shape;
    let parts = room.convex_parts();
    assert_eq!(parts.len(), 5);
    let parry = room.to_parry().expect("builds");
    let compound = parry.as_compound().expect("a parry compound");
    assert_eq!(compound.shapes().len(), 5);
    // The outer corner (6, 6) grown by half the thickness is inside the wall.
    use parry2d_f64::math::{Pose, Vector};
    for corner in [(6.09, 6.09), (6.09, -0.09), (-0.09, -0.09), (-0.09, 6.09)] {
        let p = Vector::new(corner.0, corner.1);
        assert!(parry.contains_point(&Pose::IDENTITY, p), "{corner:?}");
    }
    // The door is open.
    assert!(!parry.contains_point(&Pose::IDENTITY, Vector::new(0.0, 3.0)));
}
