//! Exact distances between true shapes with parry (glam only at this boundary).

use crate::world::Kinematics;
use crate::world::shape::ShapeSpec;
use nalgebra::{Rotation2, Vector2};
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::Shape;

fn pose(k: &Kinematics) -> Pose {
    Pose::new(Vector::new(k.position.x, k.position.y), k.angle)
}

/// Signed distance between two posed shapes: the gap when apart, minus the penetration depth
/// when overlapping (`query::distance` alone clamps at 0).
pub fn signed_distance(a: &dyn Shape, ka: &Kinematics, b: &dyn Shape, kb: &Kinematics) -> f64 {
    let (pa, pb) = (pose(ka), pose(kb));
    match query::distance(&pa, a, &pb, b) {
        Ok(d) if d.distance > 0.0 => d.distance,
        Ok(_) => match query::contact(&pa, a, &pb, b, 0.0) {
            Ok(Some(c)) => c.dist.min(0.0),
            _ => 0.0,
        },
        Err(_) => f64::NAN,
    }
}

/// Largest distance from `point` to any point of the posed true shape (whole-shape reach).
/// Exact: the farthest point of a convex shape is a vertex, or an end cap's far side.
pub fn farthest_distance(shape: Option<&ShapeSpec>, k: &Kinematics, point: Vector2<f64>) -> f64 {
    let rot = Rotation2::new(k.angle);
    let at = |local: Vector2<f64>| (k.position + rot * local - point).norm();
    match shape {
        None => at(Vector2::zeros()),
        Some(ShapeSpec::Circle { radius }) => at(Vector2::zeros()) + radius.0,
        Some(ShapeSpec::Box { half_extents }) => {
            let (hx, hy) = (half_extents[0].0, half_extents[1].0);
            [(hx, hy), (hx, -hy), (-hx, hy), (-hx, -hy)]
                .into_iter()
                .map(|(x, y)| at(Vector2::new(x, y)))
                .fold(0.0, f64::max)
        }
        Some(ShapeSpec::Capsule {
            half_length,
            radius,
        }) => {
            at(Vector2::new(half_length.0, 0.0)).max(at(Vector2::new(-half_length.0, 0.0)))
                + radius.0
        }
        Some(ShapeSpec::Polygon { vertices }) => vertices
            .0
            .iter()
            .map(|p| at(Vector2::new(p[0].0, p[1].0)))
            .fold(0.0, f64::max),
        Some(s @ (ShapeSpec::Wall { .. } | ShapeSpec::Compound { .. })) => {
            let local = rot.inverse() * (point - k.position);
            s.convex_parts()
                .iter()
                .map(|p| p.farthest_from(local))
                .fold(0.0, f64::max)
        }
    }
}
