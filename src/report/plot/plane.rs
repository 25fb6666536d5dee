//! The trajectory figure (the paper's Fig. 2a): the plane at marked times.
//!
//! Drawn back to front: the reach ball `B(b_R, r_r(t))` at each marked time (dashed), the
//! target, the obstacles' true shapes (static ones once, moving ones at each marked time with
//! the time beside them), debris, the zone `B(c, r_c)` at each marked time, the zone center's
//! path, the body's path, and the body (its true shape, or a square for a point) at each
//! marked time with the time beside it. Everything is clipped to the view, which has one
//! scale on both axes.

use super::data::RunData;
use super::draw::{Canvas, Marks, style_of, view_unit};
use super::geom::{self, P, Rect, circle, closed, outlines};
use super::panel::run_notes;
use super::style::{self, Entry, Key};
use super::{Backend, DrawResult};
use plotters::coord::Shift;
use plotters::prelude::*;

figure!(
    /// The trajectory figure of a run.
    Trajectory(RunData), "trajectory", (W, H), draw draw
);

// The plane's layout, shared with the multi-body figure (`fleet/plane.rs`) so both look alike.
pub(super) const W: u32 = 1200;
pub(super) const H: u32 = 900;
pub(super) const LEGEND_W: u32 = 330;
pub(super) const MARGIN: u32 = 14;
pub(super) const X_LABELS: u32 = 46;
pub(super) const Y_LABELS: u32 = 60;
const CAPTION: u32 = 34;

fn marks(run: &RunData) -> Marks {
    Marks::of(&run.t, run.world.horizon.0)
}

/// Everything that should be in view.
fn bounds(run: &RunData, m: &Marks) -> Rect {
    let mut r = Rect::empty();
    let rc = run.schedule.zone_radius;
    let (x, y) = (run.col("x1"), run.col("x2"));
    let (cx, cy) = (run.col("c1"), run.col("c2"));
    for i in 0..run.rows() {
        r.add((x[i], y[i]));
        r.add((cx[i] - rc, cy[i] - rc));
        r.add((cx[i] + rc, cy[i] + rc));
    }
    let b = run.world.target_center();
    let rr = run.world.target.radius.0;
    r.add((b.x - rr, b.y - rr));
    r.add((b.x + rr, b.y + rr));
    for o in run.obstacles.iter().chain(&run.debris) {
        for &i in &m.rows {
            for p in outlines(&o.shape, o.x[i], o.y[i], o.angle[i]).concat() {
                r.add(p);
            }
        }
    }
    r
}

/// Where to write a reach circle's time: the first candidate angle that lands in view.
fn reach_label_at(b: P, r: f64, view: &Rect) -> Option<P> {
    [
        100.0f64, 80.0, 120.0, 60.0, 140.0, 40.0, 160.0, 20.0, 200.0, 340.0,
    ]
    .iter()
    .map(|d| {
        let a = d.to_radians();
        (b.0 + r * a.cos(), b.1 + r * a.sin())
    })
    .find(|p| {
        let e = 2.0 * view_unit(view);
        p.0 > view.x0 + e && p.0 < view.x1 - 4.0 * e && p.1 > view.y0 + e && p.1 < view.y1 - e
    })
}

/// The reach ball `B(b_R, r_r(t))` at each marked time, with its time, and the target.
fn reach_balls<DB: Backend>(c: &mut Canvas<DB>, run: &RunData, m: &Marks) -> DrawResult {
    let b = run.world.target_center();
    let b = (b.x, b.y);
    let unit = view_unit(&c.view);
    for &t in &m.times {
        let r = run.reach_radius(t);
        c.path(
            &closed(circle(b, r, 192)),
            style_of(style::REACH, 1),
            Some(unit),
        )?;
        if let Some(at) = reach_label_at(b, r, &c.view) {
            let text = format!("r_r({})", geom::short(t));
            c.label(at, (3, -14), text, style::REACH)?;
        }
    }
    let target = circle(b, run.world.target.radius.0, 128);
    c.shape(&target, style::TARGET, 0.18, 2)
}

/// Every `stride`-th point of a path, plus its last point, so long runs stay light.
fn thin(x: &[f64], y: &[f64]) -> Vec<P> {
    let stride = x.len().div_ceil(4000).max(1);
    let mut v: Vec<P> = (0..x.len()).step_by(stride).map(|i| (x[i], y[i])).collect();
    if let (Some(&lx), Some(&ly)) = (x.last(), y.last()) {
        v.push((lx, ly));
    }
    v
}

/// The zone `B(c, r_c)` at each marked time, the zone center's path and the body's path.
fn zones_and_paths<DB: Backend>(c: &mut Canvas<DB>, run: &RunData, m: &Marks) -> DrawResult {
    let unit = view_unit(&c.view);
    let rc = run.schedule.zone_radius;
    let (cx, cy) = (run.col("c1"), run.col("c2"));
    for &i in &m.rows {
        let z = closed(circle((cx[i], cy[i]), rc, 96));
        c.path(&z, style_of(style::ZONE, 2), Some(unit * 0.8))?;
    }
    c.path(&thin(&cx, &cy), style_of(style::ZONE, 1), Some(unit * 0.5))?;
    let (x, y) = (run.col("x1"), run.col("x2"));
    c.path(&thin(&x, &y), style_of(style::BODY, 2), None)
}

/// The body (its true shape, and a square at its reference point) at each marked time.
fn bodies<DB: Backend>(c: &mut Canvas<DB>, run: &RunData, m: &Marks) -> DrawResult {
    let (x, y, a) = (run.col("x1"), run.col("x2"), run.col("angle"));
    let body = run.world.body_shape();
    for (&i, &t) in m.rows.iter().zip(&m.times) {
        for poly in body.iter().flat_map(|s| outlines(s, x[i], y[i], a[i])) {
            c.shape(&poly, style::BODY, 0.3, 1)?;
        }
        if x[i].is_finite() && y[i].is_finite() {
            c.chart.draw_series(std::iter::once(
                EmptyElement::at((x[i], y[i]))
                    + Rectangle::new([(-4, -4), (4, 4)], style::BODY.filled()),
            ))?;
            let dark = style::darker(style::BODY);
            c.label((x[i], y[i]), (6, 4), geom::short(t), dark)?;
        }
    }
    Ok(())
}

/// The legend: what each stroke and fill is, then the run's notes.
fn legend_entries(run: &RunData) -> Vec<Entry> {
    let rc = run.schedule.zone_radius;
    let mut entries = vec![
        Entry::new(
            Key::Line {
                color: style::BODY,
                width: 2,
                dashed: false,
            },
            "body path x(t)",
        ),
        Entry::new(Key::Marker(style::BODY), "body at marked times (t in s)"),
        Entry::new(
            Key::Line {
                color: style::ZONE,
                width: 1,
                dashed: true,
            },
            "zone center c(t)",
        ),
        Entry::new(
            Key::Line {
                color: style::ZONE,
                width: 2,
                dashed: true,
            },
            format!("zone B(c, r_c), r_c = {rc}, at marks"),
        ),
    ];
    for (j, o) in run.obstacles.iter().enumerate() {
        let how = if o.moves() {
            "true shape at marks"
        } else {
            "true shape, static"
        };
        entries.push(Entry::new(
            Key::Fill(style::obstacle_color(j)),
            format!("obstacle {}: {how}", o.label),
        ));
    }
    if !run.debris.is_empty() {
        entries.push(Entry::new(Key::Fill(style::DEBRIS), "debris at marks"));
    }
    entries.push(Entry::new(
        Key::Fill(style::TARGET),
        format!("target B(b_R, r_R), r_R = {}", run.world.target.radius.0),
    ));
    let s = run.schedule;
    entries.push(Entry::new(
        Key::Line {
            color: style::REACH,
            width: 1,
            dashed: true,
        },
        "reach ball B(b_R, r_r(t)) at marks",
    ));
    entries.push(Entry::new(
        Key::Note,
        format!(
            "r_r: {} to {} over {} s",
            geom::short(s.reach_start),
            geom::short(s.reach_end),
            geom::short(run.world.horizon.0)
        ),
    ));
    entries.extend(run_notes(run));
    if let Some(c) = (run.summary.as_ref())
        .map(|s| s.min_clearance)
        .filter(|c| c.is_finite())
    {
        entries.push(Entry::new(Key::Note, format!("min clearance: {c:.4} m")));
    }
    entries
}

/// Draws the plane: legend column on the right, the chart back to front on the left.
fn draw<DB: Backend>(root: &DrawingArea<DB, Shift>, run: &RunData) -> DrawResult {
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(W - LEGEND_W);
    let m = marks(run);
    let pw = (W - LEGEND_W - 2 * MARGIN - Y_LABELS) as f64;
    let ph = (H - 2 * MARGIN - X_LABELS - CAPTION) as f64;
    let view = bounds(run, &m).framed(0.04, pw, ph);
    let title = format!(
        "trajectory in the plane, marks every {} s",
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
    reach_balls(&mut c, run, &m)?;
    for (j, o) in run.obstacles.iter().enumerate() {
        c.mover(o, &m, style::obstacle_color(j))?;
    }
    for d in &run.debris {
        c.mover(d, &m, style::DEBRIS)?;
    }
    zones_and_paths(&mut c, run, &m)?;
    bodies(&mut c, run, &m)?;
    style::legend(&right, &legend_entries(run))?;
    Ok(())
}
