//! How `vcz tune` ranks candidates: the certified fraction first, then the margins the
//! certified episodes kept, so candidates that all certify every episode are told apart by
//! how close they came to failing rather than by which was drawn first.

use super::super::stats::Rate;
use std::cmp::Ordering;

/// One episode's outcome as the ranking reads it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Outcome {
    /// Certified with the guarantee intact.
    pub ok: bool,
    /// `max(xi1, xi2)` over the run.
    pub xi: f64,
    /// The judge's smallest true clearance.
    pub clearance: f64,
}

/// A candidate's score on the tuning episodes.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Score {
    /// Admissible episodes certified with the guarantee intact.
    pub rate: Rate,
    /// The smallest `1 - max(xi1, xi2)` over the certified episodes: how far the worst
    /// barrier stayed from its funnel's edge (`None` when no episode certified).
    pub xi_margin: Option<f64>,
    /// The smallest true clearance over the certified episodes, m (`None` likewise).
    pub clearance: Option<f64>,
}

impl Score {
    /// The score of `outcomes` (one per admissible episode).
    pub(super) fn of(outcomes: &[Outcome]) -> Score {
        let ok: Vec<&Outcome> = outcomes.iter().filter(|o| o.ok).collect();
        let min = |f: &dyn Fn(&Outcome) -> f64| {
            ok.iter()
                .map(|o| f(o))
                .filter(|v| !v.is_nan())
                .reduce(f64::min)
        };
        Score {
            rate: Rate::new(ok.len() as u64, outcomes.len() as u64),
            xi_margin: min(&|o| 1.0 - o.xi),
            clearance: min(&|o| o.clearance),
        }
    }

    /// Whether both certified the same fraction, exactly (`a/b = c/d` as `a d = c b`; no
    /// admissible episode counts as 0).
    pub fn same_fraction(&self, other: &Score) -> bool {
        self.fraction_cmp(other) == Ordering::Equal
    }

    fn fraction_cmp(&self, other: &Score) -> Ordering {
        let (a, b) = (self.rate.count as u128, self.rate.of.max(1) as u128);
        let (c, d) = (other.rate.count as u128, other.rate.of.max(1) as u128);
        (a * d).cmp(&(c * b))
    }

    /// The ranking, best last: the certified fraction; at an equal fraction the larger
    /// `xi_margin` (the gains set the funnels, so this is the margin they buy); then the
    /// larger `clearance`; a missing margin ranks below any. `Equal` only when all three are
    /// equal: the search then keeps the earlier candidate (the original first).
    pub fn rank(&self, other: &Score) -> Ordering {
        let opt = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(x), Some(y)) => x.total_cmp(&y),
            (a, b) => a.is_some().cmp(&b.is_some()),
        };
        self.fraction_cmp(other)
            .then_with(|| opt(self.xi_margin, other.xi_margin))
            .then_with(|| opt(self.clearance, other.clearance))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o(ok: bool, xi: f64, clearance: f64) -> Outcome {
        Outcome { ok, xi, clearance }
    }

    #[test]
    fn a_higher_fraction_wins_before_any_margin() {
        let a = Score::of(&[o(true, 0.9, 0.01), o(true, 0.9, 0.01)]);
        let b = Score::of(&[o(true, 0.1, 1.0), o(false, 0.1, 1.0)]);
        assert_eq!(a.rank(&b), Ordering::Greater);
        assert!(!a.same_fraction(&b));
    }

    #[test]
    fn at_an_equal_fraction_the_larger_margin_wins() {
        let tight = Score::of(&[o(true, 0.8, 0.5), o(false, 0.1, 1.0)]);
        let wide = Score::of(&[o(true, 0.3, 0.2), o(false, 0.9, 0.0)]);
        assert!(tight.same_fraction(&wide));
        assert_eq!(wide.rank(&tight), Ordering::Greater);
        // Equal xi margins: the clearance decides; all equal: a tie.
        let near = Score::of(&[o(true, 0.3, 0.1)]);
        let far = Score::of(&[o(true, 0.3, 0.4)]);
        assert_eq!(far.rank(&near), Ordering::Greater);
        assert_eq!(far.rank(&far.clone()), Ordering::Equal);
        // 1 of 2 and 2 of 4 are the same fraction.
        let half = Score::of(&[
            o(true, 0.3, 0.4),
            o(true, 0.3, 0.4),
            o(false, 0., 0.),
            o(false, 0., 0.),
        ]);
        assert!(half.same_fraction(&tight));
    }

    #[test]
    fn no_certified_episode_has_no_margin_and_ranks_last() {
        let none = Score::of(&[o(false, 0.1, 1.0)]);
        assert_eq!(none.xi_margin, None);
        let empty = Score::of(&[]);
        assert!(empty.same_fraction(&none));
        assert_eq!(
            Score::of(&[o(true, 0.99, 0.0)]).rank(&none),
            Ordering::Greater
        );
    }
}
