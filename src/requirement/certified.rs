//! The robustness of the implicit requirement [`super::CERTIFIED`], "never touch, reach by
//! `t_f`": ONE definition, which the run's summary reports (the monitor's result) and the
//! falsifier minimises (`vcz falsify --requirement certified`), so a counterexample's
//! robustness is the same number wherever it is printed.
//!
//! It is the robustness of [`super::certified_formula`] on the judge's own bounds, read off
//! the certificate rather than the trace: `min(clearance, r_R - |x(t_f) - b_R|)`, the
//! clearance being the smallest of the judge's rounding-safe bounds at samples and over
//! steps, its swept bound over every step, and for a fleet the pair judge's (which the
//! trace's `clearance` signal does not see). It is cut at 0 unless the run is judged clear
//! with no promise broken (`Summary::judged_clear`: a touch, an inconclusive step, lost
//! confinement, reach slack, saturation, a QP fallback, any void guarantee, a plant error
//! all give `<= 0`), and is above 0 whenever it is. For the VCZ-CBF that is exactly
//! `Summary::certified()`; a baseline that promises nothing (guarantee `none`) is held to
//! the geometry, as the suite's card holds it.

use crate::report::summary::Summary;

/// `min(clearance, reach margin)`, at most 0 unless judged clear, above 0 if it is; never
/// NaN.
pub fn robustness(s: &Summary) -> f64 {
    let c = &s.certificate;
    let finite = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
    // The rounding-safe bounds where the summary has them (one body), and the judge's swept
    // bound over every step (a fleet's whole-run certificate has only that one).
    let mut clearance = finite(c.min_proven_clearance)
        .min(finite(c.min_proven_swept_bound))
        .min(finite(c.min_swept_bound));
    if let Some(p) = &s.pairs {
        clearance = clearance.min(finite(p.min_swept_bound));
    }
    let margin = finite(s.target_radius - s.final_distance);
    let mut rho = clearance.min(margin);
    if !s.reached {
        rho = rho.min(0.0);
    }
    if rho.is_nan() {
        return 0.0;
    }
    if !s.judged_clear() {
        return rho.min(0.0);
    }
    // Judged clear means satisfied: a margin that rounds to 0 still counts as held.
    rho.max(f64::MIN_POSITIVE)
}
