//! Walls and compounds as convex parts, and the measures of a union of parts.

use super::polygon::{ccw_convex, min_enclosing_circle};
use super::{ShapeProblem, ShapeSpec};
use crate::world::values::{Num, Vec2};
use nalgebra::{Rotation2, Vector2};

/// Shortest wall segment, m: below it a segment has no direction to draw a box along.
const MIN_SEGMENT: f64 = 1e-9;

/// One convex piece of a shape, placed in the shape's own frame.
#[derive(Clone, Debug, PartialEq)]
pub struct LocalPart {
    /// Where the piece's origin sits.
    pub offset: Vector2<f64>,
    /// How the piece is turned, radians.
    pub angle: f64,
    /// The piece (never a wall or a compound).
    pub shape: ShapeSpec,
}

impl LocalPart {
    /// A piece's point `p` (in the piece's frame) in the shape's frame.
    pub fn place(&self, p: Vector2<f64>) -> Vector2<f64> {
        self.offset + Rotation2::new(self.angle) * p
    }

    /// Largest distance from `point` (shape frame) to the piece: a vertex, or a round end's
    /// far side.
    pub fn farthest_from(&self, point: Vector2<f64>) -> f64 {
        let at = |p: Vector2<f64>| (self.place(p) - point).norm();
        match &self.shape {
            ShapeSpec::Circle { radius } => at(Vector2::zeros()) + radius.0,
            ShapeSpec::Box { half_extents } => {
                let (x, y) = (half_extents[0].0, half_extents[1].0);
                [(x, y), (x, -y), (-x, y), (-x, -y)]
                    .into_iter()
                    .map(|(a, b)| at(Vector2::new(a, b)))
                    .fold(0.0, f64::max)
            }
            ShapeSpec::Capsule {
                half_length,
                radius,
            } => {
                let l = half_length.0;
                at(Vector2::new(l, 0.0)).max(at(Vector2::new(-l, 0.0))) + radius.0
            }
            ShapeSpec::Polygon { vertices } => {
                vertices.points().into_iter().map(at).fold(0.0, f64::max)
            }
            ShapeSpec::Wall { .. } | ShapeSpec::Compound { .. } => f64::NAN,
        }
    }
}

impl ShapeSpec {
    /// The convex pieces this shape is made of, in its own frame: itself for a convex shape,
    /// one box per segment for a wall, the parts of a compound. One avoid row each.
    pub fn convex_parts(&self) -> Vec<LocalPart> {
        match self {
            ShapeSpec::Wall { points, thickness } => wall_boxes(points, thickness.0),
            ShapeSpec::Compound { parts } => parts
                .iter()
                .map(|p| LocalPart {
                    offset: Vector2::new(p.offset[0].0, p.offset[1].0),
                    angle: p.angle.0,
                    shape: p.shape.clone(),
                })
                .collect(),
            convex => vec![LocalPart {
                offset: Vector2::zeros(),
                angle: 0.0,
                shape: convex.clone(),
            }],
        }
    }

    /// A polygon's vertices counter-clockwise (the order the controller's geometry wants).
    pub fn ccw_vertices(&self) -> Option<Vec<Vector2<f64>>> {
        match self {
            ShapeSpec::Polygon { vertices } => ccw_convex(&vertices.points()).ok(),
            _ => None,
        }
    }
}

/// A wall's checks: two points or more, no empty segment.
pub(super) fn check_wall(points: &[Vec2]) -> Result<(), ShapeProblem> {
    if points.len() < 2 {
        return Err(ShapeProblem::WallTooShort(points.len()));
    }
    for (i, w) in points.windows(2).enumerate() {
        if (v(&w[1]) - v(&w[0])).norm() < MIN_SEGMENT {
            return Err(ShapeProblem::WallSegmentEmpty(i));
        }
    }
    Ok(())
}

fn v(p: &Vec2) -> Vector2<f64> {
    Vector2::new(p[0].0, p[1].0)
}

/// One box per segment, `thickness` wide, lengthened by `thickness / 2` past each inner joint
/// (so a corner of any angle up to a right angle is closed), flush at the wall's two ends. A
/// closed wall (last point on the first) has no ends: its closing joint is an inner joint too,
/// or the corner there would keep a `thickness / 2` square notch that the engine, the judge and
/// the controller would all see as free space.
fn wall_boxes(points: &[Vec2], thickness: f64) -> Vec<LocalPart> {
    let n = points.len();
    let half_t = thickness / 2.0;
    let closed = n >= 4 && (v(&points[n - 1]) - v(&points[0])).norm() < MIN_SEGMENT;
    (0..n.saturating_sub(1))
        .map(|i| {
            let (a, b) = (v(&points[i]), v(&points[i + 1]));
            let dir = (b - a).normalize();
            let back = if i > 0 || closed { half_t } else { 0.0 };
            let ahead = if i + 2 < n || closed { half_t } else { 0.0 };
            let (a, b) = (a - dir * back, b + dir * ahead);
            LocalPart {
                offset: (a + b) / 2.0,
                angle: dir.y.atan2(dir.x),
                shape: ShapeSpec::Box {
                    half_extents: [Num((b - a).norm() / 2.0), Num(half_t)],
                },
            }
        })
        .collect()
}

/// A ball containing every part: about the centre of the parts' balls' centres, out to the
/// farthest part. Not the smallest, but it contains the union (the `ball` model's view).
pub(super) fn union_ball(parts: &[LocalPart]) -> (Vector2<f64>, f64) {
    let centres: Vec<Vector2<f64>> = parts
        .iter()
        .map(|p| p.place(p.shape.bounding_ball().0))
        .collect();
    if centres.is_empty() {
        return (Vector2::zeros(), 0.0);
    }
    let (c, _) = min_enclosing_circle(&centres);
    let r = parts.iter().map(|p| p.farthest_from(c)).fold(0.0, f64::max);
    (c, r * (1.0 + 1e-12) + 1e-12)
}
