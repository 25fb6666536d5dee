//! Avoid and reach barriers with their gradients and time derivatives (paper eqs. 6-7).

use super::shape::{Convex, ObstaclePose};
use nalgebra::Vector2;

/// A time-varying barrier `h(c, t)` evaluated at one point: the value, `dh/dc` and `dh/dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Barrier {
    /// `h`.
    pub value: f64,
    /// `dh/dc`.
    pub gradient: Vector2<f64>,
    /// `dh/dt` (partial, at fixed `c`).
    pub time_derivative: f64,
}

/// Avoid barrier (eq. 6): `h_j = |c - b_j|^2 - (r_j + r_c)^2`.
pub fn avoid(
    c: Vector2<f64>,
    b: Vector2<f64>,
    b_dot: Vector2<f64>,
    r_j: f64,
    zone_radius: f64,
) -> Barrier {
    let d = c - b;
    let r = r_j + zone_radius;
    Barrier {
        value: d.norm_squared() - r * r,
        gradient: 2.0 * d,
        time_derivative: -2.0 * d.dot(&b_dot),
    }
}

/// Avoid barrier of the `shape` model: `h_j = d(c, O_j(t)) - margin`, with `margin` the zone
/// radius, the body's bounding radius and the sampling inflation (crate docs, "The shape
/// barrier"). The gradient is the unit normal `n` at the closest point `p*`, and
/// `dh/dt = -n . (b' + w x (p* - b))`: how fast the obstacle's surface point under the zone
/// moves toward it.
pub fn avoid_shape(c: Vector2<f64>, shape: &Convex, pose: &ObstaclePose, margin: f64) -> Barrier {
    let near = shape.nearest_at(pose, c);
    let arm = near.point - pose.position;
    let surface = pose.velocity + Vector2::new(-arm.y, arm.x) * pose.spin;
    Barrier {
        value: near.distance - margin,
        gradient: near.normal,
        time_derivative: -near.normal.dot(&surface),
    }
}

/// The shrinking reach radius `r_r(t) = r_r0 + (r_rf - r_r0) t / t_f`, held at `r_rf` after `t_f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReachSchedule {
    /// `r_r0`.
    pub start: f64,
    /// `r_rf`.
    pub end: f64,
    /// `t_f`.
    pub horizon: f64,
}

impl ReachSchedule {
    /// `r_r(t)`.
    pub fn radius(&self, t: f64) -> f64 {
        if t >= self.horizon {
            self.end
        } else {
            self.start + (self.end - self.start) * t / self.horizon
        }
    }

    /// `r_r'(t)`.
    pub fn rate(&self, t: f64) -> f64 {
        if t >= self.horizon {
            0.0
        } else {
            (self.end - self.start) / self.horizon
        }
    }
}

/// Reach barrier (eq. 7): `h_d = r_r(t)^2 - |c - b_R|^2`.
pub fn reach(c: Vector2<f64>, t: f64, target: Vector2<f64>, schedule: &ReachSchedule) -> Barrier {
    let d = c - target;
    let r = schedule.radius(t);
    Barrier {
        value: r * r - d.norm_squared(),
        gradient: -2.0 * d,
        time_derivative: 2.0 * r * schedule.rate(t),
    }
}
