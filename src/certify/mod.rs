//! The independent judge (DESIGN §2.5): true shapes, engine poses, exact distances.
//!
//! It is built from the world's geometry alone and fed the plant's true poses and velocities
//! after every step. It never reads the controller: no barrier values, no zone radius, no
//! bounding balls. (A test fails if any file here names the controller's module.)
//!
//! Per step and obstacle it computes the signed distance (parry `contact`/`distance`), the
//! Lipschitz lower bound over the step (the proof), parry's nonlinear time of impact where
//! that bound is not comfortable (the cross-check), and takes the engine's own contacts.

mod geometry;
mod swept;

pub use geometry::{farthest_distance, signed_distance};
pub use swept::{lipschitz_bound, point_speed_bound};

use crate::world::shape::ShapeSpec;
use crate::world::{Kinematics, ReachMode, World};
use nalgebra::Vector2;
use parry2d_f64::shape::{Ball, SharedShape};
use serde::Serialize;

/// Margin below which a swept bound does not certify a step (float and GJK tolerance).
pub const TOLERANCE: f64 = 1e-9;

/// The judge's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every step's swept bound is clear, and the target was reached at `t_f`.
    Certified,
    /// A contact was found (sampled, by time of impact, or by the engine), or the run ended
    /// outside the target at `t_f`.
    Violated,
    /// Nothing was seen to touch, but something could not be proven: a swept bound failed
    /// between clear samples, or the run stopped before `t_f`.
    Inconclusive,
}

impl Verdict {
    /// The name used in tables and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Certified => "certified",
            Verdict::Violated => "violated",
            Verdict::Inconclusive => "inconclusive",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// So that `summary.verdict == "certified"` reads as it says.
impl PartialEq<&str> for Verdict {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

/// How a contact was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Witness {
    /// A sample's signed distance was `<= 0`.
    Sample,
    /// Parry's time of impact found a contact between two clear samples.
    TimeOfImpact,
    /// Rapier reported a contact point at `dist <= 0` while parry's sample was clear.
    Engine,
}

/// The first contact.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Contact {
    /// When.
    pub time: f64,
    /// Which obstacle (world order).
    pub obstacle: usize,
    /// Penetration depth (>= 0; 0 is exact touching or a between-samples impact).
    pub depth: f64,
    /// How it was found.
    pub witness: Witness,
}

/// The judge's answer for one run, with its witness.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Certificate {
    /// The verdict.
    pub verdict: Verdict,
    /// Smallest sampled signed distance to any obstacle.
    pub min_clearance: f64,
    /// When it happened.
    pub min_clearance_time: f64,
    /// To which obstacle (`null` with no obstacles).
    pub min_clearance_obstacle: Option<usize>,
    /// Smallest Lipschitz lower bound over any step.
    pub min_swept_bound: f64,
    /// When (start of the step).
    pub min_swept_time: f64,
    /// For which obstacle.
    pub min_swept_obstacle: Option<usize>,
    /// Steps whose swept bound was not above [`TOLERANCE`] although both samples were clear.
    pub unproven_steps: usize,
    /// Steps checked with parry's time of impact (those without a comfortable swept bound).
    pub toi_checks: usize,
    /// Samples at which rapier itself reported touching an obstacle.
    pub engine_contacts: usize,
    /// The first contact, if any.
    pub first_violation: Option<Contact>,
    /// Whether the run reached `t_f`.
    pub completed: bool,
    /// Whether the target held the body (reference point or whole shape) at `t_f`.
    pub reached: bool,
    /// `|x(t_f) - b_R|`.
    pub final_distance: f64,
    /// Why the verdict is not `certified`, in words.
    pub reasons: Vec<String>,
}

#[derive(Clone, Copy)]
struct Best {
    value: f64,
    time: f64,
    obstacle: Option<usize>,
}

impl Best {
    fn new() -> Best {
        Best {
            value: f64::INFINITY,
            time: 0.0,
            obstacle: None,
        }
    }
    fn offer(&mut self, value: f64, time: f64, obstacle: usize) {
        if value < self.value {
            *self = Best {
                value,
                time,
                obstacle: Some(obstacle),
            };
        }
    }
}

/// Errors of the judge: a shape it cannot measure.
#[derive(Debug, thiserror::Error)]
pub enum CertifyError {
    /// A world shape could not be turned into a parry shape.
    #[error("cannot certify: {0}")]
    Shape(String),
}

/// The last sample, kept to judge the step that follows it.
struct Previous {
    t: f64,
    body: Kinematics,
    obstacles: Vec<Kinematics>,
    distances: Vec<f64>,
}

/// Keeps the earliest contact.
fn flag(first: &mut Option<Contact>, contact: Contact) {
    if first.is_none() {
        *first = Some(contact);
    }
}

/// One run's judge.
pub struct Judge {
    body: SharedShape,
    body_spec: Option<ShapeSpec>,
    body_reach: f64,
    obstacles: Vec<(SharedShape, f64)>,
    target: (Vector2<f64>, f64, ReachMode),
    horizon: f64,
    prev: Option<Previous>,
    distances: Vec<f64>,
    swept: Vec<f64>,
    clearance: Best,
    swept_min: Best,
    unproven: usize,
    toi_checks: usize,
    engine_contacts: usize,
    first_violation: Option<Contact>,
    last_body: Option<(f64, Kinematics)>,
}

impl Judge {
    /// Builds the judge from the world's true geometry only.
    pub fn new(world: &World) -> Result<Judge, CertifyError> {
        let body = match world.body_shape() {
            Some(s) => s
                .to_parry()
                .map_err(|e| CertifyError::Shape(format!("body: {e}")))?,
            None => SharedShape::new(Ball::new(0.0)),
        };
        let obstacles = world
            .obstacles
            .iter()
            .enumerate()
            .map(|(j, o)| {
                o.shape
                    .to_parry()
                    .map(|s| (s, o.shape.reach_from_origin()))
                    .map_err(|e| CertifyError::Shape(format!("obstacle {}: {e}", o.label(j))))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let n = obstacles.len();
        Ok(Judge {
            body,
            body_spec: world.body_shape(),
            body_reach: world.body_radius(),
            obstacles,
            target: (
                world.target_center(),
                world.target.radius.0,
                world.target.reach,
            ),
            horizon: world.horizon.0,
            prev: None,
            distances: vec![f64::INFINITY; n],
            swept: vec![f64::INFINITY; n],
            clearance: Best::new(),
            swept_min: Best::new(),
            unproven: 0,
            toi_checks: 0,
            engine_contacts: 0,
            first_violation: None,
            last_body: None,
        })
    }

    /// Judges one sample: the body's and the obstacles' true poses and twists at `t`, and
    /// which obstacles the engine reports touching (all `false` for plants without one).
    pub fn observe(
        &mut self,
        t: f64,
        body: &Kinematics,
        obstacles: &[Kinematics],
        engine: &[bool],
    ) {
        for (j, ((shape, _), k)) in self.obstacles.iter().zip(obstacles).enumerate() {
            let d = signed_distance(self.body.as_ref(), body, shape.as_ref(), k);
            self.distances[j] = d;
            self.clearance.offer(d, t, j);
        }
        // The step that ends here: between two clear samples, prove it or look harder.
        if let Some(prev) = self.prev.take() {
            let h = t - prev.t;
            let body_speed = point_speed_bound(&prev.body, body, h, self.body_reach);
            for (j, (shape, reach)) in self.obstacles.iter().enumerate() {
                let l =
                    body_speed + point_speed_bound(&prev.obstacles[j], &obstacles[j], h, *reach);
                let (d0, d1) = (prev.distances[j], self.distances[j]);
                let bound = lipschitz_bound(d0, d1, l, h);
                self.swept[j] = bound;
                self.swept_min.offer(bound, prev.t, j);
                let clear = d0 > 0.0 && d1 > 0.0;
                if clear && bound <= TOLERANCE {
                    self.unproven += 1;
                }
                // Cross-check only where the bound is within a step's travel of failing.
                if clear && bound <= l * h {
                    self.toi_checks += 1;
                    if let Some(toi) = swept::time_of_impact(
                        self.body.as_ref(),
                        &prev.body,
                        body,
                        shape.as_ref(),
                        &prev.obstacles[j],
                        &obstacles[j],
                        h,
                    ) {
                        flag(
                            &mut self.first_violation,
                            Contact {
                                time: prev.t + toi,
                                obstacle: j,
                                depth: 0.0,
                                witness: Witness::TimeOfImpact,
                            },
                        );
                    }
                }
            }
            self.prev = Some(prev);
        }
        for j in 0..self.obstacles.len() {
            let d = self.distances[j];
            if d <= 0.0 {
                flag(
                    &mut self.first_violation,
                    Contact {
                        time: t,
                        obstacle: j,
                        depth: (-d).max(0.0),
                        witness: Witness::Sample,
                    },
                );
            } else if engine.get(j).copied().unwrap_or(false) {
                flag(
                    &mut self.first_violation,
                    Contact {
                        time: t,
                        obstacle: j,
                        depth: 0.0,
                        witness: Witness::Engine,
                    },
                );
            }
        }
        self.engine_contacts += engine.iter().filter(|&&c| c).count();
        match &mut self.prev {
            Some(p) => {
                p.t = t;
                p.body = *body;
                p.obstacles.copy_from_slice(obstacles);
                p.distances.copy_from_slice(&self.distances);
            }
            None => {
                self.prev = Some(Previous {
                    t,
                    body: *body,
                    obstacles: obstacles.to_vec(),
                    distances: self.distances.clone(),
                })
            }
        }
        self.last_body = Some((t, *body));
    }

    /// Signed distances of the last sample, one per obstacle.
    pub fn distances(&self) -> &[f64] {
        &self.distances
    }

    /// Swept lower bounds over the step that ended at the last sample.
    pub fn swept_bounds(&self) -> &[f64] {
        &self.swept
    }

    /// Closes the run and returns the certificate.
    pub fn finish(&self) -> Certificate {
        let (center, radius, mode) = self.target;
        let (t_end, body) = self.last_body.unwrap_or((
            0.0,
            Kinematics {
                position: Vector2::repeat(f64::NAN),
                ..Kinematics::rest()
            },
        ));
        let completed = t_end >= self.horizon - 1e-9;
        let final_distance = (body.position - center).norm();
        let inside = match mode {
            ReachMode::Point => final_distance <= radius,
            ReachMode::Shape => farthest_distance(self.body_spec.as_ref(), &body, center) <= radius,
        };
        let reached = completed && inside;
        let mut reasons = Vec::new();
        if let Some(c) = &self.first_violation {
            let how = match c.witness {
                Witness::Sample => "at a sample",
                Witness::TimeOfImpact => "between samples (parry time of impact)",
                Witness::Engine => "by the engine's contact report",
            };
            reasons.push(format!(
                "touched obstacle #{} at t = {:.4} {how} (depth {:.3e})",
                c.obstacle, c.time, c.depth
            ));
        }
        if !completed {
            reasons.push(format!(
                "the run stopped at t = {t_end:.4}, before t_f = {}",
                self.horizon
            ));
        } else if !reached {
            reasons.push(format!(
                "missed the target: at t_f the body is {final_distance:.4} from its center (radius {radius})"
            ));
        }
        if self.unproven > 0 {
            reasons.push(format!(
                "{} step(s) between clear samples could not be proven clear (swept bound {:.3e} at t = {:.4})",
                self.unproven, self.swept_min.value, self.swept_min.time
            ));
        }
        let verdict = if self.first_violation.is_some() || (completed && !reached) {
            Verdict::Violated
        } else if !completed || self.unproven > 0 {
            Verdict::Inconclusive
        } else {
            Verdict::Certified
        };
        Certificate {
            verdict,
            min_clearance: self.clearance.value,
            min_clearance_time: self.clearance.time,
            min_clearance_obstacle: self.clearance.obstacle,
            min_swept_bound: self.swept_min.value,
            min_swept_time: self.swept_min.time,
            min_swept_obstacle: self.swept_min.obstacle,
            unproven_steps: self.unproven,
            toi_checks: self.toi_checks,
            engine_contacts: self.engine_contacts,
            first_violation: self.first_violation.clone(),
            completed,
            reached,
            final_distance,
            reasons,
        }
    }
}
