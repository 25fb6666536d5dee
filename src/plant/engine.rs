//! The rapier world that steps (cut at the obstacles' waypoint corners) and the forces on one
//! controlled body (actuator, ground friction, wind): what [`super::rigid`] drives its bodies
//! with.

use super::disturbance::Wind;
use super::rigid::{COULOMB_REGULARISATION, EngineObstacle, kinematics, vec};
use super::{Applied, PlantError};
use crate::world::rigid::RigidSpec;
use nalgebra::{Matrix2, Vector2};
use rapier2d_f64::math::{Pose, Vector};
use rapier2d_f64::prelude::{
    CCDSolver, ColliderHandle, ColliderSet, DefaultBroadPhase, ImpulseJointSet,
    IntegrationParameters, IslandManager, MultibodyJointSet, NarrowPhase, PhysicsPipeline,
    RigidBodyHandle, RigidBodySet, SoftBodySet,
};

/// The rapier world: its sets and solvers, and the obstacles placed by their law.
pub(super) struct Engine {
    pipeline: PhysicsPipeline,
    pub(super) params: IntegrationParameters,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    pub(super) narrow_phase: NarrowPhase,
    pub(super) bodies: RigidBodySet,
    pub(super) colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    pub(super) obstacles: Vec<EngineObstacle>,
    /// The obstacles a law moves, ascending: the only ones a step visits (issue #28: a world of
    /// still ones walked them all twice a step).
    moving: Vec<usize>,
}

impl Engine {
    /// An empty world stepping at `dt`, with its bodies and colliders already inserted.
    pub(super) fn new(
        dt: f64,
        bodies: RigidBodySet,
        colliders: ColliderSet,
        obstacles: Vec<EngineObstacle>,
    ) -> Engine {
        Engine {
            pipeline: PhysicsPipeline::new(),
            params: IntegrationParameters {
                dt,
                // rapier caps every speed at 400 m/s by default (`v *= 400 / |v|` after each
                // substep, and a `|v|` that overflows leaves the body at rest): a plant that
                // rewrote what the forces did would hide it. No cap: a push past what f64
                // represents is reported instead ([`Drive::force`]).
                normalized_max_linear_velocity: f64::MAX,
                ..IntegrationParameters::default()
            },
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            moving: (0..obstacles.len())
                .filter(|&j| obstacles[j].moving)
                .collect(),
            obstacles,
        }
    }

    /// Moves the engine over the step `[t0, t1]` with the forces already applied (held).
    ///
    /// A kinematic obstacle's waypoint corner strictly inside the step (farther than
    /// `1e-9 (t1 - t0)` from both ends) must not be cut: the engine then runs sub-steps split
    /// at those corners, each placing the obstacles on their law at its end. Otherwise it is
    /// one engine step of `params.dt` as the caller set it (the grid's step length).
    pub(super) fn advance(&mut self, t0: f64, t1: f64) {
        let margin = 1e-9 * (t1 - t0);
        let obstacles = &self.obstacles;
        let mut cuts: Vec<f64> = self
            .moving
            .iter()
            .flat_map(|&j| obstacles[j].law.motion.knots_within(t0, t1, margin))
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
        for &j in &self.moving {
            let o = &self.obstacles[j];
            let k = o.law.kinematics(t_end);
            self.bodies[o.body].set_next_kinematic_position(Pose::new(vec(k.position), k.angle));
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

    /// A manifold point at `dist <= 0`, or one through which the solver pushed (a positive
    /// normal impulse: one collider exerted a force on the other). Rapier's speculative points
    /// that push nothing are ignored: they appear millimetres early (api.md R2).
    pub(super) fn touching(&self, a: ColliderHandle, b: ColliderHandle) -> bool {
        self.narrow_phase.contact_pair(a, b).is_some_and(|pair| {
            pair.manifolds()
                .iter()
                .flat_map(|m| m.points.iter())
                .any(|p| p.dist <= 0.0 || p.data.impulse > 0.0)
        })
    }

    /// Holds `force` and `torque` on `body` over the coming step (earlier ones are cleared).
    pub(super) fn hold(&mut self, body: RigidBodyHandle, force: Vector2<f64>, torque: f64) {
        let rb = &mut self.bodies[body];
        rb.reset_forces(true);
        rb.reset_torques(true);
        rb.add_force(vec(force), true);
        rb.add_torque(torque, true);
    }

    /// Whether `body`'s position and velocity are still finite.
    pub(super) fn finite(&self, body: RigidBodyHandle) -> bool {
        let after = kinematics(&self.bodies[body]);
        after
            .position
            .iter()
            .chain(after.velocity.iter())
            .all(|x| x.is_finite())
    }
}

/// What acts on one controlled body besides the engine's contacts: its actuator `B` and
/// limits, its ground friction and its wind (all unknown to the controller).
pub(super) struct Drive {
    actuator: Matrix2<f64>,
    force_limit: Option<f64>,
    torque_limit: Option<f64>,
    coulomb: f64,
    viscous: f64,
    wind: Wind,
}

impl Drive {
    /// `spec`'s actuator, friction and wind over `[0, horizon]`, gusts drawn from `seed`.
    pub(super) fn new(spec: &RigidSpec, horizon: f64, seed: u64) -> Drive {
        Drive {
            actuator: spec.actuator.gain.matrix(),
            force_limit: spec.actuator.force_limit.map(|p| p.0),
            torque_limit: spec.actuator.torque_limit.map(|p| p.0),
            coulomb: spec.ground_friction.coulomb.0,
            viscous: spec.ground_friction.viscous.0,
            wind: Wind::new(&spec.disturbance, horizon, seed),
        }
    }

    /// Ground friction over a coming step of length `h` on a body of `mass` moving at `v`:
    /// Coulomb (regularised below 1 mm/s) plus viscous, opposing `v`. Held over a step,
    /// friction alone must not reverse the velocity: a force above `m |v| / h` would overshoot
    /// rest, and a stiff regularisation then grows the tiny rest velocity into a creep that
    /// friction itself powers. So its size is capped there.
    fn ground_friction(&self, v: Vector2<f64>, mass: f64, h: f64) -> Vector2<f64> {
        let speed = v.norm();
        if speed == 0.0 {
            return Vector2::zeros();
        }
        let size =
            self.coulomb * (speed / speed.max(COULOMB_REGULARISATION)) + self.viscous * speed;
        let stop = mass * speed / h;
        -v * (size.min(stop) / speed)
    }

    /// The total force and torque on `body` at `t` for a command (over a step of length `h`),
    /// and what the actuator did with it.
    pub(super) fn force(
        &self,
        bodies: &RigidBodySet,
        body: RigidBodyHandle,
        (t, h): (f64, f64),
        command: Vector2<f64>,
        torque: f64,
    ) -> Result<(Vector2<f64>, f64, Applied), PlantError> {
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
        let rb = &bodies[body];
        let state = kinematics(rb);
        let total = applied
            + self.ground_friction(state.velocity, rb.mass(), h)
            + self.wind.force(t, state.position);
        // The velocity the step would add must be a number too: a finite force on a light
        // body can still ask for more than f64 holds.
        let dv = total.norm() * h / rb.mass();
        if !total.iter().all(|x| x.is_finite()) || !tau.is_finite() || !dv.is_finite() {
            return Err(PlantError::NonFinite { t });
        }
        let a = Applied {
            force: applied,
            saturated,
        };
        Ok((total, tau, a))
    }
}
