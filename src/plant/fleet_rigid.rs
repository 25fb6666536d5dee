//! N controlled rapier bodies in ONE engine world, among the shared obstacles: the bodies
//! really collide, and the engine's body–body contacts are reported as pairs.
//!
//! Each body is inserted as [`super::rigid`] inserts its one body (bodies first, in file
//! order, then the obstacles), with its own actuator, friction and wind.

use super::engine::{Drive, Engine, WholeStep};
use super::fleet::FleetPlant;
use super::rigid::{insert_body, insert_obstacles, kinematics};
use super::{Applied, PlantError};
use crate::world::bodies::Fleet;
use crate::world::time::TimeGrid;
use crate::world::{Kinematics, PlantSpec};
use nalgebra::Vector2;
use rapier2d_f64::prelude::{ColliderHandle, ColliderSet, RigidBodyHandle, RigidBodySet};
use std::collections::HashMap;

/// One controlled body: its handles and what acts on it besides its command.
struct Controlled {
    body: RigidBodyHandle,
    collider: ColliderHandle,
    drive: Drive,
}

/// The engine-backed fleet.
pub struct RigidFleet {
    engine: Engine,
    controlled: Vec<Controlled>,
    /// Body index of each controlled collider (to name the engine's pairs).
    index: HashMap<ColliderHandle, usize>,
    k: usize,
    grid: TimeGrid,
}

impl RigidFleet {
    /// Builds one rapier world with every body; body `i`'s gusts are drawn from `seed + i`.
    pub fn new(fleet: &Fleet, seed: u64) -> Result<RigidFleet, PlantError> {
        let first = &fleet.bodies[0];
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
                drive: Drive::new(spec, w.horizon.0, seed.wrapping_add(i as u64)),
            });
        }
        let obstacles = insert_obstacles(first, &mut bodies, &mut colliders)?;
        Ok(RigidFleet {
            engine: Engine::new(first.dt(), bodies, colliders, obstacles, WholeStep::Span),
            controlled,
            index,
            k: 0,
            grid: first.time_grid(),
        })
    }
}

impl FleetPlant for RigidFleet {
    fn len(&self) -> usize {
        self.controlled.len()
    }

    fn bodies(&self, out: &mut [Kinematics]) {
        for (b, slot) in self.controlled.iter().zip(out.iter_mut()) {
            *slot = kinematics(&self.engine.bodies[b.body]);
        }
    }

    fn obstacles(&self, out: &mut [Kinematics]) {
        for (o, slot) in self.engine.obstacles.iter().zip(out.iter_mut()) {
            *slot = kinematics(&self.engine.bodies[o.body]);
        }
    }

    fn engine_contacts(&self, i: usize, out: &mut [bool]) {
        let c = self.controlled[i].collider;
        for (o, slot) in self.engine.obstacles.iter().zip(out.iter_mut()) {
            *slot = self.engine.touching(c, o.collider);
        }
    }

    fn engine_pairs(&self, out: &mut Vec<(usize, usize)>) {
        out.clear();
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

    fn step(
        &mut self,
        inputs: &[(Vector2<f64>, f64)],
        applied: &mut [Applied],
    ) -> Result<(), PlantError> {
        let (t, t_next) = (self.grid.time(self.k), self.grid.time(self.k + 1));
        let h = self.grid.step_length(self.k);
        for (i, (u, tau)) in inputs.iter().enumerate().take(self.controlled.len()) {
            let b = &self.controlled[i];
            let (total, tau, a) = b
                .drive
                .force(&self.engine.bodies, b.body, (t, h), *u, *tau)?;
            applied[i] = a;
            self.engine.hold(b.body, total, tau);
        }
        self.engine.params.dt = h;
        self.engine.advance(t, t_next);
        self.k += 1;
        for b in &self.controlled {
            if !self.engine.finite(b.body) {
                return Err(PlantError::NonFinite {
                    t: self.grid.time(self.k),
                });
            }
        }
        Ok(())
    }
}
