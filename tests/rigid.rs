//! Force-driven bodies: the cascade against a plain PD tracker of the same zone, and bodies a
//! world file must not be allowed to declare.

use std::path::{Path, PathBuf};
use vcz::sim::{self, ControllerKind, RunOptions};
use vcz::world::assumptions;
use vcz::world::{World, WorldError};

use crate::support::cli::tmp;

fn paper_rigid_text() -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("worlds/paper_rigid.toml");
    std::fs::read_to_string(p).unwrap()
}

fn run(world: &World, controller: ControllerKind) -> vcz::Summary {
    sim::run(
        world,
        &RunOptions {
            controller,
            ..RunOptions::default()
        },
    )
    .unwrap()
    .summary
}

/// The paper-rigid world with the cascade swapped for a PD tracker of the same zone center
/// (critically damped for the unit mass and identity actuator it assumes: kp = w^2, kd = 2w,
/// w = 4 rad/s). Under the hidden actuator diag(0.8, 0.5), 1.5 kg and the drift field, the PD
/// body leaves the zone the QP planned for, while the cascade keeps it well inside.
#[test]
fn pd_tracker_twin_does_visibly_worse() {
    let world = World::parse(&paper_rigid_text(), Path::new("paper_rigid.toml")).unwrap();
    let cascade = run(&world, ControllerKind::Vcz);
    let pd = run(&world, ControllerKind::Pd { kp: 16.0, kd: 8.0 });
    eprintln!(
        "cascade: xi1 {:.3} clearance {:.3} final {:.3} | pd: xi1 {:.3} clearance {:.3} final {:.3} verdict {}",
        cascade.max_zone_error,
        cascade.min_clearance,
        cascade.final_distance,
        pd.max_zone_error,
        pd.min_clearance,
        pd.final_distance,
        pd.verdict
    );
    assert_eq!(cascade.verdict, vcz::Verdict::Certified);
    assert!(cascade.max_zone_error < 0.6);
    // Out of the zone: the VCZ's guarantee is gone for the PD body.
    assert!(pd.max_zone_error > 1.0, "pd max xi1 {}", pd.max_zone_error);
    assert!(pd.max_zone_error > 2.0 * cascade.max_zone_error);
    assert!(pd.min_clearance < cascade.min_clearance);
}

fn parse_err(text: &str) -> (usize, String) {
    match World::parse(text, Path::new("bad.toml")) {
        Err(WorldError::Parse { line, message, .. }) => (line, message),
        other => panic!("expected a positioned parse error, got {other:?}"),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle in text")
        + 1
}

#[test]
fn actuator_without_positive_definite_symmetric_part_is_rejected() {
    // A 100-degree rotation: B + B^T is indefinite.
    let bad = "gain = [[-0.17, -0.98], [0.98, -0.17]]";
    let text = paper_rigid_text().replace("gain = [[0.8, 0.0], [0.0, 0.5]]", bad);
    let (line, msg) = parse_err(&text);
    assert_eq!(line, line_of(&text, bad));
    assert!(msg.contains("positive definite"), "{msg}");
}

#[test]
fn zero_mass_is_rejected() {
    let text = paper_rigid_text().replace("mass = 1.5", "mass = 0.0");
    let (line, msg) = parse_err(&text);
    assert_eq!(line, line_of(&text, "mass = 0.0"));
    assert!(msg.contains("above zero"), "{msg}");
}

/// A mass of 1e-200 kg was simulated as immovable, exactly like 1e300 kg; masses outside
/// [1e-6, 1e6] kg are refused at their line and column, with the range.
#[test]
fn masses_outside_their_range_are_refused_where_written() {
    for bad in ["mass = 1e-200", "mass = 1e300", "mass = 9007199254740993"] {
        let text = paper_rigid_text().replace("mass = 1.5", bad);
        let (line, msg) = parse_err(&text);
        assert_eq!(line, line_of(&text, bad), "{bad}");
        assert!(
            msg.contains("within [1e-6, 1e6] kg") || msg.contains("no exact f64"),
            "{bad}: {msg}"
        );
    }
    for ok in ["mass = 1e-6", "mass = 1e6", "mass = 3"] {
        let text = paper_rigid_text().replace("mass = 1.5", ok);
        World::parse(&text, Path::new("ok.toml")).unwrap_or_else(|e| panic!("{ok}: {e}"));
    }
}

#[test]
fn non_convex_body_polygon_is_rejected() {
    let bad = r#"shape = { type = "polygon", vertices = [[0.0, 0.0], [0.4, 0.0], [0.2, 0.1], [0.4, 0.4], [0.0, 0.4]] }"#;
    let text = paper_rigid_text().replace(r#"shape = { type = "circle", radius = 0.2 }"#, bad);
    let (line, msg) = parse_err(&text);
    assert_eq!(line, line_of(&text, bad));
    assert!(msg.contains("not convex"), "{msg}");
}

#[test]
fn convex_body_polygon_is_accepted() {
    let ok = r#"shape = { type = "polygon", vertices = [[0.0, 0.0], [0.3, 0.0], [0.3, 0.2], [0.0, 0.2]] }"#;
    let text = paper_rigid_text().replace(r#"shape = { type = "circle", radius = 0.2 }"#, ok);
    let world = World::parse(&text, Path::new("ok.toml")).unwrap();
    assert!(assumptions::check(&world).is_empty());
}

#[test]
fn body_starting_inside_an_obstacle_is_reported() {
    let text = paper_rigid_text().replace("start = [0.0, 0.0]", "start = [1.6, 2.1]");
    let world = World::parse(&text, Path::new("overlap.toml")).unwrap();
    let v = assumptions::check(&world);
    assert!(
        v.iter()
            .any(|x| x.message.contains("starts overlapping obstacle static")),
        "{v:?}"
    );
    // The CLI refuses to run it, in words.
    let dir = tmp("overlap");
    let file = dir.join("overlap.toml");
    std::fs::write(&file, &text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_vcz"))
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("starts overlapping"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A force limit below what the disturbance needs saturates, and the summary says the
/// guarantee was void while saturated.
#[test]
fn saturation_is_counted_and_reported() {
    let text = paper_rigid_text().replace(
        "actuator = { gain = [[0.8, 0.0], [0.0, 0.5]] }",
        "actuator = { gain = [[0.8, 0.0], [0.0, 0.5]], force_limit = 8.0 }",
    );
    let world = World::parse(&text, Path::new("limited.toml")).unwrap();
    let s = run(&world, ControllerKind::Vcz);
    assert!(s.saturated_steps > 0);
    assert!(
        s.max_control > 8.0,
        "the command exceeds the limit that cut it"
    );
    assert!(
        s.notes.iter().any(|n| n.contains("void while saturated")),
        "{:?}",
        s.notes
    );
}

/// paper_rigid with its force field replaced, run to its summary (or its error, in words).
fn rigid_with_field(field: &str) -> Result<vcz::Summary, String> {
    let text = paper_rigid_text();
    let line = "field = [\"5*sin(x1*x2)\", \"5*cos(x1*x2)\"]";
    assert!(text.contains(line), "paper_rigid.toml's field line moved");
    let world = World::parse(&text.replace(line, field), Path::new("paper_rigid.toml"))
        .map_err(|e| e.to_string())?;
    sim::run(&world, &RunOptions::default())
        .map(|r| r.summary)
        .map_err(|e| e.to_string())
}

/// `field = [1e20, 0.0]` as TOML numbers once ran with no field at all and was certified.
#[test]
fn a_numeric_force_field_is_the_field_written() {
    let numbers = rigid_with_field("field = [1e20, 0.0]");
    let strings = rigid_with_field("field = [\"1e20\", \"0.0\"]");
    assert_eq!(numbers, strings);
    if let Ok(s) = &numbers {
        assert!(
            vcz::check_certified(s).is_err(),
            "a 1e20 N field is certified"
        );
    }
}

/// paper_rigid with a regular `n`-gon body of radius 0.2 and a short horizon.
fn with_ngon(n: usize) -> String {
    let v: Vec<String> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            format!("[{:?}, {:?}]", 0.2 * a.cos(), 0.2 * a.sin())
        })
        .collect();
    let shape = format!(
        "shape = {{ type = \"polygon\", vertices = [{}] }}",
        v.join(", ")
    );
    paper_rigid_text()
        .replace(r#"shape = { type = "circle", radius = 0.2 }"#, &shape)
        .replace("horizon = 10.0", "horizon = 0.05")
}

/// A 10^5-vertex body passed `vcz check` and then `vcz run` said "not convex" (parry drops
/// nearly collinear vertices). Now the parse builds parry's polygon, so what loads runs; and
/// the vertex count has a limit, refused at the shape's line with the count and the limit.
#[test]
fn what_check_passes_run_accepts_and_vertices_are_limited() {
    let text = with_ngon(100_000);
    let (line, msg) = parse_err(&text);
    assert_eq!(line, line_of(&text, "type = \"polygon\""));
    assert!(
        msg.contains("at most 1024") && msg.contains("100000"),
        "{msg}"
    );
    // (The short horizon breaks the reach schedule's assumptions; only the shape matters here.)
    let world = World::parse(&with_ngon(1024), Path::new("ok.toml")).expect("1024 vertices load");
    sim::run(&world, &RunOptions::default()).expect("and run");
}
