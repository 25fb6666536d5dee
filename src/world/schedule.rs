//! The derived schedule: the zone radius, the reach schedule and the class-K gains, with the
//! defaults of DESIGN §2.1 filled in once per world.

use super::{ReachMode, World};

/// Every derived number the controller needs, fixed once per world (DESIGN §2.1 defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    /// `r_c`.
    pub zone_radius: f64,
    /// `r_r0`.
    pub reach_start: f64,
    /// `r_rf`.
    pub reach_end: f64,
    /// `alpha` for avoid.
    pub alpha_avoid: f64,
    /// `alpha` for reach.
    pub alpha_reach: f64,
    /// `R_a`, the body's bounding radius about its reference point (0 for a point).
    pub body_radius: f64,
}

impl World {
    /// The derived schedule: defaults of DESIGN §2.1 filled in.
    pub fn schedule(&self) -> Schedule {
        let c = &self.controller;
        let rc = c.zone_radius.0;
        let ra = self.body_radius();
        let shape_reach = self.target.reach == ReachMode::Shape;
        let reach_start = c
            .reach_radius_start
            .map(|p| p.0)
            .unwrap_or_else(|| (self.start() - self.target_center()).norm() + rc);
        let reach_end = c.reach_radius_end.map(|p| p.0).unwrap_or_else(|| {
            0.9 * (self.target.radius.0 - rc - if shape_reach { ra } else { 0.0 })
        });
        let rate = (reach_start - reach_end).abs() / self.horizon.0;
        let alpha_reach = c
            .alpha_reach
            .map(|p| p.0)
            .unwrap_or_else(|| (3.0 * rate / reach_end.max(1e-9)).max(1.0));
        Schedule {
            zone_radius: rc,
            reach_start,
            reach_end,
            alpha_avoid: c.alpha_avoid.map_or(2.0, |p| p.0),
            alpha_reach,
            body_radius: ra,
        }
    }
}
