//! True shapes of bodies and obstacles, as the world file declares them.
//!
//! These are the shapes the judge measures. The controller sees their bounding balls (the
//! `ball` model) or, in its own types, their convex parts (the `shape` model). This folder owns
//! every fact about a shape: parsing and checks, measures, convex parts and outlines, so a new
//! shape is a change here only.

mod outline;
mod parts;
mod polygon;

use super::values::{Angle, Length, Num, Vec2};
use nalgebra::Vector2;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::shape::{Ball, Capsule, Cuboid, SharedShape};
use polygon::{
    min_enclosing_circle, parry_polygon, polygon_centroid, signed_area, straight_tolerance,
};
use serde::{Deserialize, Serialize};

pub use outline::OUTLINE_SUBDIVISIONS;
pub use parts::LocalPart;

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
    /// A polyline of `points` drawn with `thickness`: one box per segment, each lengthened by
    /// half the thickness at an inner joint so that corners close. Not convex: obstacles only.
    Wall {
        /// The polyline's points, at least two.
        points: Vec<Vec2>,
        /// The wall's full thickness.
        thickness: Length,
    },
    /// A union of convex parts, each placed in the obstacle's frame. Obstacles only.
    Compound {
        /// The convex parts.
        parts: Vec<CompoundPart>,
    },
}

/// One part of a [`ShapeSpec::Compound`]: a convex shape at a pose in the obstacle's frame.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CompoundPart {
    /// A convex shape (circle, box, capsule or polygon).
    pub shape: ShapeSpec,
    /// Where its own origin sits in the obstacle's frame.
    #[serde(default)]
    pub offset: Vec2,
    /// How it is turned in the obstacle's frame, radians.
    #[serde(default)]
    pub angle: Angle,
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
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Wall {
        pub points: Vec<Vec2>,
        pub thickness: Length,
    }
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Compound {
        pub parts: Vec<CompoundPart>,
    }
}

/// A parsed shape, checked before it is handed on (so the error keeps the table's position).
fn checked<E: serde::de::Error>(s: ShapeSpec) -> Result<ShapeSpec, E> {
    s.validate().map_err(E::custom)?;
    Ok(s)
}

crate::world::tagged::tagged_deserialize!(ShapeSpec, "type", "a shape", {
    "circle" => |r| fields::Circle::deserialize(r).map(|f| ShapeSpec::Circle { radius: f.radius }),
    "box" => |r| fields::Box::deserialize(r).map(|f| ShapeSpec::Box { half_extents: f.half_extents }),
    "capsule" => |r| fields::Capsule::deserialize(r)
        .map(|f| ShapeSpec::Capsule { half_length: f.half_length, radius: f.radius }),
    "polygon" => |r| fields::Polygon::deserialize(r).map(|f| ShapeSpec::Polygon { vertices: f.vertices }),
    "wall" => |r| fields::Wall::deserialize(r)
        .and_then(|f| checked(ShapeSpec::Wall { points: f.points, thickness: f.thickness })),
    "compound" => |r| fields::Compound::deserialize(r)
        .and_then(|f| checked(ShapeSpec::Compound { parts: f.parts })),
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
    /// The vertices as written.
    pub fn points(&self) -> Vec<Vector2<f64>> {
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
    /// A wall with fewer than two points.
    WallTooShort(usize),
    /// A wall's segment `i` (0-based) has no length.
    WallSegmentEmpty(usize),
    /// A compound with no parts.
    EmptyCompound,
    /// A compound's part `i` (0-based) is itself a wall or a compound.
    NestedPart(usize),
    /// A wall or compound where only a convex shape may be (a body or a debris piece).
    NotConvexBody,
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
            ShapeProblem::WallTooShort(n) => {
                write!(f, "a wall needs at least 2 points, found {n}")
            }
            ShapeProblem::WallSegmentEmpty(i) => write!(
                f,
                "wall points {} and {} (counting from 1) coincide: every segment needs a length",
                i + 1,
                i + 2
            ),
            ShapeProblem::EmptyCompound => write!(f, "a compound needs at least one part"),
            ShapeProblem::NestedPart(i) => write!(
                f,
                "compound part {} (counting from 1) is a wall or a compound; parts are convex \
                 (circle, box, capsule, polygon)",
                i + 1
            ),
            ShapeProblem::NotConvexBody => write!(
                f,
                "a body or debris shape is convex (circle, box, capsule, polygon); walls and \
                 compounds are for obstacles"
            ),
        }
    }
}

impl ShapeSpec {
    /// Checks the shape and returns its polygon vertices in counter-clockwise order, if any.
    pub fn validate(&self) -> Result<(), ShapeProblem> {
        match self {
            ShapeSpec::Polygon { vertices } => {
                parry_polygon(&vertices.points())?;
            }
            ShapeSpec::Wall { points, .. } => parts::check_wall(points)?,
            ShapeSpec::Compound { parts } => {
                if parts.is_empty() {
                    return Err(ShapeProblem::EmptyCompound);
                }
                for (i, p) in parts.iter().enumerate() {
                    if !p.shape.is_convex() {
                        return Err(ShapeProblem::NestedPart(i));
                    }
                    p.shape.validate()?;
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// Whether this is one convex piece (not a wall or a compound).
    pub fn is_convex(&self) -> bool {
        !matches!(self, ShapeSpec::Wall { .. } | ShapeSpec::Compound { .. })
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
            ShapeSpec::Wall { .. } | ShapeSpec::Compound { .. } => {
                let mut pieces = Vec::new();
                for p in self.convex_parts() {
                    let pose = Pose::new(Vector::new(p.offset.x, p.offset.y), p.angle);
                    pieces.push((pose, p.shape.to_parry()?));
                }
                if pieces.is_empty() {
                    return Err(ShapeProblem::EmptyCompound);
                }
                SharedShape::compound(pieces)
            }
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
            ShapeSpec::Wall { .. } | ShapeSpec::Compound { .. } => {
                parts::union_ball(&self.convex_parts())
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
            ShapeSpec::Wall { .. } | ShapeSpec::Compound { .. } => self
                .convex_parts()
                .iter()
                .map(|p| p.farthest_from(Vector2::zeros()))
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
            // Overlaps counted twice; only convex shapes (bodies, debris) need a true area.
            ShapeSpec::Wall { .. } | ShapeSpec::Compound { .. } => {
                self.convex_parts().iter().map(|p| p.shape.area()).sum()
            }
        }
    }
}

#[cfg(test)]
mod tests;
