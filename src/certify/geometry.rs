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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::shape::{ShapeSpec, Vertices};
    use crate::world::values::Num;
    use std::f64::consts::FRAC_PI_2;

    fn at(x: f64, y: f64, angle: f64) -> Kinematics {
        Kinematics {
            position: Vector2::new(x, y),
            angle,
            ..Kinematics::rest()
        }
    }

    fn far(shape: Option<&ShapeSpec>, k: &Kinematics, x: f64, y: f64) -> f64 {
        farthest_distance(shape, k, Vector2::new(x, y))
    }

    /// Each shape's farthest point, posed away from the origin and turned a quarter, against
    /// the answer worked by hand (each differs from the unturned or unplaced shape's).
    #[test]
    fn farthest_distance_is_the_far_vertex_or_cap() {
        let eps = 1e-12;
        // A point body at (4, 5) seen from (1, 1): the 3-4-5 triangle.
        assert!((far(None, &at(4.0, 5.0, 0.3), 1.0, 1.0) - 5.0).abs() < eps);
        let disc = ShapeSpec::Circle { radius: Num(0.5) };
        assert!((far(Some(&disc), &at(4.0, 5.0, 0.3), 1.0, 1.0) - 5.5).abs() < eps);
        // A 2 x 1 box at (2, 0) turned 90 degrees: corners (1.5 | 2.5, +-1).
        let boxed = ShapeSpec::Box {
            half_extents: [Num(1.0), Num(0.5)],
        };
        let d = far(Some(&boxed), &at(2.0, 0.0, FRAC_PI_2), 0.0, 0.0);
        assert!((d - 7.25f64.sqrt()).abs() < eps, "box: {d}");
        // A capsule along y after the turn: ends (0, 2) and (0, 4), plus its radius.
        let capsule = ShapeSpec::Capsule {
            half_length: Num(1.0),
            radius: Num(0.2),
        };
        let d = far(Some(&capsule), &at(0.0, 3.0, FRAC_PI_2), 0.0, 0.0);
        assert!((d - 4.2).abs() < eps, "capsule: {d}");
        // A triangle at (1, 1) turned half round: vertices (1, 1), (0, 1), (1, -1).
        let triangle = ShapeSpec::Polygon {
            vertices: Vertices(vec![
                [Num(0.0), Num(0.0)],
                [Num(1.0), Num(0.0)],
                [Num(0.0), Num(2.0)],
            ]),
        };
        let d = far(
            Some(&triangle),
            &at(1.0, 1.0, std::f64::consts::PI),
            0.0,
            0.0,
        );
        assert!((d - 2f64.sqrt()).abs() < eps, "polygon: {d}");
        // A wall from (0, 0) to (2, 0), 0.2 thick, at (1, 1) turned 90 degrees: seen from
        // (1, -2), which is (-3, 0) in its frame, the far corners are (2, +-0.1).
        let wall = ShapeSpec::Wall {
            points: vec![[Num(0.0), Num(0.0)], [Num(2.0), Num(0.0)]],
            thickness: Num(0.2),
        };
        let d = far(Some(&wall), &at(1.0, 1.0, FRAC_PI_2), 1.0, -2.0);
        assert!((d - 25.01f64.sqrt()).abs() < eps, "wall: {d}");
    }

    /// Seen from eight far points around it, each vertex (or round end) of a posed shape is the
    /// farthest in turn, so a vertex the code forgot or misplaced shows from one side.
    #[test]
    fn farthest_distance_sees_every_vertex_from_some_side() {
        let boxed = ShapeSpec::Box {
            half_extents: [Num(1.0), Num(0.5)],
        };
        let capsule = ShapeSpec::Capsule {
            half_length: Num(1.0),
            radius: Num(0.2),
        };
        // Posed at (2, 0) turned 90 degrees, worked by hand: the box's corners and the
        // capsule's ends in the world.
        let box_corners = [(1.5, 1.0), (2.5, 1.0), (1.5, -1.0), (2.5, -1.0)];
        let capsule_ends = [(2.0, 1.0), (2.0, -1.0)];
        let k = at(2.0, 0.0, FRAC_PI_2);
        for i in 0..8 {
            let a = i as f64 * std::f64::consts::FRAC_PI_4 + 0.1;
            let (px, py) = (2.0 + 10.0 * a.cos(), 10.0 * a.sin());
            let from = |pts: &[(f64, f64)]| {
                pts.iter()
                    .map(|(x, y)| (x - px).hypot(y - py))
                    .fold(0.0, f64::max)
            };
            let d = far(Some(&boxed), &k, px, py);
            assert!((d - from(&box_corners)).abs() < 1e-12, "box from {a}: {d}");
            let d = far(Some(&capsule), &k, px, py);
            assert!(
                (d - from(&capsule_ends) - 0.2).abs() < 1e-12,
                "capsule from {a}: {d}"
            );
        }
    }
}
