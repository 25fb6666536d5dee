//! True shapes of bodies and obstacles, as the world file declares them.
//!
//! These are the shapes the judge measures; the controller only ever sees their bounding balls.

use super::values::{Length, Num, Vec2};
use nalgebra::Vector2;
use parry2d_f64::math::Vector;
use parry2d_f64::shape::{Ball, Capsule, ConvexPolygon, Cuboid, SharedShape};
use serde::{Deserialize, Serialize};

/// A shape in its local frame (the reference point is the local origin).
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ShapeSpec {
    /// A disc of the given radius.
    Circle {
        /// Radius.
        radius: Length,
    },
    /// An axis-aligned box (in its local frame) given by half-extents, as parry's `Cuboid`.
    Box {
        /// Half-width and half-height.
        half_extents: [Length; 2],
    },
    /// A segment from `(-half_length, 0)` to `(half_length, 0)` grown by `radius`.
    Capsule {
        /// Half the segment's length.
        half_length: Length,
        /// Radius about the segment.
        radius: Length,
    },
    /// A convex polygon; vertices in either winding order, at least three.
    Polygon {
        /// The vertices.
        vertices: Vertices,
    },
}

mod fields {
    //! Each variant's fields, read straight from the table after its `type`.
    use super::*;
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Circle {
        pub radius: Length,
    }
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Box {
        pub half_extents: [Length; 2],
    }
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Capsule {
        pub half_length: Length,
        pub radius: Length,
    }
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Polygon {
        pub vertices: Vertices,
    }
}

crate::world::tagged::tagged_deserialize!(ShapeSpec, "type", "a shape", {
    "circle" => |r| fields::Circle::deserialize(r).map(|f| ShapeSpec::Circle { radius: f.radius }),
    "box" => |r| fields::Box::deserialize(r).map(|f| ShapeSpec::Box { half_extents: f.half_extents }),
    "capsule" => |r| fields::Capsule::deserialize(r)
        .map(|f| ShapeSpec::Capsule { half_length: f.half_length, radius: f.radius }),
    "polygon" => |r| fields::Polygon::deserialize(r).map(|f| ShapeSpec::Polygon { vertices: f.vertices }),
});

/// Most vertices a polygon may have: enough for any hand-written shape or a fine circle, few
/// enough that the judge's per-step polygon queries stay cheap.
pub const MAX_VERTICES: usize = 1024;

/// Polygon vertices, checked as they are parsed (so the error has a position) by building the
/// very parry polygon the engine and the judge will use: what parses is what runs.
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(transparent)]
pub struct Vertices(pub Vec<Vec2>);

impl<'de> Deserialize<'de> for Vertices {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vertices(Vec::<Vec2>::deserialize(d)?);
        parry_polygon(&v.points()).map_err(serde::de::Error::custom)?;
        Ok(v)
    }
}

impl Vertices {
    fn points(&self) -> Vec<Vector2<f64>> {
        self.0
            .iter()
            .map(|p| Vector2::new(p[0].0, p[1].0))
            .collect()
    }
}

/// Why a shape cannot be built.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeProblem {
    /// Fewer than three vertices.
    TooFewVertices(usize),
    /// The polygon turns both ways, repeats a vertex, or winds more than once.
    NotConvex,
    /// More than [`MAX_VERTICES`] vertices.
    TooManyVertices(usize),
    /// Vertex `i` (0-based) turns so little that parry would drop it, changing the shape.
    NearlyStraight(usize),
}

impl std::fmt::Display for ShapeProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShapeProblem::TooFewVertices(n) => {
                write!(f, "a polygon needs at least 3 vertices, found {n}")
            }
            ShapeProblem::NotConvex => write!(
                f,
                "the polygon is not convex (its vertices must turn one way only, without repeats)"
            ),
            ShapeProblem::TooManyVertices(n) => write!(
                f,
                "a polygon has at most {MAX_VERTICES} vertices, found {n}"
            ),
            ShapeProblem::NearlyStraight(i) => write!(
                f,
                "vertex {} (counting from 1) is nearly in line with its neighbours: the edges \
                 there must turn by more than {:.1e} rad, or the vertex be left out",
                i + 1,
                straight_tolerance()
            ),
        }
    }
}

impl ShapeSpec {
    /// Checks the shape and returns its polygon vertices in counter-clockwise order, if any.
    pub fn validate(&self) -> Result<(), ShapeProblem> {
        if let ShapeSpec::Polygon { vertices } = self {
            parry_polygon(&vertices.points())?;
        }
        Ok(())
    }

    /// The parry shape, for the engine and the judge. Call after [`ShapeSpec::validate`].
    pub fn to_parry(&self) -> Result<SharedShape, ShapeProblem> {
        Ok(match self {
            ShapeSpec::Circle { radius } => SharedShape::new(Ball::new(radius.0)),
            ShapeSpec::Box { half_extents } => SharedShape::new(Cuboid::new(Vector::new(
                half_extents[0].0,
                half_extents[1].0,
            ))),
            ShapeSpec::Capsule {
                half_length,
                radius,
            } => SharedShape::new(Capsule::new(
                Vector::new(-half_length.0, 0.0),
                Vector::new(half_length.0, 0.0),
                radius.0,
            )),
            ShapeSpec::Polygon { vertices } => SharedShape::new(parry_polygon(&vertices.points())?),
        })
    }

    /// Local bounding ball (center in the local frame, radius): the smallest enclosing circle
    /// of the shape, which the controller inflates obstacles with (Assumption 2.1).
    pub fn bounding_ball(&self) -> (Vector2<f64>, f64) {
        match self {
            ShapeSpec::Circle { radius } => (Vector2::zeros(), radius.0),
            ShapeSpec::Box { half_extents } => {
                (Vector2::zeros(), half_extents[0].0.hypot(half_extents[1].0))
            }
            ShapeSpec::Capsule {
                half_length,
                radius,
            } => (Vector2::zeros(), half_length.0 + radius.0),
            ShapeSpec::Polygon { vertices } => {
                let pts = vertices.points();
                min_enclosing_circle(&pts)
            }
        }
    }

    /// Largest distance from the local origin to any point of the shape (`R_A` in DESIGN §2.5).
    pub fn reach_from_origin(&self) -> f64 {
        match self {
            ShapeSpec::Polygon { vertices } => vertices
                .0
                .iter()
                .map(|p| p[0].0.hypot(p[1].0))
                .fold(0.0, f64::max),
            _ => self.bounding_ball().1,
        }
    }

    /// Area centroid of the shape in its local frame (where rapier puts the center of mass).
    pub fn centroid(&self) -> Vector2<f64> {
        match self {
            ShapeSpec::Polygon { vertices } => {
                let pts = vertices.points();
                polygon_centroid(&pts)
            }
            _ => Vector2::zeros(),
        }
    }

    /// The same shape moved so that its centroid is the local origin.
    pub fn centered(&self) -> ShapeSpec {
        match self {
            ShapeSpec::Polygon { vertices } => {
                let c = self.centroid();
                ShapeSpec::Polygon {
                    vertices: Vertices(
                        vertices
                            .0
                            .iter()
                            .map(|p| [Num(p[0].0 - c.x), Num(p[1].0 - c.y)])
                            .collect(),
                    ),
                }
            }
            other => other.clone(),
        }
    }

    /// Area of the shape, used to turn a mass into a density for rapier.
    pub fn area(&self) -> f64 {
        match self {
            ShapeSpec::Circle { radius } => std::f64::consts::PI * radius.0 * radius.0,
            ShapeSpec::Box { half_extents } => 4.0 * half_extents[0].0 * half_extents[1].0,
            ShapeSpec::Capsule {
                half_length,
                radius,
            } => 4.0 * half_length.0 * radius.0 + std::f64::consts::PI * radius.0 * radius.0,
            ShapeSpec::Polygon { vertices } => {
                let pts = vertices.points();
                signed_area(&pts).abs()
            }
        }
    }
}

fn signed_area(p: &[Vector2<f64>]) -> f64 {
    let n = p.len();
    (0..n).map(|i| p[i].perp(&p[(i + 1) % n])).sum::<f64>() / 2.0
}

fn polygon_centroid(p: &[Vector2<f64>]) -> Vector2<f64> {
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
fn straight_tolerance() -> f64 {
    (1.0 - f64::EPSILON.sqrt()).acos()
}

/// The one polygon check: at most [`MAX_VERTICES`], strictly convex, and kept whole by parry
/// (it drops nearly collinear vertices, which once let a polygon pass `vcz check` and then
/// fail or change in `vcz run`).
fn parry_polygon(p: &[Vector2<f64>]) -> Result<ConvexPolygon, ShapeProblem> {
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
fn ccw_convex(p: &[Vector2<f64>]) -> Result<Vec<Vector2<f64>>, ShapeProblem> {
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
fn min_enclosing_circle(p: &[Vector2<f64>]) -> (Vector2<f64>, f64) {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(v: &[[f64; 2]]) -> ShapeSpec {
        ShapeSpec::Polygon {
            vertices: Vertices(v.iter().map(|p| [Num(p[0]), Num(p[1])]).collect()),
        }
    }

    #[test]
    fn convexity_is_checked() {
        assert!(poly(&[[0., 0.], [1., 0.], [0., 1.]]).validate().is_ok());
        assert!(poly(&[[0., 0.], [0., 1.], [1., 0.]]).validate().is_ok());
        assert_eq!(
            poly(&[[0., 0.], [2., 0.], [1., 0.5], [2., 2.], [0., 2.]]).validate(),
            Err(ShapeProblem::NotConvex)
        );
        assert_eq!(
            poly(&[[0., 0.], [1., 0.]]).validate(),
            Err(ShapeProblem::TooFewVertices(2))
        );
    }

    fn regular(n: usize, r: f64) -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                [r * a.cos(), r * a.sin()]
            })
            .collect()
    }

    /// What validates is what parry builds, vertex for vertex, up to the limit.
    #[test]
    fn a_valid_polygon_is_the_parry_polygon() {
        for n in [3, 100, MAX_VERTICES] {
            let p = poly(&regular(n, 0.2));
            assert!(p.validate().is_ok(), "{n}");
            let shape = p.to_parry().expect("builds");
            let parry = shape.as_convex_polygon().expect("polygon");
            assert_eq!(parry.points().len(), n);
        }
        for n in [MAX_VERTICES + 1, 100_000] {
            assert_eq!(
                poly(&regular(n, 0.2)).validate(),
                Err(ShapeProblem::TooManyVertices(n))
            );
        }
    }

    /// A vertex parry would drop (nearly in line with its neighbours) once passed the check
    /// and was then silently left out of the simulated shape, or failed the run.
    #[test]
    fn a_vertex_parry_would_drop_is_refused_and_named() {
        let bulge = [[0., 0.], [1., 0.], [1.0 + 1e-9, 0.5], [1., 1.], [0., 1.]];
        let cw: Vec<[f64; 2]> = bulge.iter().rev().copied().collect();
        // Either winding names the same vertex, in the file's own order.
        let [a, b] = [poly(&bulge).validate(), poly(&cw).validate()];
        assert_eq!(a, Err(ShapeProblem::NearlyStraight(2)));
        assert_eq!(b, Err(ShapeProblem::NearlyStraight(2)));
        let msg = a.unwrap_err().to_string();
        assert!(
            msg.contains("nearly in line") && msg.contains("1.7e-4"),
            "{msg}"
        );
    }

    #[test]
    fn enclosing_circle_contains_vertices_and_is_tight() {
        let tri = [[0.0, 0.0], [1.0, 0.0], [0.3, 0.6]];
        let (c, r) = poly(&tri).bounding_ball();
        for p in tri {
            assert!((Vector2::new(p[0], p[1]) - c).norm() <= r);
        }
        // Obtuse-free triangle: circumcircle; it is smaller than the vertex-centroid circle.
        let centroid = Vector2::new(1.3 / 3.0, 0.2);
        let loose = tri
            .iter()
            .map(|p| (Vector2::new(p[0], p[1]) - centroid).norm())
            .fold(0.0, f64::max);
        assert!(r < loose);
    }
}
