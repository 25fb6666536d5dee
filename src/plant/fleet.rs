//! Several controlled bodies in one plant: N independent copies of the first-order system, or
//! N rapier bodies in one engine world, where they really collide ([`super::fleet_rigid`]).

use super::ode::OdePlant;
use super::{Applied, Plant, PlantError};
use crate::world::bodies::Fleet;
use crate::world::{Kinematics, PlantSpec};
use nalgebra::Vector2;

/// A plant with several controlled bodies, stepping together at a fixed `dt`.
pub trait FleetPlant {
    /// Number of controlled bodies.
    fn len(&self) -> usize;
    /// Whether there is no body (never, for a loaded fleet).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Every body's true pose and twist now, in file order.
    fn bodies(&self, out: &mut [Kinematics]);
    /// Every obstacle's true pose and twist now, in world order.
    fn obstacles(&self, out: &mut [Kinematics]);
    /// Which obstacles the engine reports touching body `i` (`dist <= 0` or a push).
    fn engine_contacts(&self, _i: usize, out: &mut [bool]) {
        out.fill(false);
    }
    /// The body pairs `(i, j)`, `i < j`, the engine reports touching, sorted.
    fn engine_pairs(&self, out: &mut Vec<(usize, usize)>) {
        out.clear();
    }
    /// Holds `inputs[i]` (input, torque) on body `i` over one step; writes what acted.
    fn step(
        &mut self,
        inputs: &[(Vector2<f64>, f64)],
        applied: &mut [Applied],
    ) -> Result<(), PlantError>;
}

/// N copies of the paper's first-order system (eq. 1), one per body: points never collide,
/// so only the judge can see two of them meet.
pub struct OdeFleet {
    bodies: Vec<OdePlant>,
}

impl OdeFleet {
    /// One [`OdePlant`] per body, on the shared obstacles and grid.
    pub fn new(fleet: &Fleet) -> Result<OdeFleet, PlantError> {
        let mut bodies = Vec::with_capacity(fleet.bodies.len());
        for w in &fleet.bodies {
            let PlantSpec::Ode(spec) = &w.plant else {
                return Err(PlantError::Build(
                    "a first-order fleet with a rigid body".into(),
                ));
            };
            bodies.push(OdePlant::new(spec, &w.obstacles, w.time_grid()));
        }
        Ok(OdeFleet { bodies })
    }
}

impl FleetPlant for OdeFleet {
    fn len(&self) -> usize {
        self.bodies.len()
    }

    fn bodies(&self, out: &mut [Kinematics]) {
        for (p, k) in self.bodies.iter().zip(out) {
            *k = p.body();
        }
    }

    fn obstacles(&self, out: &mut [Kinematics]) {
        if let Some(p) = self.bodies.first() {
            p.obstacles(out);
        }
    }

    fn step(
        &mut self,
        inputs: &[(Vector2<f64>, f64)],
        applied: &mut [Applied],
    ) -> Result<(), PlantError> {
        for ((p, (u, tau)), a) in self.bodies.iter_mut().zip(inputs).zip(applied) {
            *a = p.step(*u, *tau)?;
        }
        Ok(())
    }
}

/// Builds the fleet's plant: first-order copies or one rapier world; `seed` draws the gusts.
pub fn fleet_plant(fleet: &Fleet, seed: u64) -> Result<Box<dyn FleetPlant>, PlantError> {
    if fleet.is_rigid() {
        Ok(Box::new(super::fleet_rigid::RigidFleet::new(fleet, seed)?))
    } else {
        Ok(Box::new(OdeFleet::new(fleet)?))
    }
}
