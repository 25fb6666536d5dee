//! Closing a run: reach at `t_f`, the verdict and its reasons in words.

use super::{Certificate, Contact, Judge, PROOF_BOUND, Verdict, Witness, farthest_distance};
use crate::world::{Kinematics, ReachMode};
use nalgebra::Vector2;

/// How a touch first seen at `time` by `witness` (seen at `witness_time`) was found, in
/// words: the body–obstacle and the body–body judges say it alike.
pub(super) fn witness_words(witness: Witness, witness_time: f64, time: f64) -> &'static str {
    match witness {
        Witness::Sample if witness_time > time => {
            "first contact by parry time of impact; the sample after it overlaps"
        }
        Witness::Sample => "at a sample",
        Witness::TimeOfImpact => "between samples (parry time of impact)",
        Witness::Between => "between samples (found by bisection)",
        Witness::Engine => "by the engine",
    }
}

/// Samples and steps clear in f64 but not by the rounding-safe bound, in words: the body–
/// obstacle and the body–body judges say it alike.
pub(super) fn band_reason(samples: usize, steps: usize) -> String {
    format!(
        "{samples} sample(s) and {steps} step(s) are clear in f64 but inside the rounding band: \
         their rounding-safe lower bound is not positive, so they are not proven clear"
    )
}

/// How a true touch was seen, in words.
fn touch_reason(c: &Contact) -> String {
    let how = witness_words(c.witness, c.witness_time, c.time);
    format!(
        "touched obstacle #{} at t = {:.4} {how} (depth {:.3e})",
        c.obstacle, c.time, c.depth
    )
}

impl Judge {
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
            reasons.push(touch_reason(c));
        }
        if let Some(c) = &self.first_engine_contact {
            reasons.push(format!(
                "the engine reported a contact with obstacle #{} at t = {:.4} while the true \
                 shapes were {:.3e} apart (speculative contact; {} sample(s) with engine \
                 contacts): no touch, but the engine's motion there is not the free motion",
                c.obstacle, c.time, c.gap, self.engine_contacts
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
                "{} step(s) between clear samples could not be proven clear, even bisected (swept bound {:.3e} at t = {:.4})",
                self.unproven, self.swept_min.value, self.swept_min.time
            ));
        }
        let band = self.band_samples + self.band_steps;
        if band > 0 {
            reasons.push(band_reason(self.band_samples, self.band_steps));
        }
        let verdict = if self.first_violation.is_some() || (completed && !reached) {
            Verdict::Violated
        } else if !completed || self.unproven > 0 || band > 0 || self.first_engine_contact.is_some()
        {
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
            bound: PROOF_BOUND.into(),
            min_proven_clearance: self.proven_clearance.value,
            min_proven_swept_bound: self.proven_swept.value,
            rounding_band_samples: self.band_samples,
            rounding_band_steps: self.band_steps,
            toi_checks: self.toi_checks,
            engine_contacts: self.engine_contacts,
            first_violation: self.first_violation.clone(),
            first_engine_contact: self.first_engine_contact.clone(),
            completed,
            reached,
            final_distance,
            reasons,
        }
    }
}
