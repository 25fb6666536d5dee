//! The replay page of a multi-body run: the same page and controls, with every body, zone,
//! trail and target drawn in the body's own colour ([`style::body_color`], as the figures).

use super::{SCRIPT_FLEET, TEMPLATE, column, fill, frame_rows, pose, r, shape_json};
use crate::report::plot::fleet::FleetData;
use crate::report::plot::geom::Rect;
use crate::report::plot::style;
use serde_json::{Value, json};

fn bounds(run: &FleetData) -> Rect {
    let mut b = Rect::empty();
    let mut grow = |x: f64, y: f64, d: f64| {
        b.add((x - d, y - d));
        b.add((x + d, y + d));
    };
    for body in &run.bodies {
        for i in 0..body.x.len() {
            grow(body.x[i], body.y[i], body.reach);
            grow(body.cx[i], body.cy[i], body.schedule.zone_radius);
        }
        let ((tx, ty), tr) = body.target;
        grow(tx, ty, tr);
    }
    for m in &run.obstacles {
        let reach = m.shape.reach_from_origin();
        for i in 0..m.x.len() {
            grow(m.x[i], m.y[i], reach);
        }
    }
    b
}

fn payload(run: &FleetData) -> Value {
    let rows = frame_rows(run.rows());
    let b = bounds(run);
    let verdict = run
        .summary
        .as_ref()
        .and_then(|s| s.get("verdict"))
        .and_then(|v| v.as_str())
        .unwrap_or("unknown");
    json!({
        "world": run.fleet.name,
        "verdict": verdict,
        "communication": run.fleet.communication.name(),
        "horizon": run.fleet.bodies[0].horizon.0,
        "bounds": [b.x0, b.x1, b.y0, b.y1],
        "notes": run.notes(),
        "colors": {
            "obstacles": style::OBSTACLES.iter().map(|c| style::hex(*c)).collect::<Vec<_>>(),
        },
        "bodies": run.bodies.iter().enumerate().map(|(i, body)| json!({
            "label": body.label,
            "color": style::hex(style::body_color(i)),
            "shape": body.shape.as_ref().map(shape_json),
            "rc": body.schedule.zone_radius,
            "target": {"c": [r(body.target.0.0), r(body.target.0.1)], "r": body.target.1},
        })).collect::<Vec<_>>(),
        "obstacles": run.obstacles.iter().map(|o| json!({
            "label": o.label, "shape": shape_json(&o.shape), "moves": o.moves(),
        })).collect::<Vec<_>>(),
        "frames": {
            "t": column(&run.t, &rows),
            "b": run.bodies.iter().map(|body| json!({
                "x": column(&body.x, &rows),
                "y": column(&body.y, &rows),
                "a": column(&body.angle, &rows),
                "cx": column(&body.cx, &rows),
                "cy": column(&body.cy, &rows),
            })).collect::<Vec<_>>(),
            "o": run.obstacles.iter().map(|m| pose(m, &rows)).collect::<Vec<_>>(),
        },
    })
}

/// The page's HTML.
pub fn page(run: &FleetData) -> String {
    let data = payload(run).to_string().replace("</", "<\\/");
    let title = super::escape_html(&run.fleet.name);
    fill(
        TEMPLATE,
        &[
            ("__VCZ_TITLE__", &title),
            ("__VCZ_DATA__", &data),
            ("__VCZ_SCRIPT__", SCRIPT_FLEET),
        ],
    )
}
