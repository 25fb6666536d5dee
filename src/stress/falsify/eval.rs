//! The pieces of `vcz falsify`'s search: parallel evaluation, CEM's refit, and each
//! method's result.

use super::*;

/// What one evaluation needs, shared by both searches' workers.
pub(super) struct Evaluator<'a> {
    pub(super) subject: &'a Subject,
    pub(super) spec: &'a crate::world::stress::StressSpec,
    pub(super) params: &'a [crate::world::stress::Parameter],
    pub(super) opts: &'a Options,
    pub(super) file: &'a Mutex<std::fs::File>,
    pub(super) bar: &'a indicatif::ProgressBar,
    pub(super) stop: &'a AtomicBool,
    pub(super) base: &'a crate::sim::RunOptions,
}

impl Evaluator<'_> {
    /// Evaluates points `(k, units)` in parallel, logging each under `method`; in `k` order.
    pub(super) fn run(&self, method: &str, points: Vec<(u64, Vec<f64>)>) -> Vec<Eval> {
        let (spec, params, opts) = (self.spec, self.params, self.opts);
        let mut out: Vec<Eval> = points
            .into_par_iter()
            .filter_map(|(k, units)| {
                if self.stop.load(Ordering::SeqCst) {
                    return None;
                }
                let values = sample::values(spec, params, &units);
                let seeds = (sample::run_seed(opts.seed, k), k);
                let o = self
                    .subject
                    .run_point_into(params, values, seeds, None, self.base);
                let mut v = campaign::line_value(params, k, &o);
                v["method"] = method.into();
                if let Ok(mut f) = self.file.lock() {
                    let _guard = campaign::WRITING.lock().unwrap_or_else(|e| e.into_inner());
                    let _ = writeln!(f, "{v}");
                }
                self.bar.inc(1);
                let row = campaign::row(k, &o);
                Some(Eval {
                    k,
                    units,
                    row,
                    params: v["params"].take(),
                })
            })
            .collect();
        out.sort_by_key(|e| e.k);
        out
    }
}

/// CEM's refit: the mean and spread of the generation's `elite` worst, smoothed (0.7 new).
pub(super) fn refit(
    generation: &[(Vec<f64>, Row)],
    order: &dyn Fn(&Row, &Row) -> Cmp,
    elite: usize,
    mean: &mut [f64],
    sd: &mut [f64],
) {
    let mut sorted = generation.to_vec();
    sorted.sort_by(|a, b| order(&a.1, &b.1));
    let top = &sorted[..elite.min(sorted.len())];
    if !top.is_empty() {
        for i in 0..mean.len() {
            let m = top.iter().map(|e| e.0[i]).sum::<f64>() / top.len() as f64;
            let v = top.iter().map(|e| (e.0[i] - m).powi(2)).sum::<f64>() / top.len() as f64;
            mean[i] = 0.7 * m + 0.3 * mean[i];
            sd[i] = (0.7 * v.sqrt() + 0.3 * sd[i]).max(0.01);
        }
    }
}

/// One method's result: its worst evaluation and each time the worst so far got worse.
pub(super) fn method_result(
    method: &str,
    evals: &[&Eval],
    order: &dyn Fn(&Row, &Row) -> Cmp,
    worst_command: &dyn Fn(&Eval) -> String,
) -> MethodResult {
    let mut progress: Vec<(u64, u8, Option<f64>)> = Vec::new();
    let mut best: Option<&Eval> = None;
    for e in evals {
        if best.is_none_or(|b| order(&e.row, &b.row) == Cmp::Less) {
            best = Some(e);
            progress.push((e.k, e.row.severity(), e.row.clearance));
        }
    }
    MethodResult {
        method: method.into(),
        evaluations: evals.len() as u64,
        failures: evals.iter().filter(|e| !e.row.success()).count() as u64,
        worst: best.map(|e| Found {
            eval: e.k,
            seed: e.row.seed,
            verdict: e.row.verdict_name().into(),
            severity: e.row.severity(),
            min_clearance: e.row.clearance,
            max_xi1: e.row.xi1,
            max_xi2: e.row.xi2,
            inadmissible: e.row.inadmissible,
            params: e.params.clone(),
            command: worst_command(e),
        }),
        progress,
    }
}

/// `cem`, `random` or `tie`: whose worst case is worse.
pub(super) fn which_worse(
    cem: &MethodResult,
    random: &MethodResult,
    cem_all: &[&Eval],
    random_all: &[&Eval],
    order: &dyn Fn(&Row, &Row) -> Cmp,
) -> &'static str {
    match (&cem.worst, &random.worst) {
        (Some(_), None) => "cem",
        (None, Some(_)) => "random",
        (None, None) => "tie",
        (Some(cw), Some(rw)) => {
            let c = cem_all.iter().find(|e| e.k == cw.eval);
            let r = random_all.iter().find(|e| e.k == rw.eval);
            match (c, r) {
                (Some(c), Some(r)) => match order(&c.row, &r.row) {
                    Cmp::Less => "cem",
                    Cmp::Greater if c.k != r.k => "random",
                    _ => "tie",
                },
                _ => "tie",
            }
        }
    }
}
