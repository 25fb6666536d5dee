//! Pre-flight checks of the paper's assumptions, in words (`vcz check`).
//!
//! These use the controller's view because the assumptions are about what the QP will see:
//! bounding balls grown by the body radius for the `ball` model, the true shapes for the
//! `shape` model (`joined.rs`); the body-overlap check uses the true shapes.

use super::rigid::symmetric_part_min_eig;
use super::{ObstacleModel, PlantSpec, ReachMode, World};
use nalgebra::{Matrix2, Vector2};
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::shape::Ball;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

mod joined;
mod separation;
pub use separation::{TightPair, separation_violations, tight_pairs};

/// One violated assumption, said in words.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// Which assumption or rule, e.g. "Assumption 2.2".
    pub rule: &'static str,
    /// What is wrong, with the numbers.
    pub message: String,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.rule, self.message)
    }
}

/// The rule "Assumption 2.2 (obstacle separation)".
pub const SEPARATION: &str = "Assumption 2.2 (obstacle separation)";
/// The rule "Assumption 2.3 (free target)".
pub const FREE_TARGET: &str = "Assumption 2.3 (free target)";
/// The rule "r_c < r_R".
pub const ZONE_IN_TARGET: &str = "r_c < r_R";
/// The rule "reach schedule (r_rf <= r_R - r_c)".
pub const REACH_END: &str = "reach schedule (r_rf <= r_R - r_c)";
/// The rule "initial zone clear (h_j(0) >= 0)".
pub const INITIAL_ZONE: &str = "initial zone clear (h_j(0) >= 0)";
/// The rule "reach schedule (r_r0 >= |c(0) - b_R|)".
pub const REACH_START: &str = "reach schedule (r_r0 >= |c(0) - b_R|)";
/// The rule "reach feasibility (alpha_reach >= 2 |r_r'| / r_rf)".
pub const REACH_FEASIBLE: &str = "reach feasibility (alpha_reach >= 2 |r_r'| / r_rf)";
/// The rule "Assumption 1 (sign-definite g)".
pub const SIGN_G: &str = "Assumption 1 (sign-definite g)";
/// The rule "initial velocity in the funnel (xi2(0) < 1)".
pub const INITIAL_VELOCITY: &str = "initial velocity in the funnel (xi2(0) < 1)";
/// The rule "body starts clear".
pub const BODY_CLEAR: &str = "body starts clear";
/// The rule "Assumption 1 (sign-definite B)": the rigid actuator `B + B^T` is positive definite.
pub const SIGN_B: &str = "Assumption 1 (sign-definite B)";

/// The rules that apply to `world`, in the order [`check`] reports them.
pub fn rules(world: &World) -> Vec<&'static str> {
    let mut r = vec![
        SEPARATION,
        FREE_TARGET,
        ZONE_IN_TARGET,
        REACH_END,
        INITIAL_ZONE,
        BODY_CLEAR,
        REACH_START,
        REACH_FEASIBLE,
    ];
    match &world.plant {
        PlantSpec::Ode(_) => r.push(SIGN_G),
        PlantSpec::Rigid(_) => r.extend([INITIAL_VELOCITY, SIGN_B]),
    }
    r
}

/// One assumption's result on one world, in words (`summary.json`'s `assumptions`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Assessment {
    /// Which assumption or rule (a name of the table; owned when read back from a file).
    pub rule: Cow<'static, str>,
    /// Whether it holds.
    pub holds: bool,
    /// `holds`, or what is wrong, with the numbers.
    pub result: String,
}

/// Every applicable assumption with its result: the premise a run's guarantee rests on.
pub fn assess(world: &World) -> Vec<Assessment> {
    let violations = check(world);
    rules(world)
        .into_iter()
        .map(|rule| {
            let broken: Vec<&str> = violations
                .iter()
                .filter(|v| v.rule == rule)
                .map(|v| v.message.as_str())
                .collect();
            Assessment {
                rule: Cow::Borrowed(rule),
                holds: broken.is_empty(),
                result: if broken.is_empty() {
                    "holds".into()
                } else {
                    broken.join("; ")
                },
            }
        })
        .collect()
}

/// How many instants in `[0, t_f]` the time-sampled checks look at, at most.
const MAX_SAMPLES: usize = 20_000;

/// The numbers every check reads, derived once per world.
#[derive(Clone)]
struct Premises<'a> {
    world: &'a World,
    s: super::Schedule,
    rc: f64,
    ra: f64,
    tf: f64,
    bo: Vector2<f64>,
    rr: f64,
    x0: Vector2<f64>,
    /// Each obstacle's local bounding ball (computed once: a polygon's is a Welzl pass).
    local: Vec<(Vector2<f64>, f64)>,
    /// Each bounding radius grown by the body's, `r_j + R_a`.
    grown: Vec<f64>,
}

impl Premises<'_> {
    /// Obstacle `j`'s bounding-ball center at `t`.
    fn ball(&self, j: usize, t: f64) -> Vector2<f64> {
        self.world.obstacles[j].ball_from(self.local[j], t).0
    }

    /// Assumption 2.3: the target is free of obstacles at `t_f`.
    fn free_target(&self, out: &mut Vec<Violation>) {
        let Premises {
            world, tf, bo, rr, ..
        } = *self;
        let grown = &self.grown;
        // Assumption 2.3: the target is free of obstacles at t_f.
        for (j, o) in world.obstacles.iter().enumerate() {
            let d = (self.ball(j, tf) - bo).norm();
            if d < grown[j] + rr {
                out.push(Violation {
                rule: FREE_TARGET,
                message: format!(
                    "obstacle {} overlaps the target at t_f = {tf}: its bounding ball is {:.4} from \
                     the target center, less than {:.4}",
                    o.label(j),
                    d,
                    grown[j] + rr
                ),
            });
            }
        }
    }

    /// The zone fits inside the target, and so does the end of the reach schedule.
    fn target_fit(&self, out: &mut Vec<Violation>) {
        let Premises {
            world,
            s,
            rc,
            ra,
            rr,
            ..
        } = *self;
        // The zone must fit inside the target.
        let need_rc = if world.target.reach == ReachMode::Shape {
            rc + ra
        } else {
            rc
        };
        if need_rc >= rr {
            out.push(Violation {
                rule: ZONE_IN_TARGET,
                message: format!(
                    "the zone radius{} {need_rc:.4} is not smaller than the target radius {rr:.4}",
                    if world.target.reach == ReachMode::Shape {
                        " plus the body radius"
                    } else {
                        ""
                    }
                ),
            });
        }
        if s.reach_end > rr - need_rc + 1e-12 {
            out.push(Violation {
            rule: REACH_END,
            message: format!(
                "reach_radius_end {:.4} exceeds r_R - r_c{} = {:.4}, so the zone could end outside the target",
                s.reach_end,
                if world.target.reach == ReachMode::Shape { " - R_a" } else { "" },
                rr - need_rc
            ),
        });
        }
    }

    /// `x(0)` in `C(0)` (`c(0) = x(0)` by construction) and `C(0)` clear of every obstacle.
    fn initial_zone(&self, out: &mut Vec<Violation>) {
        let Premises {
            world, rc, ra, x0, ..
        } = *self;
        let grown = &self.grown;
        // x(0) in C(0) (c(0) = x(0) by construction) and C(0) clear of every obstacle.
        for (j, o) in world.obstacles.iter().enumerate() {
            let d = (x0 - self.ball(j, 0.0)).norm();
            if d < grown[j] + rc {
                out.push(Violation {
                rule: INITIAL_ZONE,
                message: format!(
                    "the initial zone around x(0) = ({:.3}, {:.3}) overlaps obstacle {}: center distance {:.4} < {:.4} \
                     (its bounding radius{} plus r_c)",
                    x0.x,
                    x0.y,
                    o.label(j),
                    d,
                    grown[j] + rc,
                    if ra > 0.0 { " plus the body radius" } else { "" }
                ),
            });
            }
        }
    }

    /// The reach schedule starts around `c(0)` and stays feasible near the target.
    fn reach_schedule(&self, out: &mut Vec<Violation>) {
        let Premises { s, tf, bo, x0, .. } = *self;
        // r_r0 >= |c(0) - b_R|.
        let d0 = (x0 - bo).norm();
        if s.reach_start < d0 {
            out.push(Violation {
            rule: REACH_START,
            message: format!(
                "reach_radius_start {:.4} is smaller than the initial distance to the target {:.4}",
                s.reach_start, d0
            ),
        });
        }

        // alpha_reach >= 2 |r_r'| / r_rf keeps the QP feasible near the target.
        let need_alpha = 2.0 * ((s.reach_start - s.reach_end) / tf).abs() / s.reach_end;
        if s.alpha_reach < need_alpha {
            out.push(Violation {
            rule: REACH_FEASIBLE,
            message: format!(
                "alpha_reach = {:.4} is below 2 |r_r'| / r_rf = {:.4}: near the target the reach \
                 constraint cannot be met without slack",
                s.alpha_reach, need_alpha
            ),
        });
        }
    }

    /// Assumption 1 (the sign of the input gain), and a rigid body's initial velocity funnel.
    fn plant_sign(&self, out: &mut Vec<Violation>) {
        let Premises { world, x0, .. } = *self;
        match &world.plant {
            PlantSpec::Ode(o) => {
                // Assumption 1: the symmetric part of g has the sign of k (checked at x(0), t = 0).
                let g = Matrix2::from_fn(|r, c| o.g[r][c].eval(0.0, x0.x, x0.y));
                let k = world.controller.gain.map_or(0.0, |k| k.0);
                let e = symmetric_part_min_eig(&(g * k.signum()));
                if e <= 0.0 || e.is_nan() {
                    out.push(Violation {
                    rule: SIGN_G,
                    message: format!(
                        "at x(0), (g + g^T)/2 is not {} definite (smallest eigenvalue of sign(k) g_s is {e:.4}), \
                         so the sign of the gain k = {k} is wrong or g is not sign-definite",
                        if k > 0.0 { "positive" } else { "negative" }
                    ),
                });
                }
            }
            PlantSpec::Rigid(r) => {
                let e = symmetric_part_min_eig(&r.actuator.gain.matrix());
                if e.is_nan() || e <= 0.0 {
                    out.push(Violation {
                    rule: SIGN_B,
                    message: format!(
                        "the actuator's symmetric part (B + B^T)/2 has smallest eigenvalue {e:.4}, \
                         so a force along the command can push against it"
                    ),
                });
                }
                if let Some(c) = &world.controller.cascade {
                    let v0 = Vector2::new(r.velocity[0].0, r.velocity[1].0).norm();
                    if v0 >= c.rho0.0 {
                        out.push(Violation {
                            rule: INITIAL_VELOCITY,
                            message: format!(
                                "|v(0) - v_d(0)| = {v0:.4} is not below rho0 = {:.4}",
                                c.rho0.0
                            ),
                        });
                    }
                }
            }
        }
    }
}

/// The numbers every check reads, derived once.
fn premises(world: &World) -> Premises<'_> {
    let s = world.schedule();
    let local: Vec<(Vector2<f64>, f64)> = world
        .obstacles
        .iter()
        .map(|o| o.shape.bounding_ball())
        .collect();
    Premises {
        world,
        s,
        rc: s.zone_radius,
        ra: s.body_radius,
        tf: world.horizon.0,
        bo: world.target_center(),
        rr: world.target.radius.0,
        x0: world.start(),
        grown: local.iter().map(|b| b.1 + s.body_radius).collect(),
        local,
    }
}

/// Checks every assumption; an empty list means the world is admissible.
pub fn check(world: &World) -> Vec<Violation> {
    let p = premises(world);
    let mut out = Vec::new();
    if world.controller.obstacles == ObstacleModel::Shape {
        p.joined(&mut out);
    } else {
        p.separation(true, &mut out);
    }
    if world.controller.obstacles == ObstacleModel::Shape {
        p.shapes_clear(&mut out);
        p.target_fit(&mut out);
    } else {
        p.free_target(&mut out);
        p.target_fit(&mut out);
        p.initial_zone(&mut out);
    }
    out.extend(body_overlaps(world));
    p.reach_schedule(&mut out);
    p.plant_sign(&mut out);
    out
}

/// True-shape overlap at `t = 0` between the body and any obstacle.
fn body_overlaps(world: &World) -> Vec<Violation> {
    let mut out = Vec::new();
    let body = match world.body_shape() {
        Some(s) => match s.to_parry() {
            Ok(s) => s,
            Err(_) => return out,
        },
        None => parry2d_f64::shape::SharedShape::new(Ball::new(0.0)),
    };
    let angle = match &world.plant {
        PlantSpec::Rigid(r) => r.angle.0,
        PlantSpec::Ode(_) => 0.0,
    };
    let x0 = world.start();
    let pb = Pose::new(Vector::new(x0.x, x0.y), angle);
    for (j, o) in world.obstacles.iter().enumerate() {
        let Ok(shape) = o.shape.to_parry() else {
            continue;
        };
        let k = o.kinematics(0.0);
        let po = Pose::new(Vector::new(k.position.x, k.position.y), k.angle);
        if let Ok(Some(c)) =
            parry2d_f64::query::contact(&pb, body.as_ref(), &po, shape.as_ref(), 0.0)
            && c.dist <= 0.0
        {
            out.push(Violation {
                rule: BODY_CLEAR,
                message: format!(
                    "the body starts overlapping obstacle {} (penetration depth {:.4})",
                    o.label(j),
                    -c.dist
                ),
            });
        }
    }
    out
}
