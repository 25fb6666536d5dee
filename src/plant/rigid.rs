//! Rapier2d rigid bodies pushed by forces, among fixed walls, kinematic obstacles and debris,
//! all in ONE engine world: several controlled bodies really collide, and the engine's
//! body–body contacts are reported as pairs.
//!
//! Each body's mass, actuator `B`, friction, contacts and wind are all unknown to the
//! controller. Obstacles are placed by their motion law at every step (kinematic
//! position-based bodies), so the engine's poses are exactly the world's `b(t)`. Insertion
//! order (the controlled bodies in file order, then the obstacles, then the debris) is part
//! of the trace: the engine's handles follow it.

use super::engine::{Drive, Engine};
use super::{Applied, Plant, PlantError};
use crate::world::rigid::{RigidSpec, Rotation};
use crate::world::shape::ShapeSpec;
use crate::world::time::TimeGrid;
use crate::world::values::v2;
use crate::world::{Kinematics, Obstacle, PlantSpec, World};
use nalgebra::Vector2;
use rapier2d_f64::math::Vector;
use rapier2d_f64::prelude::{
    ActiveEvents, ColliderBuilder, ColliderHandle, ColliderSet, RigidBodyBuilder, RigidBodyHandle,
    RigidBodySet,
};
use std::collections::HashMap;

/// Below this speed the Coulomb force is scaled down linearly, so it stays continuous.
pub(super) const COULOMB_REGULARISATION: f64 = 1e-3;

/// One obstacle in the engine: its collider and, if it moves, its kinematic body.
pub(super) struct EngineObstacle {
    pub(super) law: Obstacle,
    pub(super) body: RigidBodyHandle,
    pub(super) collider: ColliderHandle,
    pub(super) moving: bool,
}

/// One controlled body: its handles and what acts on it besides its command.
struct Controlled {
    body: RigidBodyHandle,
    collider: ColliderHandle,
    drive: Drive,
}

/// The engine-backed plant.
pub struct RigidPlant {
    engine: Engine,
    controlled: Vec<Controlled>,
    /// Body index of each controlled collider (to name the engine's pairs).
    index: HashMap<ColliderHandle, usize>,
    /// Obstacle index of each obstacle collider (a body's contacts name their obstacles, so
    /// many far obstacles cost no lookup each).
    obstacle_of: HashMap<ColliderHandle, usize>,
    /// A fixed obstacle's kinematics, read once: the engine never moves a fixed body (the
    /// golden traces, which hold every obstacle's pose at every row, pin it).
    fixed: Vec<Option<Kinematics>>,
    /// The obstacles that are not fixed (a law moves them), ascending.
    moving: Vec<usize>,
    debris: Vec<RigidBodyHandle>,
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

/// Inserts one controlled body and its collider (the handles follow the insertion order, so
/// the order is part of the trace).
fn insert_body(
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
fn insert_obstacles(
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
    /// Builds the rapier world for `world`'s one rigid body; `seed` draws the gusts.
    pub fn new(world: &World, spec: &RigidSpec, seed: u64) -> Result<RigidPlant, PlantError> {
        RigidPlant::build(world, &[spec], seed)
    }

    /// Builds ONE rapier world with every body of `bodies` (each body's own world, sharing
    /// the obstacles and the grid of the first); body `i`'s gusts are drawn from `seed + i`.
    pub fn many(bodies: &[World], seed: u64) -> Result<RigidPlant, PlantError> {
        let first = bodies
            .first()
            .ok_or_else(|| PlantError::Build("a plant without a body".into()))?;
        let mut specs = Vec::with_capacity(bodies.len());
        for w in bodies {
            let PlantSpec::Rigid(spec) = &w.plant else {
                return Err(PlantError::Build(
                    "rigid bodies and first-order points in one plant".into(),
                ));
            };
            specs.push(spec.as_ref());
        }
        RigidPlant::build(first, &specs, seed)
    }

    fn build(world: &World, specs: &[&RigidSpec], seed: u64) -> Result<RigidPlant, PlantError> {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut controlled = Vec::with_capacity(specs.len());
        let mut index = HashMap::with_capacity(specs.len());
        for (i, spec) in specs.iter().enumerate() {
            let (body, collider) = insert_body(spec, &mut bodies, &mut colliders)?;
            index.insert(collider, i);
            let drive = Drive::new(spec, world.horizon.0, seed.wrapping_add(i as u64));
            controlled.push(Controlled {
                body,
                collider,
                drive,
            });
        }
        let obstacles = insert_obstacles(world, &mut bodies, &mut colliders)?;
        let obstacle_of = obstacles
            .iter()
            .enumerate()
            .map(|(j, o)| (o.collider, j))
            .collect();
        let mut debris = Vec::new();
        for spec in specs {
            debris.extend(insert_debris(spec, &mut bodies, &mut colliders)?);
        }
        let fixed: Vec<Option<Kinematics>> = obstacles
            .iter()
            .map(|o| (!o.moving).then(|| kinematics(&bodies[o.body])))
            .collect();
        let moving = (0..fixed.len()).filter(|&j| fixed[j].is_none()).collect();
        Ok(RigidPlant {
            engine: Engine::new(world.dt(), bodies, colliders, obstacles),
            controlled,
            index,
            obstacle_of,
            fixed,
            moving,
            debris,
            k: 0,
            grid: world.time_grid(),
        })
    }
}

pub(super) fn kinematics(rb: &rapier2d_f64::prelude::RigidBody) -> Kinematics {
    let r = rb.rotation();
    Kinematics {
        position: na(rb.translation()),
        // `atan2(±0, 1)` is `±0` exactly: an unturned body (every static obstacle) skips it.
        angle: if r.re == 1.0 && r.im == 0.0 {
            r.im
        } else {
            r.angle()
        },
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

    /// The engine's contacts with body `i` as `Engine::touching` reads them.
    fn engine_contacts(&self, i: usize, out: &mut [bool]) {
        let c = self.controlled[i].collider;
        let n = self.engine.obstacles.len();
        out.iter_mut().take(n).for_each(|slot| *slot = false);
        for pair in self.engine.narrow_phase.contact_pairs_with(c) {
            let other = if pair.collider1 == c {
                pair.collider2
            } else {
                pair.collider1
            };
            if let Some(slot) = self.obstacle_of.get(&other).and_then(|&j| out.get_mut(j)) {
                *slot = self.engine.touching(c, other);
            }
        }
    }

    fn engine_pairs(&self, out: &mut Vec<(usize, usize)>) {
        out.clear();
        if self.controlled.len() < 2 {
            return;
        }
        for pair in self.engine.narrow_phase.contact_pairs() {
            let (Some(&i), Some(&j)) = (
                self.index.get(&pair.collider1),
                self.index.get(&pair.collider2),
            ) else {
                continue;
            };
            if self.engine.touching(pair.collider1, pair.collider2) {
                out.push((i.min(j), i.max(j)));
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    fn time(&self) -> f64 {
        self.grid.time(self.k)
    }

    fn body_count(&self) -> usize {
        self.controlled.len()
    }

    fn body_at(&self, i: usize) -> Kinematics {
        kinematics(&self.engine.bodies[self.controlled[i].body])
    }

    fn obstacles(&self, out: &mut [Kinematics]) {
        for ((o, fixed), slot) in self.engine.obstacles.iter().zip(&self.fixed).zip(out) {
            *slot = match fixed {
                Some(k) => *k,
                None => kinematics(&self.engine.bodies[o.body]),
            };
        }
    }

    /// A fixed obstacle's kinematics are the copy read at build: the same bits at every call.
    fn moving_obstacles(&self) -> Option<&[usize]> {
        Some(&self.moving)
    }

    fn refresh_obstacles(&self, out: &mut [Kinematics]) {
        for &j in &self.moving {
            if let (Some(o), Some(slot)) = (self.engine.obstacles.get(j), out.get_mut(j)) {
                *slot = kinematics(&self.engine.bodies[o.body]);
            }
        }
    }

    fn step_all(
        &mut self,
        inputs: &[(Vector2<f64>, f64)],
        applied: &mut [Applied],
    ) -> Result<(), PlantError> {
        let t = self.time();
        let h = self.grid.step_length(self.k);
        for ((b, (u, tau)), a) in self.controlled.iter().zip(inputs).zip(applied.iter_mut()) {
            let (total, tau, done) =
                b.drive
                    .force(&self.engine.bodies, b.body, (t, h), *u, *tau)?;
            *a = done;
            self.engine.hold(b.body, total, tau);
        }
        let t_next = self.grid.time(self.k + 1);
        // One engine step of the grid's step length (a shortened last step, when t_f is not a
        // multiple of dt, runs for just that long), cut at waypoint corners inside it.
        self.engine.params.dt = h;
        self.engine.advance(t, t_next);
        self.k += 1;
        if self.controlled.iter().any(|b| !self.engine.finite(b.body)) {
            return Err(PlantError::NonFinite { t: self.time() });
        }
        Ok(())
    }
}
