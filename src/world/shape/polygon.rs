//! Convex polygon checks and measures: what parses is what parry builds.

use super::{MAX_VERTICES, ShapeProblem};
use nalgebra::Vector2;
use parry2d_f64::math::Vector;
use parry2d_f64::shape::ConvexPolygon;

pub(super) fn signed_area(p: &[Vector2<f64>]) -> f64 {
    let n = p.len();
    (0..n).map(|i| p[i].perp(&p[(i + 1) % n])).sum::<f64>() / 2.0
}

pub(super) fn polygon_centroid(p: &[Vector2<f64>]) -> Vector2<f64> {
    let n = p.len();
    let a = signed_area(p);
    if n < 3 || a.abs() < 1e-300 {
        return p.iter().sum::<Vector2<f64>>() / (n.max(1) as f64);
    }
    let mut c = Vector2::zeros();
    for i in 0..n {
        let (p0, p1) = (p[i], p[(i + 1) % n]);
        c += (p0 + p1) * p0.perp(&p1);
    }
    c / (6.0 * a)
}

/// The smallest turn parry keeps: `from_convex_polyline` drops a vertex whose edge normals
/// have a dot product above `1 - sqrt(eps)`, an angle of about 1.7e-4 rad.
pub(super) fn straight_tolerance() -> f64 {
    (1.0 - f64::EPSILON.sqrt()).acos()
}

/// The one polygon check: at most [`MAX_VERTICES`], strictly convex, and kept whole by parry
/// (it drops nearly collinear vertices, which once let a polygon pass `vcz check` and then
/// fail or change in `vcz run`).
pub(super) fn parry_polygon(p: &[Vector2<f64>]) -> Result<ConvexPolygon, ShapeProblem> {
    if p.len() > MAX_VERTICES {
        return Err(ShapeProblem::TooManyVertices(p.len()));
    }
    let ccw = ccw_convex(p)?;
    let flipped = ccw.first() != p.first();
    let pts: Vec<Vector> = ccw.iter().map(|q| Vector::new(q.x, q.y)).collect();
    let poly = ConvexPolygon::from_convex_polyline(pts).ok_or(ShapeProblem::NotConvex)?;
    if poly.points().len() == ccw.len() {
        return Ok(poly);
    }
    // Name the first vertex parry dropped, in the file's order.
    let kept = poly.points();
    let dropped = (0..ccw.len())
        .find(|&i| !kept.iter().any(|k| k.x == ccw[i].x && k.y == ccw[i].y))
        .unwrap_or(0);
    Err(ShapeProblem::NearlyStraight(if flipped {
        ccw.len() - 1 - dropped
    } else {
        dropped
    }))
}

/// Returns the vertices counter-clockwise if they form a strictly convex, simple polygon.
pub(super) fn ccw_convex(p: &[Vector2<f64>]) -> Result<Vec<Vector2<f64>>, ShapeProblem> {
    let n = p.len();
    if n < 3 {
        return Err(ShapeProblem::TooFewVertices(n));
    }
    let area = signed_area(p);
    if area.abs() < 1e-12 {
        return Err(ShapeProblem::NotConvex);
    }
    let sign = area.signum();
    let mut turning = 0.0;
    for i in 0..n {
        let a = p[(i + 1) % n] - p[i];
        let b = p[(i + 2) % n] - p[(i + 1) % n];
        if a.norm() < 1e-12 || a.perp(&b) * sign <= 0.0 {
            return Err(ShapeProblem::NotConvex);
        }
        turning += a.perp(&b).atan2(a.dot(&b));
    }
    // A star winds twice while turning one way at every vertex.
    if (turning.abs() - std::f64::consts::TAU).abs() > 1e-6 {
        return Err(ShapeProblem::NotConvex);
    }
    let mut v = p.to_vec();
    if sign < 0.0 {
        v.reverse();
    }
    Ok(v)
}

/// Smallest circle enclosing a point set (Welzl's idea, iterative; fine for a few vertices).
pub(super) fn min_enclosing_circle(p: &[Vector2<f64>]) -> (Vector2<f64>, f64) {
    let inside =
        |c: &Vector2<f64>, r: f64, q: &Vector2<f64>| (q - c).norm() <= r * (1.0 + 1e-12) + 1e-12;
    let mut c = p[0];
    let mut r = 0.0;
    for i in 1..p.len() {
        if inside(&c, r, &p[i]) {
            continue;
        }
        c = p[i];
        r = 0.0;
        for j in 0..i {
            if inside(&c, r, &p[j]) {
                continue;
            }
            c = (p[i] + p[j]) / 2.0;
            r = (p[i] - c).norm();
            for k in 0..j {
                if inside(&c, r, &p[k]) {
                    continue;
                }
                (c, r) = circumcircle(p[i], p[j], p[k]);
            }
        }
    }
    // Grow by a hair so that rounding never puts a vertex outside.
    (c, r * (1.0 + 1e-12) + 1e-12)
}

fn circumcircle(a: Vector2<f64>, b: Vector2<f64>, c: Vector2<f64>) -> (Vector2<f64>, f64) {
    let (ab, ac) = (b - a, c - a);
    let d = 2.0 * ab.perp(&ac);
    if d.abs() < 1e-300 {
        // Collinear: the circle on the farthest pair.
        let pairs = [(a, b), (a, c), (b, c)];
        let (p, q) = pairs
            .into_iter()
            .max_by(|x, y| (x.0 - x.1).norm().total_cmp(&(y.0 - y.1).norm()))
            .unwrap_or((a, b));
        let m = (p + q) / 2.0;
        return (m, (p - m).norm());
    }
    let ux = (ac.y * ab.norm_squared() - ab.y * ac.norm_squared()) / d;
    let uy = (ab.x * ac.norm_squared() - ac.x * ab.norm_squared()) / d;
    let u = Vector2::new(ux, uy);
    (a + u, u.norm())
}
