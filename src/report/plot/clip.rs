//! Cutting polylines and polygons to the view, and dashing them (data units).

use super::geom::{P, Rect};
use parry2d_f64::bounding_volume::Aabb;
use parry2d_f64::math::Vector;

/// The view as parry's box (glam only at this boundary).
fn aabb(r: &Rect) -> Aabb {
    Aabb::new(Vector::new(r.x0, r.y0), Vector::new(r.x1, r.y1))
}

/// The part of segment `a-b` inside `r`, if any: parry's line parameters, cut to the segment.
/// (`Aabb::clip_segment` clamps them after the fact, so a segment wholly on one side of the
/// box would come back reversed instead of `None`.)
fn clip_segment(a: P, b: P, r: &Rect) -> Option<(P, P)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (t0, t1) = aabb(r).clip_line_parameters(Vector::new(a.0, a.1), Vector::new(dx, dy))?;
    let (t0, t1) = (t0.max(0.0), t1.min(1.0));
    (t0 <= t1).then_some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// A polyline cut to the view: the pieces inside `r`. Non-finite points break the line.
pub fn clip_polyline(pts: &[P], r: &Rect) -> Vec<Vec<P>> {
    let mut out: Vec<Vec<P>> = Vec::new();
    let mut cur: Vec<P> = Vec::new();
    let ok = |p: &P| p.0.is_finite() && p.1.is_finite();
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        match (ok(&a) && ok(&b)).then(|| clip_segment(a, b, r)).flatten() {
            Some((p, q)) => {
                if cur.last() != Some(&p) && !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
                if cur.is_empty() {
                    cur.push(p);
                }
                cur.push(q);
            }
            None => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// A polygon cut to the view (parry's Sutherland-Hodgman), for filling.
pub fn clip_polygon(pts: &[P], r: &Rect) -> Vec<P> {
    let mut poly: Vec<Vector> = pts.iter().map(|p| Vector::new(p.0, p.1)).collect();
    aabb(r).clip_polygon(&mut poly);
    poly.iter().map(|v| (v.x, v.y)).collect()
}

fn cut(a: P, b: P, t: f64) -> P {
    (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
}

/// A polyline broken into dashes `dash` long with gaps `gap` long (data units).
pub fn dashes(pts: &[P], dash: f64, gap: f64) -> Vec<Vec<P>> {
    let mut out = Vec::new();
    let mut cur = vec![];
    let (mut on, mut left) = (true, dash);
    for w in pts.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut len = (b.0 - a.0).hypot(b.1 - a.1);
        while len > 0.0 {
            let step = left.min(len);
            let q = cut(a, b, step / len);
            if on {
                if cur.is_empty() {
                    cur.push(a);
                }
                cur.push(q);
            }
            left -= step;
            len -= step;
            a = q;
            if left <= 1e-12 {
                if on {
                    out.push(std::mem::take(&mut cur));
                }
                on = !on;
                left = if on { dash } else { gap };
            }
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_the_inside() {
        let r = Rect {
            x0: 0.0,
            x1: 1.0,
            y0: 0.0,
            y1: 1.0,
        };
        let pieces = clip_polyline(&[(-1.0, 0.5), (2.0, 0.5)], &r);
        assert_eq!(pieces, vec![vec![(0.0, 0.5), (1.0, 0.5)]]);
        // Segments wholly beside the box, whose line crosses it, are not drawn at all (parry's
        // own `clip_segment` would return them reversed).
        for (a, b) in [((2.0, 0.5), (3.0, 0.5)), ((-3.0, 0.5), (-2.0, 0.5))] {
            assert_eq!(clip_segment(a, b, &r), None, "{a:?}-{b:?}");
        }
        assert_eq!(
            clip_segment((0.5, -1.0), (0.5, 0.5), &r),
            Some(((0.5, 0.0), (0.5, 0.5)))
        );
        // A square larger than the box clips to the box itself: every vertex on a corner
        // (the unclipped input has the same vertex count, so check where they are).
        let sq = clip_polygon(&[(-1.0, -1.0), (2.0, -1.0), (2.0, 2.0), (-1.0, 2.0)], &r);
        assert_eq!(sq.len(), 4);
        for corner in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
            assert!(sq.contains(&corner), "{corner:?} missing from {sq:?}");
        }
        // A triangle cut by the right edge: its apex outside is replaced by two points on it.
        let tri = clip_polygon(&[(0.2, 0.2), (1.5, 0.5), (0.2, 0.8)], &r);
        assert_eq!(tri.len(), 4, "{tri:?}");
        assert!(
            tri.iter()
                .all(|&(x, y)| (0.0..=1.0).contains(&x) && (0.0..=1.0).contains(&y))
        );
        assert_eq!(
            tri.iter().filter(|p| (p.0 - 1.0).abs() < 1e-12).count(),
            2,
            "{tri:?}"
        );
    }
}
