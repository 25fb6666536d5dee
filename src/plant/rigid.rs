//! A rapier2d rigid body pushed by forces, among fixed walls, kinematic obstacles and debris.
//!
//! The body's mass, actuator `B`, friction, contacts and wind are all unknown to the
//! controller. Obstacles are placed by their motion law at every step (kinematic
//! position-based bodies), so the engine's poses are exactly the world's `b(t)`.

use super::engine::{Drive, Engine, WholeStep};
use super::{Applied, Plant, PlantError};
use crate::world::rigid::{RigidSpec, Rotation};
use crate::world::shape::ShapeSpec;
use crate::world::time::TimeGrid;
use crate::world::values::v2;
use crate::world::{Kinematics, Obstacle, World};
use nalgebra::Vector2;
use rapier2d_f64::math::Vector;
use rapier2d_f64::prelude::{
    ActiveEvents, ColliderBuilder, ColliderHandle, ColliderSet, RigidBodyBuilder, RigidBodyHandle,
    RigidBodySet,
};

/// Below this speed the Coulomb force is scaled down linearly, so it stays continuous.
pub(super) const COULOMB_REGULARISATION: f64 = 1e-3;

/// One obstacle in the engine: its collider and, if it moves, its kinematic body.
pub(super) struct EngineObstacle {
    pub(super) law: Obstacle,
    pub(super) body: RigidBodyHandle,
    pub(super) collider: ColliderHandle,
    pub(super) moving: bool,
}

/// The engine-backed plant.
pub struct RigidPlant {
    engine: Engine,
    body: RigidBodyHandle,
    body_collider: ColliderHandle,
    debris: Vec<RigidBodyHandle>,
    drive: Drive,
    k: usize,
    grid: TimeGrid,
}

pub(super) fn vec(v: Vector2<f64>) -> Vector {
    Vector::new(v.x, v.y)
}

pub(super) fn na(v: Vector) -> Vector2<f64> {
    Vector2::new(v.x, v.y)
}

fn collider(shape: &ShapeSpec) -> Result<ColliderBuilder, PlantError> {
    let s = shape
        .to_parry()
        .map_err(|e| PlantError::Build(e.to_string()))?;
    Ok(ColliderBuilder::new(s))
}

/// Inserts the controlled body and its collider (the first body: the handles follow the
/// insertion order, so the order is part of the trace).
pub(super) fn insert_body(
    spec: &RigidSpec,
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
) -> Result<(RigidBodyHandle, ColliderHandle), PlantError> {
    let mut rb = RigidBodyBuilder::dynamic()
        .translation(vec(v2(&spec.start)))
        .rotation(spec.angle.0)
        .linvel(vec(v2(&spec.velocity)))
        .linear_damping(spec.linear_damping.0)
        .angular_damping(spec.angular_damping.0)
        .can_sleep(false)
        .ccd_enabled(true);
    if spec.rotation == Rotation::Locked {
        rb = rb.lock_rotations();
    }
    let body = bodies.insert(rb);
    let shape = spec.shape.centered();
    let body_collider = colliders.insert_with_parent(
        collider(&shape)?
            .mass(spec.mass.0)
            .friction(spec.friction.0)
            .restitution(spec.restitution.0)
            .active_events(ActiveEvents::COLLISION_EVENTS),
        body,
        bodies,
    );
    Ok((body, body_collider))
}

/// Inserts the obstacles, fixed or kinematic (moved by their law), in world order.
pub(super) fn insert_obstacles(
    world: &World,
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
) -> Result<Vec<EngineObstacle>, PlantError> {
    let mut obstacles = Vec::with_capacity(world.obstacles.len());
    for o in &world.obstacles {
        let moving =
            !matches!(o.motion, crate::world::motion::MotionLaw::Static { .. }) || o.spin.0 != 0.0;
        let k = o.kinematics(0.0);
        let builder = if moving {
            RigidBodyBuilder::kinematic_position_based()
        } else {
            RigidBodyBuilder::fixed()
        };
        let handle = bodies.insert(builder.translation(vec(k.position)).rotation(k.angle));
        let collider =
            colliders.insert_with_parent(collider(&o.shape)?.friction(0.5), handle, bodies);
        obstacles.push(EngineObstacle {
            law: o.clone(),
            body: handle,
            collider,
            moving,
        });
    }
    Ok(obstacles)
}

/// Inserts the debris: free dynamic bodies the body may push.
fn insert_debris(
    spec: &RigidSpec,
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
) -> Result<Vec<RigidBodyHandle>, PlantError> {
    let mut debris = Vec::with_capacity(spec.debris.len());
    for d in &spec.debris {
        let shape = d.shape.centered();
        let h = bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(vec(v2(&d.position)))
                .rotation(d.angle.0)
                .linear_damping(d.linear_damping.0)
                .angular_damping(d.linear_damping.0),
        );
        colliders.insert_with_parent(
            collider(&shape)?.mass(d.mass.0).friction(d.friction.0),
            h,
            bodies,
        );
        debris.push(h);
    }
    Ok(debris)
}

impl RigidPlant {
    /// Builds the rapier world for `world`'s rigid plant; `seed` draws the gusts.
    pub fn new(world: &World, spec: &RigidSpec, seed: u64) -> Result<RigidPlant, PlantError> {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();

        let (body, body_collider) = insert_body(spec, &mut bodies, &mut colliders)?;
        let obstacles = insert_obstacles(world, &mut bodies, &mut colliders)?;
        let debris = insert_debris(spec, &mut bodies, &mut colliders)?;

        Ok(RigidPlant {
            engine: Engine::new(world.dt(), bodies, colliders, obstacles, WholeStep::Held),
            body,
            body_collider,
            debris,
            drive: Drive::new(spec, world.horizon.0, seed),
            k: 0,
            grid: world.time_grid(),
        })
    }
}

pub(super) fn kinematics(rb: &rapier2d_f64::prelude::RigidBody) -> Kinematics {
    Kinematics {
        position: na(rb.translation()),
        angle: rb.rotation().angle(),
        velocity: na(rb.linvel()),
        spin: rb.angvel(),
    }
}

impl Plant for RigidPlant {
    fn debris_count(&self) -> usize {
        self.debris.len()
    }

    fn debris(&self, out: &mut [Kinematics]) {
        for (h, slot) in self.debris.iter().zip(out.iter_mut()) {
            *slot = kinematics(&self.engine.bodies[*h]);
        }
    }

    /// The engine's contacts as `Engine::touching` reads them.
    fn engine_contacts(&self, out: &mut [bool]) {
        for (o, slot) in self.engine.obstacles.iter().zip(out.iter_mut()) {
            *slot = self.engine.touching(self.body_collider, o.collider);
        }
    }

    fn time(&self) -> f64 {
        self.grid.time(self.k)
    }

    fn body(&self) -> Kinematics {
        kinematics(&self.engine.bodies[self.body])
    }

    fn obstacles(&self, out: &mut [Kinematics]) {
        for (o, slot) in self.engine.obstacles.iter().zip(out.iter_mut()) {
            *slot = kinematics(&self.engine.bodies[o.body]);
        }
    }

    fn step(&mut self, command: Vector2<f64>, torque: f64) -> Result<Applied, PlantError> {
        let t = self.time();
        let h = self.grid.step_length(self.k);
        let (total, tau, applied) =
            self.drive
                .force(&self.engine.bodies, self.body, (t, h), command, torque)?;
        self.engine.hold(self.body, total, tau);

        let t_next = self.grid.time(self.k + 1);
        // A shortened last step (t_f not a multiple of dt) runs the engine for just that long.
        self.engine.params.dt = h;
        self.engine.advance(t, t_next);
        self.k += 1;
        if !self.engine.finite(self.body) {
            return Err(PlantError::NonFinite { t: self.time() });
        }
        Ok(applied)
    }
}
