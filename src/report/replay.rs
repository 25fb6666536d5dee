//! The self-contained replay page: `vcz replay DIR` writes `DIR/replay.html`.
//!
//! One HTML file with everything inside: the run's data as JSON (thinned to at most
//! [`MAX_FRAMES`] frames, numbers rounded to 10 µm / 1e-5), the page's script and style. It
//! loads nothing from anywhere, so it opens from disk, offline, in any browser. It animates
//! the true shapes of the body, the obstacles and the debris, the zone and the target's
//! shrinking reach ball, with a trail, play and pause, a time slider, speed, and a readout
//! of `t`, the clearance to each obstacle and `xi`. `replay.html#t=3.5` opens it paused at
//! `t = 3.5 s` (a headless browser can screenshot any instant).
//!
//! The colors are the figures' ([`super::plot::style`]), so obstacle `j` looks the same in
//! both.

use super::plot::data::{Mover, RunData};
use super::plot::geom::Rect;
use super::plot::style;
use super::{ReportError, write_atomic};
use crate::world::shape::ShapeSpec;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// Most frames embedded; longer runs are thinned evenly (the last row is always kept).
pub const MAX_FRAMES: usize = 3000;

const TEMPLATE: &str = include_str!("../../assets/replay/replay.html");
const SCRIPT: &str = include_str!("../../assets/replay/replay.js");
const SCRIPT_FLEET: &str = include_str!("../../assets/replay/fleet.js");

mod fleet;

/// Writes `dir/replay.html` and returns its path.
/// A multi-body run gets the multi-body page (every body in its own colour).
pub fn write_replay(dir: &Path) -> Result<PathBuf, ReportError> {
    let html = if crate::report::plot::fleet::is_fleet_dir(dir) {
        fleet::page(&crate::report::plot::fleet::FleetData::load(dir)?)
    } else {
        page(&RunData::load(dir)?)
    };
    let path = dir.join("replay.html");
    write_atomic(&path, html.as_bytes())?;
    Ok(path)
}

/// The whole page for a run.
pub fn page(run: &RunData) -> String {
    // `</` inside a script element would end it early; JSON allows `<\/` for the same text.
    let data = payload(run).to_string().replace("</", "<\\/");
    let title = escape_html(&run.world.name);
    fill(
        TEMPLATE,
        &[
            ("__VCZ_TITLE__", &title),
            ("__VCZ_DATA__", &data),
            ("__VCZ_SCRIPT__", SCRIPT),
        ],
    )
}

/// Replaces each placeholder's first occurrence in the template (never inside inserted text).
fn fill(template: &str, parts: &[(&str, &str)]) -> String {
    let mut at: Vec<(usize, &str, &str)> = parts
        .iter()
        .filter_map(|(k, v)| template.find(k).map(|i| (i, *k, *v)))
        .collect();
    at.sort_by_key(|a| a.0);
    let mut out =
        String::with_capacity(template.len() + parts.iter().map(|p| p.1.len()).sum::<usize>());
    let mut pos = 0;
    for (i, k, v) in at {
        out.push_str(&template[pos..i]);
        out.push_str(v);
        pos = i + k.len();
    }
    out.push_str(&template[pos..]);
    out
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Rounds for embedding; non-finite values become `null`.
fn r(v: f64) -> Value {
    if v.is_finite() {
        json!((v * 1e5).round() / 1e5)
    } else {
        Value::Null
    }
}

/// A shape in the page's terms (local frame): the outline of each convex part, from the
/// world's shape module (the page draws no shape type of its own).
fn shape_json(s: &ShapeSpec) -> Value {
    let parts: Vec<Vec<[Value; 2]>> = s
        .outlines()
        .into_iter()
        .map(|o| o.into_iter().map(|p| [r(p.x), r(p.y)]).collect())
        .collect();
    json!({ "parts": parts })
}

/// The rows kept: evenly spaced, with the last one.
fn frame_rows(n: usize) -> Vec<usize> {
    let stride = n.div_ceil(MAX_FRAMES).max(1);
    let mut v: Vec<usize> = (0..n).step_by(stride).collect();
    if n > 0 && v.last() != Some(&(n - 1)) {
        v.push(n - 1);
    }
    v
}

fn column(v: &[f64], rows: &[usize]) -> Value {
    Value::Array(rows.iter().map(|&i| r(v[i])).collect())
}

fn pose(m: &Mover, rows: &[usize]) -> Value {
    json!([
        column(&m.x, rows),
        column(&m.y, rows),
        column(&m.angle, rows)
    ])
}

/// Everything that moves, over the whole run, with one scale on both axes in the page.
fn bounds(run: &RunData) -> Rect {
    let mut b = Rect::empty();
    let grow = |b: &mut Rect, x: f64, y: f64, r: f64| {
        b.add((x - r, y - r));
        b.add((x + r, y + r));
    };
    let ra = run.world.body_radius();
    let rc = run.schedule.zone_radius;
    let (x, y, cx, cy) = (run.col("x1"), run.col("x2"), run.col("c1"), run.col("c2"));
    for i in 0..run.rows() {
        grow(&mut b, x[i], y[i], ra);
        grow(&mut b, cx[i], cy[i], rc);
    }
    for m in run.obstacles.iter().chain(&run.debris) {
        let reach = m.shape.reach_from_origin();
        for i in 0..m.x.len() {
            grow(&mut b, m.x[i], m.y[i], reach);
        }
    }
    let t = run.world.target_center();
    grow(&mut b, t.x, t.y, run.world.target.radius.0);
    b
}

/// The page's data: the world's geometry, the colors and the thinned frames.
fn payload(run: &RunData) -> Value {
    let rows = frame_rows(run.rows());
    let world = &run.world;
    let s = run.schedule;
    let xi2 = run.table.col("xi2");
    let has_xi2 = xi2.is_some_and(|v| v.iter().any(|x| x.is_finite() && *x != 0.0));
    let b = bounds(run);
    let obstacle_d = |j: usize, name: &str| -> Value {
        match run.table.col(&format!("{name}{j}")) {
            Some(v) => column(v, &rows),
            None => Value::Array(vec![Value::Null; rows.len()]),
        }
    };
    let tc = world.target_center();
    let summary = run.summary.as_ref();
    json!({
        "world": world.name,
        "verdict": summary.map_or("unknown", |s| s.verdict.as_str()),
        "guarantee": summary.map_or("unknown", |s| s.guarantee.status.as_str()),
        "minClearance": summary.map(|s| s.min_clearance),
        "horizon": world.horizon.0,
        "rc": s.zone_radius,
        "reach": {"start": s.reach_start, "end": s.reach_end},
        "target": {"c": [tc.x, tc.y], "r": world.target.radius.0},
        "body": world.body_shape().as_ref().map(shape_json),
        "bodyRadius": world.body_radius(),
        "bounds": [b.x0, b.x1, b.y0, b.y1],
        "colors": {
            "body": style::hex(style::BODY),
            "trail": "#9db4ee",
            "zone": style::hex(style::ZONE),
            "target": style::hex(style::TARGET),
            "reach": style::hex(style::REACH),
            "debris": style::hex(style::DEBRIS),
            "obstacles": style::OBSTACLES.iter().map(|c| style::hex(*c)).collect::<Vec<_>>(),
        },
        "obstacles": run.obstacles.iter().map(|o| json!({
            "label": o.label, "shape": shape_json(&o.shape), "moves": o.moves(),
        })).collect::<Vec<_>>(),
        "debris": run.debris.iter().map(|o| json!({
            "label": o.label, "shape": shape_json(&o.shape),
        })).collect::<Vec<_>>(),
        "frames": {
            "t": column(&run.t, &rows),
            "x": column(&run.col("x1"), &rows),
            "y": column(&run.col("x2"), &rows),
            "a": column(&run.col("angle"), &rows),
            "cx": column(&run.col("c1"), &rows),
            "cy": column(&run.col("c2"), &rows),
            "xi": column(&run.col("xi"), &rows),
            "xi2": if has_xi2 { column(&run.col("xi2"), &rows) } else { Value::Null },
            "o": run.obstacles.iter().map(|m| pose(m, &rows)).collect::<Vec<_>>(),
            "p": run.debris.iter().map(|m| pose(m, &rows)).collect::<Vec<_>>(),
            "d": (0..run.obstacles.len()).map(|j| obstacle_d(j, "d")).collect::<Vec<_>>(),
            "s": (0..run.obstacles.len()).map(|j| obstacle_d(j, "s")).collect::<Vec<_>>(),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_keep_the_ends() {
        assert_eq!(frame_rows(1), vec![0]);
        let v = frame_rows(10_001);
        assert!(v.len() <= MAX_FRAMES + 1);
        assert_eq!((v[0], *v.last().unwrap()), (0, 10_000));
        assert_eq!(r(f64::INFINITY), Value::Null);
        assert_eq!(r(0.123456789), json!(0.12346));
    }
}
