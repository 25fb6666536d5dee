//! The multi-body trajectory figure: every body, its zone and its target in the body's own
//! colour (the same colour in the replay page), the shared obstacles in theirs.
//!
//! Drawn back to front: each target, the obstacles' true shapes (at marked times if they
//! move), each zone `B(c_i, r_ci)` at the marked times (dashed) and its centre's path, each
//! body's path, and each body's true shape at the marked times; the body's label at its
//! start, the marked times beside the first body.

use super::super::draw::{Canvas, Marks, style_of, view_unit};
use super::super::geom::{self, Rect, circle, closed, outlines};
use super::super::plane::{H, LEGEND_W, MARGIN, W, X_LABELS, Y_LABELS};
use super::super::style::{self, Entry, Key};
use super::super::{Backend, DrawResult};
use super::data::{BodyTrack, FleetData};
use plotters::coord::Shift;
use plotters::prelude::*;

figure!(
    /// The trajectory figure of a multi-body run.
    FleetTrajectory(FleetData), "trajectory", (W, H), draw draw
);

/// Bodies named one per legend row; the rest are summed up in one row.
const LEGEND_BODIES: usize = 16;

fn marks(run: &FleetData) -> Marks {
    Marks::of(&run.t, run.fleet.bodies[0].horizon.0)
}

/// Everything that should be in view.
fn bounds(run: &FleetData, m: &Marks) -> Rect {
    let mut r = Rect::empty();
    let mut grow = |x: f64, y: f64, d: f64| {
        r.add((x - d, y - d));
        r.add((x + d, y + d));
    };
    for b in &run.bodies {
        for i in 0..b.x.len() {
            grow(b.x[i], b.y[i], b.reach);
            grow(b.cx[i], b.cy[i], b.schedule.zone_radius);
        }
        let ((tx, ty), tr) = b.target;
        grow(tx, ty, tr);
    }
    for o in &run.obstacles {
        for &i in &m.rows {
            for p in outlines(&o.shape, o.x[i], o.y[i], o.angle[i]).concat() {
                r.add(p);
            }
        }
    }
    r
}

/// Every `stride`-th point of a path, plus its last point.
fn thin(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let stride = x.len().div_ceil(2000).max(1);
    let mut v: Vec<_> = (0..x.len()).step_by(stride).map(|i| (x[i], y[i])).collect();
    if let (Some(&lx), Some(&ly)) = (x.last(), y.last()) {
        v.push((lx, ly));
    }
    v
}

/// One body: zone at marks and zone path (dashed), path (solid), shape at marks.
fn body<DB: Backend>(c: &mut Canvas<DB>, b: &BodyTrack, m: &Marks, color: RGBColor) -> DrawResult {
    let unit = view_unit(&c.view);
    let rc = b.schedule.zone_radius;
    for &i in &m.rows {
        let z = closed(circle((b.cx[i], b.cy[i]), rc, 72));
        c.path(&z, style_of(color, 1), Some(unit * 0.8))?;
    }
    c.path(&thin(&b.cx, &b.cy), style_of(color, 1), Some(unit * 0.4))?;
    c.path(&thin(&b.x, &b.y), style_of(color, 2), None)?;
    for &i in &m.rows {
        for poly in b
            .shape
            .iter()
            .flat_map(|s| outlines(s, b.x[i], b.y[i], b.angle[i]))
        {
            c.shape(&poly, color, 0.3, 1)?;
        }
        if b.x[i].is_finite() && b.y[i].is_finite() {
            c.chart.draw_series(std::iter::once(
                EmptyElement::at((b.x[i], b.y[i]))
                    + Rectangle::new([(-3, -3), (3, 3)], color.filled()),
            ))?;
        }
    }
    Ok(())
}

/// The legend: one row per body (up to [`LEGEND_BODIES`]), the keys, the obstacles, notes.
fn legend_entries(run: &FleetData) -> Vec<Entry> {
    let mut entries = Vec::new();
    for (i, b) in run.bodies.iter().enumerate().take(LEGEND_BODIES) {
        entries.push(Entry::new(
            Key::Fill(style::body_color(i)),
            format!(
                "body {}: path, zone r_c = {}, target",
                b.label, b.schedule.zone_radius
            ),
        ));
    }
    if run.bodies.len() > LEGEND_BODIES {
        entries.push(Entry::new(
            Key::Note,
            format!(
                "... and {} more bodies, one colour each",
                run.bodies.len() - LEGEND_BODIES
            ),
        ));
    }
    let dashed = |width| Key::Line {
        color: style::BODY,
        width,
        dashed: true,
    };
    entries.push(Entry::new(
        dashed(1),
        "zone B(c, r_c) at marks, centre path",
    ));
    entries.push(Entry::new(
        Key::Marker(style::BODY),
        "body's true shape at marks",
    ));
    for (j, o) in run.obstacles.iter().enumerate() {
        let how = if o.moves() { "at marks" } else { "static" };
        entries.push(Entry::new(
            Key::Fill(style::obstacle_color(j)),
            format!("obstacle {}, {how}", o.label),
        ));
    }
    entries.push(Entry::new(
        Key::Note,
        format!("communication {}", run.fleet.communication.name()),
    ));
    entries.extend(run.notes().into_iter().map(|n| Entry::new(Key::Note, n)));
    entries
}

/// Draws the plane: legend column on the right, the chart back to front on the left.
fn draw<DB: Backend>(root: &DrawingArea<DB, Shift>, run: &FleetData) -> DrawResult {
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(W - LEGEND_W);
    let m = marks(run);
    let pw = (W - LEGEND_W - 2 * MARGIN - Y_LABELS) as f64;
    let ph = (H - 2 * MARGIN - X_LABELS - 34) as f64;
    let view = bounds(run, &m).framed(0.04, pw, ph);
    let title = format!(
        "{}: {} bodies in the plane, marks every {} s",
        run.fleet.name,
        run.bodies.len(),
        geom::short(m.step)
    );
    let mut chart = ChartBuilder::on(&left)
        .caption(title, style::font(18.0))
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(view.x0..view.x1, view.y0..view.y1)?;
    style::grid(
        chart.configure_mesh().x_desc("x1 [m]").y_desc("x2 [m]"),
        0.5,
    )
    .draw()?;
    let mut c = Canvas { chart, view };
    for (i, b) in run.bodies.iter().enumerate() {
        let ((tx, ty), tr) = b.target;
        c.shape(&circle((tx, ty), tr, 96), style::body_color(i), 0.12, 2)?;
    }
    for (j, o) in run.obstacles.iter().enumerate() {
        c.mover(o, &m, style::obstacle_color(j))?;
    }
    for (i, b) in run.bodies.iter().enumerate() {
        body(&mut c, b, &m, style::body_color(i))?;
    }
    for (i, b) in run.bodies.iter().enumerate() {
        let dark = style::darker(style::body_color(i));
        c.label((b.x[0], b.y[0]), (6, -18), b.label.clone(), dark)?;
        if i == 0 {
            for (&r, &t) in m.rows.iter().zip(&m.times).skip(1) {
                c.label((b.x[r], b.y[r]), (6, 4), geom::short(t), dark)?;
            }
        }
    }
    style::legend(&right, &legend_entries(run))?;
    Ok(())
}
