//! A rapier2d rigid body pushed by forces, among fixed walls, kinematic obstacles and debris.
//!
//! The body's mass, actuator `B`, friction, contacts and wind are all unknown to the
//! controller. Obstacles are placed by their motion law at every step (kinematic
//! position-based bodies), so the engine's poses are exactly the world's `b(t)`.

use super::disturbance::Wind;
use super::{Applied, Plant, PlantError};
use crate::world::rigid::{RigidSpec, Rotation};
use crate::world::shape::ShapeSpec;
use crate::world::time::TimeGrid;
use crate::world::values::v2;
use crate::world::{Kinematics, Obstacle, World};
use nalgebra::{Matrix2, Vector2};
use rapier2d_f64::math::{Pose, Vector};
use rapier2d_f64::prelude::{
    ActiveEvents, CCDSolver, ColliderBuilder, ColliderHandle, ColliderSet, DefaultBroadPhase,
    ImpulseJointSet, IntegrationParameters, IslandManager, MultibodyJointSet, NarrowPhase,
    PhysicsPipeline, RigidBodyBuilder, RigidBodyHandle, RigidBodySet, SoftBodySet,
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
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    body: RigidBodyHandle,
    body_collider: ColliderHandle,
    obstacles: Vec<EngineObstacle>,
    debris: Vec<RigidBodyHandle>,
    actuator: Matrix2<f64>,
    force_limit: Option<f64>,
    torque_limit: Option<f64>,
    coulomb: f64,
    viscous: f64,
    wind: Wind,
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
        let dt = world.dt();
        let params = IntegrationParameters {
            dt,
            ..IntegrationParameters::default()
        };
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();

        let (body, body_collider) = insert_body(spec, &mut bodies, &mut colliders)?;
        let obstacles = insert_obstacles(world, &mut bodies, &mut colliders)?;
        let debris = insert_debris(spec, &mut bodies, &mut colliders)?;

        Ok(RigidPlant {
            pipeline: PhysicsPipeline::new(),
            params,
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            body,
            body_collider,
            obstacles,
            debris,
            actuator: spec.actuator.gain.matrix(),
            force_limit: spec.actuator.force_limit.map(|p| p.0),
            torque_limit: spec.actuator.torque_limit.map(|p| p.0),
            coulomb: spec.ground_friction.coulomb.0,
            viscous: spec.ground_friction.viscous.0,
            wind: Wind::new(&spec.disturbance, world.horizon.0, seed),
            k: 0,
            grid: world.time_grid(),
        })
    }
}

impl RigidPlant {
    /// Ground friction over the coming step: Coulomb (regularised below 1 mm/s) plus viscous,
    /// opposing `v`. Held over a step, friction alone must not reverse the velocity: a force
    /// above `m |v| / h` would overshoot rest, and a stiff regularisation then grows the tiny
    /// rest velocity into a creep that friction itself powers. So its size is capped there.
    fn ground_friction(&self, v: Vector2<f64>) -> Vector2<f64> {
        let speed = v.norm();
        if speed == 0.0 {
            return Vector2::zeros();
        }
        let size =
            self.coulomb * (speed / speed.max(COULOMB_REGULARISATION)) + self.viscous * speed;
        let h = self.grid.step_length(self.k);
        let stop = self.bodies[self.body].mass() * speed / h;
        -v * (size.min(stop) / speed)
    }

    /// Moves the engine over the step `[t0, t1]` with the forces already applied (held).
    ///
    /// A kinematic obstacle's waypoint corner strictly inside the step (farther than
    /// `1e-9 (t1 - t0)` from both ends) must not be cut: the engine then runs sub-steps split
    /// at those corners, each placing the obstacles on their law at its end. Otherwise it is
    /// one engine step of `params.dt`, exactly as before (traces stay bit-identical).
    fn advance(&mut self, t0: f64, t1: f64) {
        let margin = 1e-9 * (t1 - t0);
        let mut cuts: Vec<f64> = self
            .obstacles
            .iter()
            .filter(|o| o.moving)
            .flat_map(|o| o.law.motion.knots_within(t0, t1, margin))
            .collect();
        if cuts.is_empty() {
            self.engine_step(t1);
            return;
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        cuts.push(t1);
        let dt = self.params.dt;
        let mut start = t0;
        for end in cuts {
            self.params.dt = end - start;
            self.engine_step(end);
            start = end;
        }
        self.params.dt = dt;
    }

    /// One engine step of `params.dt`, ending with the moving obstacles at their law's pose
    /// at `t_end`.
    fn engine_step(&mut self, t_end: f64) {
        for o in &self.obstacles {
            if o.moving {
                let k = o.law.kinematics(t_end);
                self.bodies[o.body]
                    .set_next_kinematic_position(Pose::new(vec(k.position), k.angle));
            }
        }
        self.pipeline.step(
            Vector::ZERO,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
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
            *slot = kinematics(&self.bodies[*h]);
        }
    }

    /// A manifold point at `dist <= 0`, or one through which the solver pushed (a positive
    /// normal impulse: the obstacle exerted a force on the body). Rapier's speculative points
    /// that push nothing are ignored: they appear millimetres early (api.md R2).
    fn engine_contacts(&self, out: &mut [bool]) {
        for (o, slot) in self.obstacles.iter().zip(out.iter_mut()) {
            *slot = self
                .narrow_phase
                .contact_pair(self.body_collider, o.collider)
                .is_some_and(|pair| {
                    pair.manifolds()
                        .iter()
                        .flat_map(|m| m.points.iter())
                        .any(|p| p.dist <= 0.0 || p.data.impulse > 0.0)
                });
        }
    }

    fn time(&self) -> f64 {
        self.grid.time(self.k)
    }

    fn body(&self) -> Kinematics {
        kinematics(&self.bodies[self.body])
    }

    fn obstacles(&self, out: &mut [Kinematics]) {
        for (o, slot) in self.obstacles.iter().zip(out.iter_mut()) {
            *slot = kinematics(&self.bodies[o.body]);
        }
    }

    fn step(&mut self, command: Vector2<f64>, torque: f64) -> Result<Applied, PlantError> {
        let t = self.time();
        let mut saturated = false;
        let mut f = command;
        if let Some(m) = self.force_limit
            && f.norm() > m
        {
            f *= m / f.norm();
            saturated = true;
        }
        let mut tau = torque;
        if let Some(m) = self.torque_limit
            && tau.abs() > m
        {
            tau = tau.signum() * m;
            saturated = true;
        }
        let applied = self.actuator * f;
        let state = kinematics(&self.bodies[self.body]);
        let v = state.velocity;
        let total = applied + self.ground_friction(v) + self.wind.force(t, state.position);
        if !total.iter().all(|x| x.is_finite()) || !tau.is_finite() {
            return Err(PlantError::NonFinite { t });
        }
        let rb = &mut self.bodies[self.body];
        rb.reset_forces(true);
        rb.reset_torques(true);
        rb.add_force(vec(total), true);
        rb.add_torque(tau, true);

        let t_next = self.grid.time(self.k + 1);
        // A shortened last step (t_f not a multiple of dt) runs the engine for just that long.
        self.params.dt = self.grid.step_length(self.k);
        self.advance(t, t_next);
        self.k += 1;
        let after = kinematics(&self.bodies[self.body]);
        if !(after
            .position
            .iter()
            .chain(after.velocity.iter())
            .all(|x| x.is_finite()))
        {
            return Err(PlantError::NonFinite { t: self.time() });
        }
        Ok(Applied {
            force: applied,
            saturated,
        })
    }
}
