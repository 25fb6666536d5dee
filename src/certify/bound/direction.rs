//! Which direction to bound a pair of pieces along. Any direction gives a valid bound (see
//! the parent module); these only choose a good one: the exact answer's direction where it is
//! cheap to know, parry's contact normal otherwise, and a search among the few directions the
//! exact answer is among where parry's normal is loose.

use super::{Posed, along};
use nalgebra::Vector2;
use parry2d_f64::query;

/// The direction from `a` toward `b` to bound along, with parry's f64 distance of the pair
/// when it was asked: between the centres when both cores are single points (then it is the
/// best), else parry's contact normal, else between the balls.
pub(super) fn direction(a: &Posed, b: &Posed) -> Option<(Vector2<f64>, f64)> {
    let unit = |d: Vector2<f64>| {
        let n = d.norm();
        (n > 0.0 && n.is_finite()).then(|| d / n)
    };
    let centres = || unit(b.ball().0 - a.ball().0).map(|n| (n, f64::NAN));
    match (a.piece.points.len(), b.piece.points.len()) {
        (1, 1) => return centres(),
        // A point core against a segment or a polygon: toward its nearest boundary point
        // (outside the core; inside, the bound is not positive whichever way).
        (1, _) => {
            let c = a.world(a.piece.points[0]);
            return unit(nearest(b, c) - c)
                .map(|n| (n, f64::NAN))
                .or_else(centres);
        }
        (_, 1) => {
            let c = b.world(b.piece.points[0]);
            return unit(c - nearest(a, c))
                .map(|n| (n, f64::NAN))
                .or_else(centres);
        }
        _ => {}
    }
    let (pa, pb) = (a.pose(), b.pose());
    match query::contact(
        &pa,
        a.piece.shape.as_ref(),
        &pb,
        b.piece.shape.as_ref(),
        f64::MAX / 4.0,
    ) {
        Ok(Some(c)) => {
            let n = Vector2::new(c.normal1.x, c.normal1.y);
            unit(n).map(|n| (n, c.dist)).or_else(centres)
        }
        _ => centres(),
    }
}

/// The nearest point to `c` on the boundary of a posed core (its edges; f64, for choosing a
/// direction only).
fn nearest(p: &Posed, c: Vector2<f64>) -> Vector2<f64> {
    let k = p.piece.points.len();
    let edges = if k == 2 { 1 } else { k };
    (0..edges)
        .map(|i| {
            let (a, b) = (
                p.world(p.piece.points[i]),
                p.world(p.piece.points[(i + 1) % k]),
            );
            let e = b - a;
            let t = ((c - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
            if t.is_finite() { a + e * t } else { a }
        })
        .min_by(|x, y| (x - c).norm_squared().total_cmp(&(y - c).norm_squared()))
        .unwrap_or(c)
}

/// Where parry's normal is loose (a graze: GJK's normal is only as good as its distance
/// tolerance allows), the best of the directions the exact answer is among: the normals of the
/// edges at the few core points most extreme along `n`, and the differences of those points.
pub(super) fn polish(a: &Posed, b: &Posed, n: Vector2<f64>, first: f64) -> f64 {
    let top = |p: &Posed, dir: Vector2<f64>| {
        let mut idx: Vec<usize> = (0..p.piece.points.len()).collect();
        let key = |i: &usize| dir.dot(&p.world(p.piece.points[*i]));
        idx.sort_by(|i, j| key(j).total_cmp(&key(i)));
        idx.truncate(3);
        idx
    };
    let (ta, tb) = (top(a, n), top(b, -n));
    let mut dirs: Vec<Vector2<f64>> = Vec::new();
    for (p, t) in [(a, &ta), (b, &tb)] {
        let k = p.piece.points.len();
        for &i in t.iter() {
            for j in [(i + 1) % k, (i + k - 1) % k] {
                if k >= 2 && j != i {
                    let e = p.world(p.piece.points[j]) - p.world(p.piece.points[i]);
                    dirs.push(Vector2::new(-e.y, e.x));
                    dirs.push(Vector2::new(e.y, -e.x));
                }
            }
        }
    }
    for &i in &ta {
        for &j in &tb {
            dirs.push(b.world(b.piece.points[j]) - a.world(a.piece.points[i]));
        }
    }
    dirs.into_iter()
        .filter_map(|d| {
            let len = d.norm();
            (len > 0.0 && len.is_finite()).then(|| along(a, b, d / len))
        })
        .fold(first, f64::max)
}
