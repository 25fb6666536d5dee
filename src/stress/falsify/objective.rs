//! What a search minimises: one scalar per evaluation, a requirement's robustness. Positive
//! means satisfied with that margin, `<= 0` means falsified. Two kinds: the world's implicit
//! requirement "never touch, reach by `t_f`", named `certified`, and a requirement the world
//! file declares (`[[requirement]]`), whose robustness is the STL monitor's
//! ([`crate::requirement`], on the judge's signals) as the run's summary carries it.
//!
//! `certified`'s robustness is the one definition of [`crate::requirement::certified`], the
//! number the run's summary reports too: `min(judge's proven clearance lower bound, reach
//! margin)`, cut at 0 unless the run is judged clear with no promise broken (a run that
//! could not run gives 0).
//! So a robustness above 0 is always backed by a certificate.

use crate::report::summary::Summary;
use crate::stress::StressError;

/// The implicit requirement's name on the command line.
pub const CERTIFIED: &str = "certified";

/// A requirement a search can minimise the robustness of.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Objective {
    /// "Never touch, reach by `t_f`", as the judge certifies it.
    Certified,
    /// A `[[requirement]]` of the world file, by name.
    Requirement(String),
}

impl Objective {
    /// The objective named `name` (`--requirement NAME`) among the world's `declared`
    /// requirements, or why not (naming the ones it has).
    pub fn named(
        name: &str,
        declared: &[crate::requirement::RequirementSpec],
    ) -> Result<Objective, StressError> {
        if name == CERTIFIED {
            return Ok(Objective::Certified);
        }
        if declared.iter().any(|r| r.name == name) {
            return Ok(Objective::Requirement(name.to_string()));
        }
        let mut known: Vec<String> = declared.iter().map(|r| format!("`{}`", r.name)).collect();
        known.push(format!(
            "`{CERTIFIED}` (the implicit one: never touch, reach by t_f)"
        ));
        Err(StressError::Usage(format!(
            "--requirement `{name}` is not a requirement of this world; the requirements \
             known are: {}",
            known.join(", ")
        )))
    }

    /// Its name.
    pub fn name(&self) -> &str {
        match self {
            Objective::Certified => CERTIFIED,
            Objective::Requirement(name) => name,
        }
    }

    /// The robustness of one run (`None`: the run could not run, robustness 0). A declared
    /// requirement the run did not evaluate, or a NaN, is 0 too: never "satisfied".
    pub fn robustness(&self, summary: Option<&Summary>) -> f64 {
        match self {
            Objective::Certified => summary.map_or(0.0, crate::requirement::certified::robustness),
            Objective::Requirement(name) => summary
                .and_then(|s| s.requirement(name))
                .map(|r| r.robustness)
                .filter(|r| !r.is_nan())
                .map_or(0.0, |r| if r > 0.0 { r } else { r.min(0.0) }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_requirement_is_refused_in_words() {
        let e = Objective::named("G(clear > 0)", &[])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`G(clear > 0)`") && e.contains("`certified`"),
            "{e}"
        );
        assert_eq!(
            Objective::named("certified", &[]).ok(),
            Some(Objective::Certified)
        );
        assert_eq!(Objective::Certified.robustness(None), 0.0);
    }
}
