//! Outlines of true shapes for figures and the replay page, from parry's `to_polyline`: the
//! one drawing of each shape type, so a figure draws what the judge measures.

use super::{LocalPart, ShapeSpec};
use nalgebra::{Rotation2, Vector2};
use parry2d_f64::math::Vector;
use parry2d_f64::shape::{Ball, Capsule, Cuboid};

/// Segments per full turn of a round outline (a capsule's two ends share one turn).
pub const OUTLINE_SUBDIVISIONS: u32 = 96;

impl ShapeSpec {
    /// One closed outline per convex part (last vertex not repeated), in the shape's frame.
    pub fn outlines(&self) -> Vec<Vec<Vector2<f64>>> {
        self.convex_parts().iter().map(part_outline).collect()
    }

    /// [`ShapeSpec::outlines`] at pose `(position, angle)`.
    pub fn outlines_at(&self, position: Vector2<f64>, angle: f64) -> Vec<Vec<Vector2<f64>>> {
        let rot = Rotation2::new(angle);
        self.outlines()
            .into_iter()
            .map(|o| o.into_iter().map(|p| position + rot * p).collect())
            .collect()
    }
}

fn part_outline(part: &LocalPart) -> Vec<Vector2<f64>> {
    let local: Vec<Vector> = match &part.shape {
        ShapeSpec::Circle { radius } => Ball::new(radius.0).to_polyline(OUTLINE_SUBDIVISIONS),
        ShapeSpec::Box { half_extents } => {
            Cuboid::new(Vector::new(half_extents[0].0, half_extents[1].0)).to_polyline()
        }
        ShapeSpec::Capsule {
            half_length,
            radius,
        } => Capsule::new(
            Vector::new(-half_length.0, 0.0),
            Vector::new(half_length.0, 0.0),
            radius.0,
        )
        .to_polyline(OUTLINE_SUBDIVISIONS / 4),
        ShapeSpec::Polygon { vertices } => vertices
            .points()
            .into_iter()
            .map(|p| Vector::new(p.x, p.y))
            .collect(),
        ShapeSpec::Wall { .. } | ShapeSpec::Compound { .. } => Vec::new(),
    };
    local
        .into_iter()
        .map(|p| part.place(Vector2::new(p.x, p.y)))
        .collect()
}
