//! Drawing on the plane chart: clipped paths and shapes, labels with a light box, movers.

use super::clip::{clip_polygon, clip_polyline, dashes};
use super::data::Mover;
use super::geom::{self, P, Rect, closed, outlines};
use super::style;
use super::{Backend, Chart, DrawResult};
use plotters::prelude::*;

/// Where the body is drawn at marked times, and the rows of those times.
pub struct Marks {
    /// Their spacing.
    pub step: f64,
    /// The marked times.
    pub times: Vec<f64>,
    /// Their rows.
    pub rows: Vec<usize>,
}

impl Marks {
    /// The marked times of a run sampled at `t` over `[0, horizon]`, and their rows.
    pub fn of(t: &[f64], horizon: f64) -> Marks {
        let t_end = t.last().copied().unwrap_or(0.0);
        let (step, times) = geom::mark_times(t_end, horizon);
        let rows = times.iter().map(|&s| super::data::row_at(t, s)).collect();
        Marks { step, times, rows }
    }
}

/// The plane chart and the part of the plane in view: everything drawn is clipped to `view`.
pub struct Canvas<'a, DB: Backend> {
    /// The chart, one scale on both axes.
    pub chart: Chart<'a, DB>,
    /// What is in view, in data coordinates.
    pub view: Rect,
}

/// Pairs of coordinates.
pub fn pts(x: &[f64], y: &[f64]) -> Vec<P> {
    x.iter().copied().zip(y.iter().copied()).collect()
}

/// A stroke of `color`, `width` pixels wide.
pub fn style_of(color: RGBColor, width: u32) -> ShapeStyle {
    color.stroke_width(width)
}

impl<DB: Backend> Canvas<'_, DB> {
    /// Draws a polyline clipped to the view, optionally dashed (dash lengths in data units).
    pub fn path(&mut self, line: &[P], s: ShapeStyle, dash: Option<f64>) -> DrawResult {
        for piece in clip_polyline(line, &self.view) {
            let pieces = match dash {
                Some(d) => dashes(&piece, d, 0.7 * d),
                None => vec![piece],
            };
            (self.chart).draw_series(pieces.into_iter().map(|p| PathElement::new(p, s)))?;
        }
        Ok(())
    }

    /// Draws a shape filled (clipped) with an outline.
    pub fn shape(&mut self, poly: &[P], color: RGBColor, fill: f64, width: u32) -> DrawResult {
        if fill > 0.0 {
            let inside = clip_polygon(poly, &self.view);
            if inside.len() >= 3 {
                self.chart.draw_series(std::iter::once(Polygon::new(
                    inside,
                    color.mix(fill).filled(),
                )))?;
            }
        }
        self.path(&closed(poly.to_vec()), style_of(color, width), None)
    }

    /// Writes `text` beside the data point `at` (offset in pixels), if `at` is in view.
    pub fn label(
        &mut self,
        at: P,
        offset: (i32, i32),
        text: String,
        color: RGBColor,
    ) -> DrawResult {
        let view = &self.view;
        if at.0 >= view.x0 && at.0 <= view.x1 && at.1 >= view.y0 && at.1 <= view.y1 {
            // A light box behind the text keeps it readable over shapes and dashes.
            let w = (text.chars().count() as f64 * 7.8) as i32 + 4;
            let (x, y) = offset;
            let e = EmptyElement::at(at)
                + Rectangle::new([(x - 2, y - 1), (x + w, y + 16)], WHITE.mix(0.75).filled())
                + Text::new(text, offset, style::font(13.0).color(&color));
            self.chart.draw_series(std::iter::once(e))?;
        }
        Ok(())
    }

    /// Draws a mover's true shape: once if it never moves, else at every marked time with the
    /// time written at its reference point.
    pub fn mover(&mut self, o: &Mover, m: &Marks, color: RGBColor) -> DrawResult {
        if !o.moves() {
            let polys = outlines(&o.shape, o.x[0], o.y[0], o.angle[0]);
            for poly in &polys {
                self.shape(poly, color, 0.35, 2)?;
            }
            // On the shape itself (its first part's centre): a wall's or compound's reference
            // point is often the origin, far from any of its parts.
            let at = polys
                .first()
                .filter(|p| !p.is_empty())
                .map_or((o.x[0], o.y[0]), |p| {
                    let n = p.len() as f64;
                    let sx: f64 = p.iter().map(|q| q.0).sum();
                    let sy: f64 = p.iter().map(|q| q.1).sum();
                    (sx / n, sy / n)
                });
            return self.label(at, (-14, -6), o.label.clone(), BLACK);
        }
        let unit = view_unit(&self.view);
        self.path(&pts(&o.x, &o.y), style_of(color, 1), Some(unit * 0.6))?;
        let n = m.rows.len();
        let mut last: Option<usize> = None;
        for (k, (&i, &t)) in m.rows.iter().zip(&m.times).enumerate() {
            // A body at rest between marks (debris) is drawn once, not stacked with labels.
            if let Some(l) = last {
                let moved = (o.x[i] - o.x[l]).hypot(o.y[i] - o.y[l]);
                if moved < 0.5 * unit && (o.angle[i] - o.angle[l]).abs() < 0.05 {
                    continue;
                }
            }
            last = Some(i);
            let fill = 0.08 + 0.25 * (k + 1) as f64 / n as f64;
            for poly in outlines(&o.shape, o.x[i], o.y[i], o.angle[i]) {
                self.shape(&poly, color, fill, 1)?;
            }
            let at = (o.x[i], o.y[i]);
            self.chart.draw_series(std::iter::once(
                EmptyElement::at(at) + Rectangle::new([(-3, -3), (3, 3)], color.filled()),
            ))?;
            self.label(at, (5, 2), geom::short(t), BLACK)?;
        }
        Ok(())
    }
}

/// A data length that is about 1 % of the view's width (for dash lengths).
pub fn view_unit(view: &Rect) -> f64 {
    (view.x1 - view.x0) / 100.0
}
