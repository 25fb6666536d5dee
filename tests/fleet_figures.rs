//! The figures and the replay page of multi-body runs: every body, zone and target in its own
//! colour (the same in both), the obstacles in theirs, deterministic bytes.

use serde_json::Value;
use std::path::Path;

use crate::support::cli::{tmp, vcz_ok as vcz};
use vcz::report::plot::style;

fn run(world: &str, dir: &Path) {
    let d = dir.to_str().expect("utf-8 path");
    vcz(&["run", &format!("worlds/{world}.toml"), "--out", d]);
}

/// The JSON embedded in a replay page.
fn embedded(page: &str) -> Value {
    let open = r#"<script type="application/json" id="vcz-data">"#;
    let start = page.find(open).expect("data script") + open.len();
    let end = start + page[start..].find("</script>").expect("closed");
    serde_json::from_str(&page[start..end]).expect("valid JSON")
}

/// swap4's trajectory: a real 1200 x 900 PNG, an SVG drawing each body in its own colour
/// (four distinct ones), the same bytes when drawn again.
#[test]
fn swap4_draws_every_body_in_its_own_colour() {
    let dir = tmp("swap4");
    run("swap4", &dir);
    let d = dir.to_str().expect("utf-8");
    vcz(&["plot", d]);
    let png = std::fs::read(dir.join("trajectory.png")).expect("png written");
    assert_eq!(&png[1..4], b"PNG");
    let (w, h) = (
        u32::from_be_bytes([png[16], png[17], png[18], png[19]]),
        u32::from_be_bytes([png[20], png[21], png[22], png[23]]),
    );
    assert_eq!((w, h), (1200, 900));
    let svg = std::fs::read_to_string(dir.join("trajectory.svg")).expect("svg written");
    let colours: Vec<String> = (0..4).map(|i| style::hex(style::body_color(i))).collect();
    for (i, c) in colours.iter().enumerate() {
        let needle = c.to_uppercase();
        assert!(
            svg.contains(&needle) || svg.contains(c.as_str()),
            "body {i}'s colour {c} is not drawn"
        );
    }
    let mut distinct = colours.clone();
    distinct.dedup();
    assert_eq!(distinct.len(), 4);
    vcz(&["plot", d]);
    let again = std::fs::read_to_string(dir.join("trajectory.svg")).expect("svg");
    assert_eq!(
        svg, again,
        "drawing the same run twice must give the same bytes"
    );
}

/// The replay page of a multi-body run with walls: every body with its colour (as the
/// figure's), its zone radius and target, one pose track per body and per obstacle, and the
/// summary's verdict.
#[test]
fn the_replay_page_carries_every_body() {
    let dir = tmp("aisle");
    run("aisle", &dir);
    vcz(&["replay", dir.to_str().expect("utf-8")]);
    let page = std::fs::read_to_string(dir.join("replay.html")).expect("page written");
    let data = embedded(&page);
    let bodies = data["bodies"].as_array().expect("bodies");
    assert_eq!(bodies.len(), 2);
    for (i, b) in bodies.iter().enumerate() {
        assert_eq!(b["color"], style::hex(style::body_color(i)).as_str());
        assert!(b["rc"].as_f64().is_some_and(|r| r > 0.0));
        assert!(b["target"]["r"].as_f64().is_some_and(|r| r > 0.0));
    }
    assert_ne!(bodies[0]["label"], bodies[1]["label"]);
    let frames = &data["frames"];
    let n = frames["t"].as_array().expect("times").len();
    assert!(n > 100);
    for b in frames["b"].as_array().expect("body tracks") {
        assert_eq!(b["x"].as_array().expect("x").len(), n);
        assert_eq!(b["cy"].as_array().expect("cy").len(), n);
    }
    assert_eq!(frames["o"].as_array().expect("obstacle tracks").len(), 2);
    assert_eq!(data["verdict"], "certified");
    assert!(
        page.contains("D.bodies"),
        "the multi-body script is embedded"
    );
}

/// Body colours: the first eight fixed, all of the first 256 distinct from one another's
/// neighbours and from every obstacle colour.
#[test]
fn body_colours_are_distinct() {
    let c: Vec<_> = (0..256).map(style::body_color).collect();
    for i in 1..c.len() {
        assert_ne!(c[i], c[i - 1], "bodies {} and {i}", i - 1);
    }
    for (i, b) in c.iter().enumerate() {
        assert!(
            !style::OBSTACLES.contains(b),
            "body {i} looks like an obstacle"
        );
    }
    assert_eq!(c[0], style::BODIES[0]);
}
