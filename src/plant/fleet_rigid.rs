//! N controlled rapier bodies in ONE engine world, among the shared obstacles: the bodies
//! really collide, and the engine's body–body contacts are reported as pairs.
//!
//! Each body is inserted as [`super::rigid`] inserts its one body (bodies first, in file
//! order, then the obstacles), with its own actuator, friction and wind.

use super::disturbance::Wind;
use super::fleet::FleetPlant;
use super::rigid::{
    COULOMB_REGULARISATION, EngineObstacle, insert_body, insert_obstacles, kinematics, na, vec,
};
use super::{Applied, PlantError};
use crate::world::bodies::Fleet;
use crate::world::time::TimeGrid;
use crate::world::{Kinematics, PlantSpec};
use nalgebra::{Matrix2, Vector2};
use rapier2d_f64::math::{Pose, Vector};
use rapier2d_f64::prelude::{
    CCDSolver, ColliderHandle, ColliderSet, DefaultBroadPhase, ImpulseJointSet,
    IntegrationParameters, IslandManager, MultibodyJointSet, NarrowPhase, PhysicsPipeline,
    RigidBodyHandle, RigidBodySet, SoftBodySet,
};
use std::collections::HashMap;

/// One controlled body: its handles and what acts on it besides its command.
struct Controlled {
    body: RigidBodyHandle,
    collider: ColliderHandle,
    actuator: Matrix2<f64>,
    force_limit: Option<f64>,
    torque_limit: Option<f64>,
    coulomb: f64,
    viscous: f64,
    wind: Wind,
}

/// The engine-backed fleet.
pub struct RigidFleet {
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
    controlled: Vec<Controlled>,
    /// Body index of each controlled collider (to name the engine's pairs).
    index: HashMap<ColliderHandle, usize>,
    obstacles: Vec<EngineObstacle>,
    k: usize,
    grid: TimeGrid,
}

impl RigidFleet {
    /// Builds one rapier world with every body; body `i`'s gusts are drawn from `seed + i`.
    pub fn new(fleet: &Fleet, seed: u64) -> Result<RigidFleet, PlantError> {
        let first = &fleet.bodies[0];
        let params = IntegrationParameters {
            dt: first.dt(),
            ..IntegrationParameters::default()
        };
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut controlled = Vec::with_capacity(fleet.bodies.len());
        let mut index = HashMap::with_capacity(fleet.bodies.len());
        for (i, w) in fleet.bodies.iter().enumerate() {
            let PlantSpec::Rigid(spec) = &w.plant else {
                return Err(PlantError::Build(
                    "a rigid fleet with a first-order body".into(),
                ));
            };
            let (body, collider) = insert_body(spec, &mut bodies, &mut colliders)?;
            index.insert(collider, i);
            controlled.push(Controlled {
                body,
                collider,
                actuator: spec.actuator.gain.matrix(),
                force_limit: spec.actuator.force_limit.map(|p| p.0),
                torque_limit: spec.actuator.torque_limit.map(|p| p.0),
                coulomb: spec.ground_friction.coulomb.0,
                viscous: spec.ground_friction.viscous.0,
                wind: Wind::new(&spec.disturbance, w.horizon.0, seed.wrapping_add(i as u64)),
            });
        }
        let obstacles = insert_obstacles(first, &mut bodies, &mut colliders)?;
        Ok(RigidFleet {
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
            controlled,
            index,
            obstacles,
            k: 0,
            grid: first.time_grid(),
        })
    }

    /// Ground friction on body `b` over the coming step, as [`super::rigid`]'s: Coulomb
    /// (regularised) plus viscous, capped so that it alone never reverses the velocity.
    fn ground_friction(&self, b: &Controlled, v: Vector2<f64>) -> Vector2<f64> {
        let speed = v.norm();
        if speed == 0.0 {
            return Vector2::zeros();
        }
        let size = b.coulomb * (speed / speed.max(COULOMB_REGULARISATION)) + b.viscous * speed;
        let h = self.grid.step_length(self.k);
        let stop = self.bodies[b.body].mass() * speed / h;
        -v * (size.min(stop) / speed)
    }

    /// Body `b`'s total force and torque for a command, and what the actuator did.
    fn force(
        &self,
        b: &Controlled,
        command: Vector2<f64>,
        torque: f64,
    ) -> Result<(Vector2<f64>, f64, Applied), PlantError> {
        let t = self.grid.time(self.k);
        let mut saturated = false;
        let mut f = command;
        if let Some(m) = b.force_limit
            && f.norm() > m
        {
            f *= m / f.norm();
            saturated = true;
        }
        let mut tau = torque;
        if let Some(m) = b.torque_limit
            && tau.abs() > m
        {
            tau = tau.signum() * m;
            saturated = true;
        }
        let applied = b.actuator * f;
        let state = kinematics(&self.bodies[b.body]);
        let total =
            applied + self.ground_friction(b, state.velocity) + b.wind.force(t, state.position);
        if !total.iter().all(|x| x.is_finite()) || !tau.is_finite() {
            return Err(PlantError::NonFinite { t });
        }
        let a = Applied {
            force: applied,
            saturated,
        };
        Ok((total, tau, a))
    }

    /// Moves the engine over `[t0, t1]`, cut at the moving obstacles' waypoint corners.
    fn advance(&mut self, t0: f64, t1: f64) {
        let margin = 1e-9 * (t1 - t0);
        let mut cuts: Vec<f64> = self
            .obstacles
            .iter()
            .filter(|o| o.moving)
            .flat_map(|o| o.law.motion.knots_within(t0, t1, margin))
            .collect();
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

    /// A manifold point at `dist <= 0`, or one that pushed (as [`super::rigid`] reads it).
    fn touching(&self, a: ColliderHandle, b: ColliderHandle) -> bool {
        self.narrow_phase.contact_pair(a, b).is_some_and(|pair| {
            pair.manifolds()
                .iter()
                .flat_map(|m| m.points.iter())
                .any(|p| p.dist <= 0.0 || p.data.impulse > 0.0)
        })
    }
}

impl FleetPlant for RigidFleet {
    fn len(&self) -> usize {
        self.controlled.len()
    }

    fn bodies(&self, out: &mut [Kinematics]) {
        for (b, slot) in self.controlled.iter().zip(out.iter_mut()) {
            *slot = kinematics(&self.bodies[b.body]);
        }
    }

    fn obstacles(&self, out: &mut [Kinematics]) {
        for (o, slot) in self.obstacles.iter().zip(out.iter_mut()) {
            *slot = kinematics(&self.bodies[o.body]);
        }
    }

    fn engine_contacts(&self, i: usize, out: &mut [bool]) {
        let c = self.controlled[i].collider;
        for (o, slot) in self.obstacles.iter().zip(out.iter_mut()) {
            *slot = self.touching(c, o.collider);
        }
    }

    fn engine_pairs(&self, out: &mut Vec<(usize, usize)>) {
        out.clear();
        for pair in self.narrow_phase.contact_pairs() {
            let (Some(&i), Some(&j)) = (
                self.index.get(&pair.collider1),
                self.index.get(&pair.collider2),
            ) else {
                continue;
            };
            if self.touching(pair.collider1, pair.collider2) {
                out.push((i.min(j), i.max(j)));
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    fn step(
        &mut self,
        inputs: &[(Vector2<f64>, f64)],
        applied: &mut [Applied],
    ) -> Result<(), PlantError> {
        for (i, (u, tau)) in inputs.iter().enumerate().take(self.controlled.len()) {
            let b = &self.controlled[i];
            let (total, tau, a) = self.force(b, *u, *tau)?;
            applied[i] = a;
            let rb = &mut self.bodies[self.controlled[i].body];
            rb.reset_forces(true);
            rb.reset_torques(true);
            rb.add_force(vec(total), true);
            rb.add_torque(tau, true);
        }
        let (t, t_next) = (self.grid.time(self.k), self.grid.time(self.k + 1));
        self.params.dt = self.grid.step_length(self.k);
        self.advance(t, t_next);
        self.k += 1;
        for b in &self.controlled {
            let after = kinematics(&self.bodies[b.body]);
            let p = na(self.bodies[b.body].translation());
            if !(p.iter().chain(after.velocity.iter()).all(|x| x.is_finite())) {
                return Err(PlantError::NonFinite {
                    t: self.grid.time(self.k),
                });
            }
        }
        Ok(())
    }
}
