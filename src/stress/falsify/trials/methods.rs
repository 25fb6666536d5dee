//! The three searches of a trial over the unit cube, and what they share: parallel
//! evaluation of a generation, and the log that stops at the first falsification.

use super::super::cmaes::Cmaes;
use super::{CMAES_RESTART, CmaesPlan, Objective};
use crate::stress::sample;
use crate::stress::subject::Subject;
use crate::world::stress::Parameter;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// One evaluated point.
pub(super) struct Point {
    pub(super) k: u64,
    pub(super) units: Vec<f64>,
    pub(super) rho: f64,
}

/// What every evaluation of every trial shares.
pub(super) struct Bench<'a> {
    pub(super) subject: &'a Subject,
    pub(super) params: &'a [Parameter],
    pub(super) spec: &'a crate::world::stress::StressSpec,
    pub(super) objective: &'a Objective,
    pub(super) base: &'a crate::sim::RunOptions,
    pub(super) stop: &'a AtomicBool,
}

impl Bench<'_> {
    /// Evaluates `(k, units)` points of campaign seed `seed` in parallel, in `k` order.
    pub(super) fn eval(&self, seed: u64, points: Vec<(u64, Vec<f64>)>) -> Vec<Point> {
        points
            .into_par_iter()
            .map(|(k, units)| {
                let values = sample::values(self.spec, self.params, &units);
                let seeds = (sample::run_seed(seed, k), k);
                let o = self
                    .subject
                    .run_point_into(self.params, values, seeds, None, self.base);
                let rho = self
                    .objective
                    .robustness(o.result.as_ref().ok().map(|r| &r.summary));
                Point { k, units, rho }
            })
            .collect()
    }
}

/// A trial's evaluations so far, stopping at the first falsification.
pub(super) struct Log {
    pub(super) points: Vec<Point>,
    pub(super) budget: u64,
}

impl Log {
    pub(super) fn falsified(&self) -> bool {
        self.points.iter().any(|p| p.rho <= 0.0)
    }
    fn done(&self, stop: &AtomicBool) -> bool {
        self.falsified() || self.points.len() as u64 >= self.budget || stop.load(Ordering::SeqCst)
    }
    fn next(&self) -> u64 {
        self.points.len() as u64
    }
    /// How many of `want` points fit the budget.
    fn room(&self, want: u64) -> u64 {
        want.min(self.budget - self.next())
    }
}

/// Random search: episodes `0..budget` of seed `seed`, in chunks (so a trial stops soon
/// after its first falsification; the chunking never changes which point is first).
pub(super) fn random(bench: &Bench, log: &mut Log, seed: u64) {
    while !log.done(bench.stop) {
        let n = log.room(8);
        let k0 = log.next();
        let points = (k0..k0 + n)
            .map(|k| (k, sample::draw(bench.params, seed, k).1))
            .collect();
        log.points.extend(bench.eval(seed, points));
    }
}

/// CEM on robustness: generation 0 is random search's first `pop` episodes, each later one
/// drawn from the normal refitted (0.7 new) to the previous one's `elite` smallest.
pub(super) fn cem(bench: &Bench, log: &mut Log, seed: u64, pop: usize) {
    let d = bench.params.len();
    let elite = pop.div_ceil(5).max(2).min(pop);
    let (mut mean, mut sd) = (vec![0.5; d], vec![0.3; d]);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6365_6d5f_7365_6564);
    let mut first = true;
    while !log.done(bench.stop) {
        let n = log.room(pop as u64);
        let k0 = log.next();
        let points = (k0..k0 + n)
            .map(|k| {
                let u = if first {
                    sample::draw(bench.params, seed, k).1
                } else {
                    (0..d)
                        .map(|i| {
                            let z: f64 = StandardNormal.sample(&mut rng);
                            (mean[i] + sd[i] * z).clamp(0.0, 1.0)
                        })
                        .collect()
                };
                (k, u)
            })
            .collect();
        first = false;
        let start = log.points.len();
        log.points.extend(bench.eval(seed, points));
        let mut batch: Vec<&Point> = log.points[start..].iter().collect();
        batch.sort_by(|a, b| a.rho.total_cmp(&b.rho).then(a.k.cmp(&b.k)));
        let top = &batch[..elite.min(batch.len())];
        for i in 0..d {
            let m = top.iter().map(|p| p.units[i]).sum::<f64>() / top.len() as f64;
            let v = top.iter().map(|p| (p.units[i] - m).powi(2)).sum::<f64>() / top.len() as f64;
            mean[i] = 0.7 * m + 0.3 * mean[i];
            sd[i] = (0.7 * v.sqrt() + 0.3 * sd[i]).max(0.01);
        }
    }
}

/// CMA-ES ([`CmaesPlan`]): first `plan.design` points of a Latin hypercube (its own stream),
/// then CMA-ES from the best of them (the cube's centre without a design), restarted from a
/// uniform random mean once its step has shrunk below [`CMAES_RESTART`] (a converged search
/// that has not falsified spends the rest of its budget elsewhere).
pub(super) fn cmaes(bench: &Bench, log: &mut Log, seed: u64, plan: &CmaesPlan) {
    let d = bench.params.len();
    let mut start = vec![0.5; d];
    if plan.design > 0 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6c68_735f_7365_6564);
        let n = log.room(plan.design as u64) as usize;
        let points = (0..).zip(latin_hypercube(&mut rng, n, d)).collect();
        log.points.extend(bench.eval(seed, points));
        let best = log
            .points
            .iter()
            .min_by(|a, b| a.rho.total_cmp(&b.rho).then(a.k.cmp(&b.k)));
        if let Some(p) = best {
            start = p.units.clone();
        }
    }
    let fresh = |mean, lambda| Cmaes::new(mean, plan.sigma, lambda).with_bounds(plan.bounds);
    let mut es = fresh(start, plan.lambda);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x636d_6165_735f_7365);
    while !log.done(bench.stop) {
        if es.sigma() < CMAES_RESTART {
            let mean = (0..d).map(|_| rand::Rng::random::<f64>(&mut rng)).collect();
            es = fresh(mean, plan.lambda);
        }
        let n = log.room(es.lambda() as u64);
        let k0 = log.next();
        let points: Vec<(u64, Vec<f64>)> = (k0..).zip(es.ask(&mut rng, n as usize)).collect();
        let start = log.points.len();
        log.points.extend(bench.eval(seed, points));
        es.tell(
            log.points[start..]
                .iter()
                .map(|p| (p.units.clone(), p.rho))
                .collect(),
        );
    }
}

/// `n` points of a Latin hypercube in `[0, 1]^d`: along each axis one point in each of the
/// `n` equal strata (at a uniform place within it), the strata paired at random.
pub(super) fn latin_hypercube(rng: &mut ChaCha8Rng, n: usize, d: usize) -> Vec<Vec<f64>> {
    use rand::Rng;
    use rand::seq::SliceRandom;
    let mut points = vec![vec![0.0; d]; n];
    let mut strata: Vec<usize> = (0..n).collect();
    for i in 0..d {
        strata.shuffle(rng);
        for (p, &s) in points.iter_mut().zip(&strata) {
            p[i] = (s as f64 + rng.random::<f64>()) / n as f64;
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_latin_hypercube_has_one_point_in_each_stratum_of_each_axis() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let points = latin_hypercube(&mut rng, 7, 3);
        assert_eq!(points.len(), 7);
        for i in 0..3 {
            let mut strata: Vec<usize> = points.iter().map(|p| (p[i] * 7.0) as usize).collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..7).collect::<Vec<_>>(), "axis {i}");
        }
        let again = latin_hypercube(&mut ChaCha8Rng::seed_from_u64(5), 7, 3);
        assert_eq!(points, again, "deterministic per stream");
    }
}
