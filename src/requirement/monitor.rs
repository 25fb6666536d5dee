//! The sink that watches a run for its requirements: it hands every row on to the run's own
//! sink (if any) unchanged, and keeps the value of each signal the requirements read, one
//! `f64` per signal and sample (its memory is counted by `Limits::requirements`).

use super::robustness::{Signals, robustness};
use super::signals::Extractor;
use super::{CERTIFIED, RequirementResult, RequirementSet};
use crate::report::ReportError;
use crate::report::trace::{Layout, TraceRow, TraceSink};
use crate::world::World;

/// Records the requirements' signals as the episode records its rows.
pub struct Monitor<'s> {
    inner: Option<&'s mut dyn TraceSink>,
    set: RequirementSet,
    extractor: Extractor,
    times: Vec<f64>,
    values: Vec<Vec<f64>>,
    horizon: f64,
}

impl<'s> Monitor<'s> {
    /// Watches `set` on the bodies `worlds`, passing rows on to `inner`.
    pub fn new(
        set: RequirementSet,
        worlds: &[World],
        inner: Option<&'s mut dyn TraceSink>,
    ) -> Monitor<'s> {
        let extractor = Extractor::new(set.signals.clone(), worlds);
        Monitor {
            inner,
            values: vec![Vec::new(); extractor.len()],
            extractor,
            set,
            times: Vec::new(),
            horizon: worlds.first().map_or(0.0, |w| w.horizon.0),
        }
    }

    /// Each requirement's robustness at `t = 0`. A declared one whose window reaches past the
    /// last sample of a run that stopped early is capped at 0; [`CERTIFIED`]'s is `certified`,
    /// which the caller computes from the run's summary with [`super::certified::robustness`]
    /// (one definition with the falsifier's).
    pub fn results(&self, certified: f64) -> Vec<RequirementResult> {
        let signals = Signals {
            times: &self.times,
            values: &self.values,
            slack: 1e-9 * self.horizon.max(1.0),
        };
        let end = self.times.last().copied().unwrap_or(f64::NEG_INFINITY);
        self.set
            .requirements
            .iter()
            .map(|r| {
                if r.name == CERTIFIED {
                    return RequirementResult {
                        name: r.name.clone(),
                        robustness: certified,
                        satisfied: certified > 0.0,
                    };
                }
                let mut rho = robustness(&r.formula, &signals)
                    .first()
                    .copied()
                    .unwrap_or(f64::NAN);
                if r.formula.horizon() > end + signals.slack {
                    rho = if rho.is_nan() { rho } else { rho.min(0.0) };
                }
                RequirementResult {
                    name: r.name.clone(),
                    robustness: rho,
                    satisfied: rho > 0.0,
                }
            })
            .collect()
    }
}

impl TraceSink for Monitor<'_> {
    fn begin(&mut self, layout: Layout, rows: usize) -> Result<(), ReportError> {
        let reserve = rows.min(crate::report::trace::INITIAL_ROWS);
        self.times = Vec::with_capacity(reserve);
        for v in &mut self.values {
            *v = Vec::with_capacity(reserve);
        }
        match self.inner.as_deref_mut() {
            Some(s) => s.begin(layout, rows),
            None => Ok(()),
        }
    }

    fn record(&mut self, row: &TraceRow<'_>) -> Result<(), ReportError> {
        if let Some(s) = self.inner.as_deref_mut() {
            s.record(row)?;
        }
        self.times.push(row.t);
        self.extractor.extract(row, &mut self.values);
        Ok(())
    }
}
