//! The `shape` model's view of the obstacles: the world's convex parts turned into the
//! controller's own types once per run, and each obstacle's pose from its motion law per sample.

use crate::control::shape::{Convex, ObstaclePose, Part};
use crate::world::World;
use crate::world::shape::{LocalPart, ShapeSpec};
use nalgebra::{UnitComplex, Vector2};

/// Every obstacle's convex parts, in world order, in the controller's terms.
pub fn controller_parts(world: &World) -> Vec<Part> {
    world
        .obstacles
        .iter()
        .enumerate()
        .flat_map(|(j, o)| {
            o.shape
                .convex_parts()
                .into_iter()
                .filter_map(move |p| convex(&p).map(|c| Part::new(j, c)))
        })
        .collect()
}

/// One world part as the controller's convex shape, in the obstacle's frame.
fn convex(p: &LocalPart) -> Option<Convex> {
    let rot = UnitComplex::new(p.angle);
    Some(match &p.shape {
        ShapeSpec::Circle { radius } => Convex::Circle {
            center: p.offset,
            radius: radius.0,
        },
        ShapeSpec::Box { half_extents } => Convex::Box {
            center: p.offset,
            rotation: rot,
            half: Vector2::new(half_extents[0].0, half_extents[1].0),
        },
        ShapeSpec::Capsule {
            half_length,
            radius,
        } => Convex::Capsule {
            a: p.place(Vector2::new(-half_length.0, 0.0)),
            b: p.place(Vector2::new(half_length.0, 0.0)),
            radius: radius.0,
        },
        ShapeSpec::Polygon { .. } => Convex::Polygon {
            vertices: p
                .shape
                .ccw_vertices()?
                .into_iter()
                .map(|v| p.place(v))
                .collect(),
        },
        ShapeSpec::Wall { .. } | ShapeSpec::Compound { .. } => return None,
    })
}

/// Each obstacle's pose and twist at `t`, from its motion law (never the engine's state).
pub fn observe_poses(world: &World, t: f64, out: &mut [ObstaclePose]) {
    for (o, slot) in world.obstacles.iter().zip(out) {
        let k = o.kinematics(t);
        *slot = ObstaclePose {
            position: k.position,
            angle: k.angle,
            velocity: k.velocity,
            spin: k.spin,
        };
    }
}
