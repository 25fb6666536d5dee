//! The pre-flight between bodies of a multi-body world. Each body's own premises (its zone
//! clear of the obstacles at the start, its target free at its deadline, ...) are the
//! single-body checks ([`super::assumptions::check`] on its world); here are the ones that
//! join two bodies, each refused in words:
//!
//! - the zones fit beside each other at the start: `|x_i(0) - x_j(0)| > r_ci + r_cj + R_i + R_j`
//!   (the zones start centred on the bodies);
//! - the targets are far enough apart at the deadline: the zone centres must then be within
//!   the final reach radii `r_rf` of their targets, so the two reach balls, grown by the zones
//!   and the bodies, must not meet: `|b_i - b_j| >= r_rf,i + r_rf,j + r_ci + r_cj + R_i + R_j`.
//!   Otherwise the reach rows and the peer row cannot all hold at `t_f`;
//! - per body, `alpha_avoid dt <= 1`: the peer rows' between-sample argument
//!   (`h_ij(s) >= (1 - alpha s) h_ij`, `control::peers`) needs it.

use super::bodies::Fleet;

/// One refused pair, in words.
#[derive(Clone, Debug, PartialEq)]
pub struct FleetProblem {
    /// The two bodies, `i < j` (`(i, i)` for a rule on one body).
    pub pair: (usize, usize),
    /// What is wrong, with the numbers.
    pub message: String,
}

impl std::fmt::Display for FleetProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// Every pair of bodies that does not fit, in pair order (empty: the fleet may run).
pub fn check(fleet: &Fleet) -> Vec<FleetProblem> {
    let n = fleet.bodies.len();
    let s: Vec<_> = fleet.bodies.iter().map(|w| w.schedule()).collect();
    let mut out = Vec::new();
    let dt = fleet.dt();
    for (i, si) in s.iter().enumerate() {
        if si.alpha_avoid * dt > 1.0 {
            out.push(FleetProblem {
                pair: (i, i),
                message: format!(
                    "body {}: alpha_avoid dt = {:.4} exceeds 1, so the zones' mutual rows \
                     cannot hold between samples (lower alpha_avoid or dt)",
                    fleet.labels[i],
                    si.alpha_avoid * dt
                ),
            });
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (&fleet.labels[i], &fleet.labels[j]);
            let zones = s[i].zone_radius + s[j].zone_radius + s[i].body_radius + s[j].body_radius;
            let start = (fleet.start(i) - fleet.start(j)).norm();
            if start <= zones {
                out.push(FleetProblem {
                    pair: (i, j),
                    message: format!(
                        "bodies {a} and {b} start {start:.4} m apart, but their zones and \
                         bodies need more than r_c + r_c + R + R = {zones:.4} m: the zones \
                         overlap at t = 0"
                    ),
                });
            }
            let apart = (fleet.target(i) - fleet.target(j)).norm();
            let need = zones + s[i].reach_end + s[j].reach_end;
            if apart < need {
                out.push(FleetProblem {
                    pair: (i, j),
                    message: format!(
                        "the targets of bodies {a} and {b} are {apart:.4} m apart, but at the \
                         deadline their zones may sit anywhere within the final reach radii \
                         ({:.4} m and {:.4} m) of them and need {zones:.4} m between centres: \
                         the targets must be at least {need:.4} m apart",
                        s[i].reach_end, s[j].reach_end
                    ),
                });
            }
        }
    }
    out
}
