//! Closing a run of the body–body judge: the verdict and its reasons in words.

use super::{PairCertificate, PairContact, PairJudge};
use crate::certify::verdict::{band_reason, witness_words};
use crate::certify::{PROOF_BOUND, Verdict};

/// How a true touch between two bodies was seen, in words.
fn touch_reason(c: &PairContact) -> String {
    let how = witness_words(c.witness, c.witness_time, c.time);
    format!(
        "bodies #{} and #{} touched at t = {:.4} {how} (depth {:.3e})",
        c.pair.0, c.pair.1, c.time, c.depth
    )
}

pub(super) fn certificate(j: &PairJudge) -> PairCertificate {
    let n = j.members.len();
    let mut reasons = Vec::new();
    if let Some(c) = &j.first_violation {
        reasons.push(touch_reason(c));
    }
    if let Some(c) = &j.first_engine_contact {
        reasons.push(format!(
            "the engine reported bodies #{} and #{} touching at t = {:.4} while their true \
             shapes were {:.3e} apart ({} pair-sample(s) with engine contacts): no touch, but \
             the engine's motion there is not the free motion",
            c.pair.0, c.pair.1, c.time, c.gap, j.engine_contacts
        ));
    }
    if j.unproven > 0 {
        reasons.push(format!(
            "{} pair-step(s) between clear samples could not be proven clear, even bisected \
             (swept bound {:.3e} at t = {:.4})",
            j.unproven, j.swept_min.value, j.swept_min.time
        ));
    }
    if j.band_samples + j.band_steps > 0 {
        reasons.push(band_reason(j.band_samples, j.band_steps));
    }
    if n >= 2 && !j.judged {
        reasons.push("no sample was judged".to_string());
    }
    let verdict = if j.first_violation.is_some() {
        Verdict::Violated
    } else if !reasons.is_empty() {
        Verdict::Inconclusive
    } else {
        Verdict::Certified
    };
    PairCertificate {
        verdict,
        bodies: n,
        min_clearance: j.clearance.value,
        min_clearance_time: j.clearance.time,
        min_clearance_pair: j.clearance.pair,
        min_swept_bound: j.swept_min.value,
        min_swept_time: j.swept_min.time,
        min_swept_pair: j.swept_min.pair,
        prune_margin: j.margin,
        unproven_steps: j.unproven,
        bound: PROOF_BOUND.into(),
        min_proven_clearance: j.proven_clearance.value,
        min_proven_swept_bound: j.proven_swept.value,
        rounding_band_samples: j.band_samples,
        rounding_band_steps: j.band_steps,
        toi_checks: j.toi_checks,
        engine_contacts: j.engine_contacts,
        narrow_pairs: j.narrow_pairs,
        pair_samples: j.pair_samples,
        first_violation: j.first_violation.clone(),
        first_engine_contact: j.first_engine_contact.clone(),
        reasons,
    }
}
