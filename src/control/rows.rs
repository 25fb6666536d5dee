//! One avoid row of the CBF-QP (paper eqs. 6 and 9) per obstacle ball or convex part, each
//! grown by how far the zone and the obstacle can close in over half a step, and the speed cap
//! the broad phase over still obstacles keeps its left-out rows valid for ([`super::far`]).

use super::ObstacleBall;
use super::barrier;
use super::perceive::Uncertainty;
use super::qp::Constraint;
use super::shape::{ObstaclePose, Part};
use super::vcz::VczConfig;
use nalgebra::Vector2;

/// The avoid row of obstacle ball `o` at zone centre `c` (paper eq. 6), its ball grown by how
/// far the zone (at `speed`) and the obstacle can close in over half a step.
pub(super) fn ball_row(
    o: &ObstacleBall,
    c: Vector2<f64>,
    speed: f64,
    cfg: &VczConfig,
) -> Constraint {
    if o.hidden {
        return Constraint::vacuous();
    }
    // A sensed obstacle's bounds (zero otherwise, adding nothing): the ball grows by the
    // centre's error, and `dh/dt` takes the worst `b'` within its error (the paper's `b'`
    // term, robustly).
    let u = o.uncertainty;
    let grow = (speed + o.velocity.norm() + u.center_velocity) * cfg.period / 2.0;
    let r = o.radius + grow + u.center;
    let mut h = barrier::avoid(c, o.center, o.velocity, r, cfg.zone_radius);
    if u.center_velocity > 0.0 {
        h.time_derivative -= 2.0 * (c - o.center).norm() * u.center_velocity;
    }
    Constraint::cbf(&h, cfg.alpha_avoid)
}

/// The speed the [`super::far`] skip keeps its rows valid for: past `sqrt 2` times the zone
/// speed limit (no answer leaves the box), else twice the nominal law's top speed (the fastest
/// nominal, steered or not); without either, nothing is skipped.
pub(super) fn far_cap(config: &VczConfig, speed_limit: Option<f64>) -> Option<f64> {
    match (speed_limit, config.nominal) {
        (Some(m), _) => Some(1.5 * m),
        (None, Some((_, top))) => Some(2.0 * top),
        (None, None) => None,
    }
}

/// The avoid row of convex part `part` placed at `pose` (the `shape` model; crate docs, "The
/// shape barrier"), at zone centre `c` moving at `speed`; `seen` is its obstacle's ball as
/// sensed (a hidden one writes the vacuous row).
pub(super) fn shape_row(
    part: &Part,
    pose: &ObstaclePose,
    seen: Option<&ObstacleBall>,
    (c, speed): (Vector2<f64>, f64),
    cfg: &VczConfig,
    body_radius: f64,
) -> Constraint {
    if seen.is_some_and(|b| b.hidden) {
        return Constraint::vacuous();
    }
    let u: Uncertainty = seen.map_or_else(Default::default, |b| b.uncertainty);
    // A point at `reach` from the origin errs by `e_p + reach min(e_θ, 2)`, its velocity by
    // `e_v + reach (e_w + |w| min(e_θ, 2))` (zero when exact).
    let turn = u.angle.min(2.0);
    let slip = u.velocity + part.reach * (u.spin + pose.spin.abs() * turn);
    let closing = speed + pose.velocity.norm() + pose.spin.abs() * part.reach + slip;
    let margin = cfg.zone_radius
        + body_radius
        + closing * cfg.period / 2.0
        + (u.position + part.reach * turn);
    let mut h = barrier::avoid_shape(c, &part.shape, pose, margin);
    if slip > 0.0 {
        h.time_derivative -= slip;
    }
    Constraint::cbf(&h, cfg.alpha_avoid)
}
