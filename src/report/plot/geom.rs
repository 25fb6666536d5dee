//! Plane geometry for figures: true-shape outlines, the view rectangle, thinning long series,
//! and tick and marker times. Pure functions on `f64` pairs (clipping is in `clip`).

use crate::world::shape::ShapeSpec;
use std::f64::consts::TAU;

/// A point in data coordinates.
pub type P = (f64, f64);

/// An axis-aligned view rectangle `[x0, x1] x [y0, y1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Left.
    pub x0: f64,
    /// Right.
    pub x1: f64,
    /// Bottom.
    pub y0: f64,
    /// Top.
    pub y1: f64,
}

impl Rect {
    /// The empty rectangle, to grow with [`Rect::add`].
    pub fn empty() -> Rect {
        Rect {
            x0: f64::INFINITY,
            x1: f64::NEG_INFINITY,
            y0: f64::INFINITY,
            y1: f64::NEG_INFINITY,
        }
    }

    /// Grows to hold `p` (non-finite points are ignored).
    pub fn add(&mut self, p: P) {
        if p.0.is_finite() && p.1.is_finite() {
            self.x0 = self.x0.min(p.0);
            self.x1 = self.x1.max(p.0);
            self.y0 = self.y0.min(p.1);
            self.y1 = self.y1.max(p.1);
        }
    }

    /// Whether nothing was added.
    pub fn is_empty(&self) -> bool {
        self.x0 > self.x1 || self.y0 > self.y1
    }

    /// Grown by `frac` of its larger side on every side, and to the pixel aspect `w / h` so
    /// that one unit is as long on both axes.
    pub fn framed(&self, frac: f64, w: f64, h: f64) -> Rect {
        let r = if self.is_empty() {
            Rect {
                x0: -1.0,
                x1: 1.0,
                y0: -1.0,
                y1: 1.0,
            }
        } else {
            *self
        };
        let m = frac * (r.x1 - r.x0).max(r.y1 - r.y0).max(1e-6);
        let (mut x0, mut x1, mut y0, mut y1) = (r.x0 - m, r.x1 + m, r.y0 - m, r.y1 + m);
        let want = w / h;
        let (dx, dy) = (x1 - x0, y1 - y0);
        if dx / dy < want {
            let grow = (dy * want - dx) / 2.0;
            x0 -= grow;
            x1 += grow;
        } else {
            let grow = (dx / want - dy) / 2.0;
            y0 -= grow;
            y1 += grow;
        }
        Rect { x0, x1, y0, y1 }
    }
}

/// A circle as a closed polygon of `n` vertices.
pub fn circle(c: P, r: f64, n: usize) -> Vec<P> {
    (0..n)
        .map(|i| {
            let a = TAU * i as f64 / n as f64;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        })
        .collect()
}

/// The outlines of a true shape at pose `(x, y, angle)`, one closed polygon per convex part
/// (last vertex not repeated), drawn by the world's shape module.
pub fn outlines(shape: &ShapeSpec, x: f64, y: f64, angle: f64) -> Vec<Vec<P>> {
    shape
        .outlines_at(nalgebra::Vector2::new(x, y), angle)
        .into_iter()
        .map(|o| o.into_iter().map(|p| (p.x, p.y)).collect())
        .collect()
}

/// Closes a polygon into a polyline (first vertex repeated at the end).
pub fn closed(mut v: Vec<P>) -> Vec<P> {
    if let Some(&f) = v.first() {
        v.push(f);
    }
    v
}

/// Thins a long series for drawing: each of at most `buckets` runs of samples keeps its first,
/// lowest, highest and last point in time order, so spikes survive. Non-finite samples split
/// the series into separate pieces.
pub fn thin(x: &[f64], y: &[f64], buckets: usize) -> Vec<Vec<P>> {
    let n = x.len().min(y.len());
    let per = n.div_ceil(buckets.max(1)).max(1);
    let mut out: Vec<Vec<P>> = Vec::new();
    let mut cur: Vec<P> = Vec::new();
    let mut start = 0;
    while start < n {
        let end = (start + per).min(n);
        let mut run: Vec<usize> = Vec::new();
        for i in start..end {
            if x[i].is_finite() && y[i].is_finite() {
                run.push(i);
            } else {
                flush_run(&run, x, y, &mut cur);
                run.clear();
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
        }
        flush_run(&run, x, y, &mut cur);
        start = end;
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

fn flush_run(run: &[usize], x: &[f64], y: &[f64], cur: &mut Vec<P>) {
    let (Some(&first), Some(&last)) = (run.first(), run.last()) else {
        return;
    };
    let lo = *run
        .iter()
        .min_by(|&&a, &&b| y[a].total_cmp(&y[b]))
        .unwrap_or(&first);
    let hi = *run
        .iter()
        .max_by(|&&a, &&b| y[a].total_cmp(&y[b]))
        .unwrap_or(&first);
    let mut keep = vec![first, lo, hi, last];
    keep.sort_unstable();
    keep.dedup();
    cur.extend(keep.into_iter().map(|i| (x[i], y[i])));
}

/// A "nice" step (1, 2 or 5 times a power of ten) near `span / count`.
pub fn nice_step(span: f64, count: f64) -> f64 {
    let raw = (span / count).max(1e-12);
    let p = 10f64.powf(raw.log10().floor());
    let f = raw / p;
    p * if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    }
}

/// Times to mark on the trajectory and their spacing: nice multiples from 0 to `t_end`, about
/// six of them (spread over the horizon, or over `t_end` for a run that stopped early), and
/// `t_end` itself when the run stopped between marks.
pub fn mark_times(t_end: f64, horizon: f64) -> (f64, Vec<f64>) {
    let step = nice_step(horizon.min(t_end).max(1e-6), 5.0);
    let mut v = Vec::new();
    let mut i = 0.0;
    while i * step <= t_end + 1e-9 {
        v.push(i * step);
        i += 1.0;
    }
    if let Some(&last) = v.last()
        && t_end - last > step / 3.0
    {
        v.push(t_end);
    }
    (step, v)
}

/// A number (a time, a radius) as short text: `2`, `2.5`, `3.142`.
pub fn short(t: f64) -> String {
    let s = format!("{t:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// The finite minimum and maximum of some values, if any is finite.
pub fn finite_range<'a>(values: impl IntoIterator<Item = &'a f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, &v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// A padded axis range from a data range; never empty.
pub fn padded((lo, hi): (f64, f64), frac: f64) -> (f64, f64) {
    let span = (hi - lo).max(1e-9 + 1e-6 * hi.abs().max(lo.abs()));
    (lo - frac * span, hi + frac * span)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_spikes_and_splits_at_nan() {
        let x: Vec<f64> = (0..1000).map(f64::from).collect();
        let mut y = vec![0.0; 1000];
        y[500] = 9.0;
        y[700] = f64::NAN;
        let p = thin(&x, &y, 10);
        assert_eq!(p.len(), 2);
        assert!(p.iter().flatten().any(|q| q.1 == 9.0));
    }

    #[test]
    fn marks_are_nice() {
        assert_eq!(
            mark_times(10.0, 10.0),
            (2.0, vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0])
        );
        assert_eq!(mark_times(3.2, 10.0).1.last(), Some(&3.2));
        let (step, early) = mark_times(0.579, 10.0);
        assert_eq!(step, 0.1);
        assert_eq!(early.len(), 7);
        assert_eq!(short(2.0), "2");
        assert_eq!(short(2.50), "2.5");
    }
}
