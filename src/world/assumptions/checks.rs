//! The functions of the assumption table ([`super::TABLE`]), one per rule: each returns what
//! is wrong, one message per violation, in words with the numbers. The `shape` model's
//! geometry is in `joined.rs`, the broad phase of Assumption 2.2 in `separation.rs`.

use super::premises::Premises;
use crate::world::rigid::symmetric_part_min_eig;
use crate::world::{ObstacleModel, PlantSpec, ReachMode, World};
use nalgebra::{Matrix2, Vector2};
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::shape::{Ball, SharedShape};

/// Whether the controller sees the obstacles' true shapes (else their bounding balls).
fn shape_model(p: &Premises) -> bool {
    p.world.controller.obstacles == ObstacleModel::Shape
}

/// Assumption 2.2: the zone fits between any two obstacles, or (`shape` model) they join.
pub(super) fn separation(p: &Premises) -> Vec<String> {
    if shape_model(p) {
        p.joined()
    } else {
        p.separation(true)
    }
}

/// Assumption 2.3: the target is free of obstacles at `t_f`.
pub(super) fn free_target(p: &Premises) -> Vec<String> {
    if shape_model(p) {
        return p.shapes_free_target();
    }
    let Premises { world, tf, rr, .. } = *p;
    (balls_within(p, tf, p.bo, rr).into_iter())
        .map(|(j, d, need)| {
            format!(
                "obstacle {} overlaps the target at t_f = {tf}: its bounding ball is {d:.4} from \
                 the target center, less than {need:.4}",
                world.obstacles[j].label(j),
            )
        })
        .collect()
}

/// Each obstacle `j` whose bounding ball at `t` is closer to `point` than `r_j + R_a + pad`,
/// with that center distance and that need.
fn balls_within(p: &Premises, t: f64, point: Vector2<f64>, pad: f64) -> Vec<(usize, f64, f64)> {
    (0..p.world.obstacles.len())
        .map(|j| (j, (p.ball(j, t) - point).norm(), p.grown[j] + pad))
        .filter(|(_, d, need)| d < need)
        .collect()
}

/// What the zone must clear inside the target: `r_c`, plus `R_a` when the body must reach
/// with its whole shape.
fn zone_need(p: &Premises) -> (f64, bool) {
    let whole = p.world.target.reach == ReachMode::Shape;
    (if whole { p.rc + p.ra } else { p.rc }, whole)
}

/// `r_c < r_R`: the zone fits inside the target.
pub(super) fn zone_in_target(p: &Premises) -> Vec<String> {
    let (need_rc, whole) = zone_need(p);
    let rr = p.rr;
    (need_rc >= rr)
        .then(|| {
            format!(
                "the zone radius{} {need_rc:.4} is not smaller than the target radius {rr:.4}",
                if whole { " plus the body radius" } else { "" }
            )
        })
        .into_iter()
        .collect()
}

/// `r_rf <= r_R - r_c` (below eq. (8)): the reach schedule ends inside the target.
pub(super) fn reach_end(p: &Premises) -> Vec<String> {
    let (need_rc, whole) = zone_need(p);
    let end = p.s.reach_end;
    (end > p.rr - need_rc + 1e-12)
        .then(|| {
            format!(
                "reach_radius_end {end:.4} exceeds r_R - r_c{} = {:.4}, so the zone could end outside the target",
                if whole { " - R_a" } else { "" },
                p.rr - need_rc
            )
        })
        .into_iter()
        .collect()
}

/// `h_j(0) >= 0` (eq. (7) at `t = 0`): `x(0)` in `C(0)` (`c(0) = x(0)` by construction)
/// and `C(0)` clear of every obstacle.
pub(super) fn initial_zone(p: &Premises) -> Vec<String> {
    if shape_model(p) {
        return p.shapes_initial_zone();
    }
    let Premises {
        world, rc, ra, x0, ..
    } = *p;
    (balls_within(p, 0.0, x0, rc).into_iter())
        .map(|(j, d, need)| {
            format!(
                "the initial zone around x(0) = ({:.3}, {:.3}) overlaps obstacle {}: center distance {d:.4} < {need:.4} \
                 (its bounding radius{} plus r_c)",
                x0.x,
                x0.y,
                world.obstacles[j].label(j),
                if ra > 0.0 { " plus the body radius" } else { "" }
            )
        })
        .collect()
}

/// The body's true shape overlaps no obstacle's at `t = 0` (the testbed's; the paper's body
/// is a point).
pub(super) fn body_clear(p: &Premises) -> Vec<String> {
    let world = p.world;
    let body = match world.body_shape() {
        Some(s) => match s.to_parry() {
            Ok(s) => s,
            Err(_) => return Vec::new(),
        },
        None => SharedShape::new(Ball::new(0.0)),
    };
    let angle = match &world.plant {
        PlantSpec::Rigid(r) => r.angle.0,
        PlantSpec::Ode(_) => 0.0,
    };
    let pb = Pose::new(Vector::new(p.x0.x, p.x0.y), angle);
    let mut out = Vec::new();
    for (j, (o, shape)) in world.obstacles.iter().zip(p.parry_shapes()).enumerate() {
        let Some(shape) = shape else {
            continue;
        };
        if let Ok(Some(c)) =
            parry2d_f64::query::contact(&pb, body.as_ref(), &p.pose(j, 0.0), shape.as_ref(), 0.0)
            && c.dist <= 0.0
        {
            out.push(format!(
                "the body starts overlapping obstacle {} (penetration depth {:.4})",
                o.label(j),
                -c.dist
            ));
        }
    }
    out
}

/// `r_r0 >= |c(0) - b_R|` (below eq. (8)): the reach ball starts around the zone.
pub(super) fn reach_start(p: &Premises) -> Vec<String> {
    let d0 = (p.x0 - p.bo).norm();
    let start = p.s.reach_start;
    (start < d0)
        .then(|| {
            format!(
                "reach_radius_start {start:.4} is smaller than the initial distance to the target {d0:.4}"
            )
        })
        .into_iter()
        .collect()
}

/// `alpha_reach >= 2 |r_r'| / r_rf` keeps the QP feasible near the target (Assumption 3 for
/// the reach constraint, eq. (8)).
pub(super) fn reach_feasible(p: &Premises) -> Vec<String> {
    let s = p.s;
    let need_alpha = 2.0 * ((s.reach_start - s.reach_end) / p.tf).abs() / s.reach_end;
    (s.alpha_reach < need_alpha)
        .then(|| {
            format!(
                "alpha_reach = {:.4} is below 2 |r_r'| / r_rf = {need_alpha:.4}: near the target the reach \
                 constraint cannot be met without slack",
                s.alpha_reach
            )
        })
        .into_iter()
        .collect()
}

/// Assumption 1: the symmetric part of `g` has the sign of `k` (checked at `x(0)`, `t = 0`).
pub(super) fn sign_g(p: &Premises) -> Vec<String> {
    let PlantSpec::Ode(o) = &p.world.plant else {
        return Vec::new();
    };
    let x0 = p.x0;
    let g = Matrix2::from_fn(|r, c| o.g[r][c].eval(0.0, x0.x, x0.y));
    let k = p.world.controller.gain.map_or(0.0, |k| k.0);
    let e = symmetric_part_min_eig(&(g * k.signum()));
    (e <= 0.0 || e.is_nan())
        .then(|| {
            format!(
                "at x(0), (g + g^T)/2 is not {} definite (smallest eigenvalue of sign(k) g_s is {e:.4}), \
                 so the sign of the gain k = {k} is wrong or g is not sign-definite",
                if k > 0.0 { "positive" } else { "negative" }
            )
        })
        .into_iter()
        .collect()
}

/// A rigid body's initial velocity inside the cascade's funnel: `xi2(0) < 1`.
pub(super) fn initial_velocity(p: &Premises) -> Vec<String> {
    let (PlantSpec::Rigid(r), Some(c)) = (&p.world.plant, &p.world.controller.cascade) else {
        return Vec::new();
    };
    let v0 = Vector2::new(r.velocity[0].0, r.velocity[1].0).norm();
    (v0 >= c.rho0.0)
        .then(|| {
            format!(
                "|v(0) - v_d(0)| = {v0:.4} is not below rho0 = {:.4}",
                c.rho0.0
            )
        })
        .into_iter()
        .collect()
}

/// Assumption 1 for a rigid body: the actuator's `B + B^T` is positive definite.
pub(super) fn sign_b(p: &Premises) -> Vec<String> {
    let PlantSpec::Rigid(r) = &p.world.plant else {
        return Vec::new();
    };
    let e = symmetric_part_min_eig(&r.actuator.gain.matrix());
    (e.is_nan() || e <= 0.0)
        .then(|| {
            format!(
                "the actuator's symmetric part (B + B^T)/2 has smallest eigenvalue {e:.4}, \
                 so a force along the command can push against it"
            )
        })
        .into_iter()
        .collect()
}

/// Every world.
pub(super) fn any(_: &World) -> bool {
    true
}

/// Worlds whose plant is an ODE `x' = f + g u`.
pub(super) fn ode(w: &World) -> bool {
    matches!(w.plant, PlantSpec::Ode(_))
}

/// Worlds whose plant is a rigid body.
pub(super) fn rigid(w: &World) -> bool {
    matches!(w.plant, PlantSpec::Rigid(_))
}
