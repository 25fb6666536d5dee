//! CMA-ES on the unit cube, after N. Hansen, "The CMA Evolution Strategy: A Tutorial"
//! (arXiv:1604.00772, 2016), with its default parameters (Table 1) and the `h_sigma` stall of
//! the evolution path. Written here because the `cmaes` crate (0.2.2) pulls a second
//! nalgebra (0.33), rand 0.8 and statrs, and has no box bounds.
//!
//! Bounds ([`Bounds`]): a sample is mirrored into `[0, 1]^n` (reflected at each face) or
//! clamped onto it (projected to the nearest point of the cube, so a face or a corner is
//! reachable exactly), and that point is the one evaluated and the one the update learns
//! from, so the mean and the covariance only ever see points of the cube. Deterministic: one ChaCha8 stream gives every
//! generation's normals in order, and ties in fitness keep sample order.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// Reflects `x` into `[0, 1]`.
pub fn mirror(x: f64) -> f64 {
    let r = x.rem_euclid(2.0);
    if r > 1.0 { 2.0 - r } else { r }
}

/// How a sample outside the cube is brought into it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Bounds {
    /// Reflected at each face ([`mirror`]).
    Mirror,
    /// Projected onto the cube (`clamp(x, 0, 1)`): a falsifying input at a range's end (a
    /// top pace, a full gust) is reached exactly rather than approached.
    Clamp,
}

impl Bounds {
    /// `x` brought into `[0, 1]`.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Bounds::Mirror => mirror(x),
            Bounds::Clamp => x.clamp(0.0, 1.0),
        }
    }
}

/// One CMA-ES run's state.
#[derive(Clone, Debug)]
pub struct Cmaes {
    bounds: Bounds,
    n: usize,
    lambda: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    cov: DMatrix<f64>,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    /// `C = B diag(d^2) B^T`.
    b: DMatrix<f64>,
    d: DVector<f64>,
    generation: u32,
}

impl Cmaes {
    /// A run in `n >= 1` dimensions from `mean` with step `sigma`; `lambda` samples a
    /// generation (default `4 + floor(3 ln n)`).
    pub fn new(mean: Vec<f64>, sigma: f64, lambda: Option<usize>) -> Cmaes {
        let n = mean.len().max(1);
        let lambda = lambda
            .unwrap_or(4 + (3.0 * (n as f64).ln()).floor() as usize)
            .max(2);
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let total: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / total).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let nf = n as f64;
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let mut m = mean;
        m.resize(n, 0.5);
        Cmaes {
            bounds: Bounds::Mirror,
            n,
            lambda,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
            mean: DVector::from_vec(m),
            sigma,
            cov: DMatrix::identity(n, n),
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            generation: 0,
        }
    }

    /// The same run with samples brought into the cube by `bounds` (default mirrored).
    pub fn with_bounds(mut self, bounds: Bounds) -> Cmaes {
        self.bounds = bounds;
        self
    }

    /// Samples a generation.
    pub fn lambda(&self) -> usize {
        self.lambda
    }

    /// The current step size.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The current mean.
    pub fn mean(&self) -> &[f64] {
        self.mean.as_slice()
    }

    /// `count` samples `m + sigma B D z`, each brought into the cube.
    pub fn ask(&self, rng: &mut impl Rng, count: usize) -> Vec<Vec<f64>> {
        (0..count)
            .map(|_| {
                let z = DVector::from_fn(self.n, |_, _| StandardNormal.sample(rng));
                let y = &self.b * self.d.component_mul(&z);
                (0..self.n)
                    .map(|i| self.bounds.apply(self.mean[i] + self.sigma * y[i]))
                    .collect()
            })
            .collect()
    }

    /// Learns from a generation of `(point, fitness)` (smaller is better).
    pub fn tell(&mut self, mut generation: Vec<(Vec<f64>, f64)>) {
        if generation.is_empty() {
            return;
        }
        generation.sort_by(|a, b| a.1.total_cmp(&b.1));
        let n = self.n;
        let old = self.mean.clone();
        let mu = self.weights.len().min(generation.len());
        let w: Vec<f64> = {
            let s: f64 = self.weights[..mu].iter().sum();
            self.weights[..mu].iter().map(|x| x / s).collect()
        };
        let ys: Vec<DVector<f64>> = generation[..mu]
            .iter()
            .map(|(x, _)| (DVector::from_column_slice(x) - &old) / self.sigma)
            .collect();
        let mut y_w = DVector::zeros(n);
        for (wi, y) in w.iter().zip(&ys) {
            y_w += y * *wi;
        }
        self.mean = &old + &y_w * self.sigma;
        // C^(-1/2) y_w = B D^-1 B^T y_w.
        let inv_d = self.d.map(|v| 1.0 / v);
        let c_inv_half_y = &self.b * inv_d.component_mul(&(self.b.transpose() * &y_w));
        let cs = self.c_sigma;
        self.p_sigma =
            &self.p_sigma * (1.0 - cs) + c_inv_half_y * (cs * (2.0 - cs) * self.mu_eff).sqrt();
        self.generation += 1;
        let ps_norm = self.p_sigma.norm();
        let decay = (1.0 - (1.0 - cs).powi(2 * self.generation as i32)).sqrt();
        let h_sigma = ps_norm / decay < (1.4 + 2.0 / (n as f64 + 1.0)) * self.chi_n;
        let cc = self.c_c;
        let h = if h_sigma { 1.0 } else { 0.0 };
        self.p_c = &self.p_c * (1.0 - cc) + &y_w * (h * (cc * (2.0 - cc) * self.mu_eff).sqrt());
        let mut rank_mu = DMatrix::zeros(n, n);
        for (wi, y) in w.iter().zip(&ys) {
            rank_mu += y * y.transpose() * *wi;
        }
        let rank_one = &self.p_c * self.p_c.transpose();
        let stall = (1.0 - h) * cc * (2.0 - cc);
        self.cov = &self.cov * (1.0 - self.c_1 - self.c_mu)
            + (rank_one + &self.cov * stall) * self.c_1
            + rank_mu * self.c_mu;
        self.sigma *= ((cs / self.d_sigma) * (ps_norm / self.chi_n - 1.0)).exp();
        // The cube has side 1: a step larger than it only mirrors back and forth.
        self.sigma = self.sigma.min(1.0);
        self.decompose();
    }

    /// `C = B diag(d^2) B^T`, symmetrised first; eigenvalues kept positive.
    fn decompose(&mut self) {
        let sym = (&self.cov + self.cov.transpose()) * 0.5;
        let eig = SymmetricEigen::new(sym);
        self.b = eig.eigenvectors;
        self.d = eig.eigenvalues.map(|v| v.max(1e-20).sqrt());
        self.cov = &self.b * DMatrix::from_diagonal(&self.d.map(|v| v * v)) * self.b.transpose();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// An ill-conditioned quadratic with its minimum inside the cube.
    fn ellipsoid(x: &[f64]) -> f64 {
        let n = x.len();
        x.iter()
            .enumerate()
            .map(|(i, v)| 10f64.powf(3.0 * i as f64 / (n - 1) as f64) * (v - 0.3).powi(2))
            .sum()
    }

    fn minimise(f: fn(&[f64]) -> f64, n: usize, evals: usize, seed: u64) -> f64 {
        run(&mut Cmaes::new(vec![0.5; n], 0.3, None), f, evals, seed)
    }

    /// The best value `es` finds of `f` in whole generations of at least `evals` evaluations.
    fn run(es: &mut Cmaes, f: impl Fn(&[f64]) -> f64, evals: usize, seed: u64) -> f64 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut best = f64::INFINITY;
        let mut used = 0;
        while used < evals {
            let xs = es.ask(&mut rng, es.lambda());
            used += xs.len();
            let batch: Vec<(Vec<f64>, f64)> = xs
                .into_iter()
                .map(|x| {
                    let v = f(&x);
                    (x, v)
                })
                .collect();
            best = batch.iter().map(|g| g.1).fold(best, f64::min);
            es.tell(batch);
        }
        best
    }

    #[test]
    fn cmaes_minimises_an_ill_conditioned_quadratic() {
        for seed in 0..3 {
            let best = minimise(ellipsoid, 6, 3000, seed);
            assert!(best < 1e-10, "seed {seed}: {best}");
        }
    }

    #[test]
    fn cmaes_finds_a_minimum_on_the_cube_face() {
        // Minimum at x = 0 (outside the cube past it): mirroring must still get close.
        let f = |x: &[f64]| x.iter().map(|v| (v + 0.5).powi(2)).sum::<f64>();
        let best = minimise(f, 4, 1500, 7);
        assert!(best < 4.0 * 0.25 + 1e-6, "{best}");
    }

    #[test]
    fn clamped_cmaes_reaches_a_corner_exactly() {
        // Minimum past the corner (1, 1, ...): clamped samples sit on it; mirrored ones only
        // approach it.
        let f = |x: &[f64]| x.iter().map(|v| (v - 1.5).powi(2)).sum::<f64>();
        let corner = 4.0 * 0.25;
        let mut es = Cmaes::new(vec![0.5; 4], 0.3, None).with_bounds(Bounds::Clamp);
        let evals = 100 * es.lambda();
        let best = run(&mut es, f, evals, 3);
        assert_eq!(best, corner, "clamped: the corner itself");
        assert!(
            minimise(f, 4, 800, 3) > corner,
            "mirrored: never the corner"
        );
        assert_eq!(Bounds::Clamp.apply(-0.25), 0.0);
        assert_eq!(Bounds::Clamp.apply(1.25), 1.0);
    }

    #[test]
    fn mirror_reflects_into_the_cube() {
        for (x, want) in [
            (0.25, 0.25),
            (-0.25, 0.25),
            (1.25, 0.75),
            (2.25, 0.25),
            (-1.5, 0.5),
        ] {
            assert!((mirror(x) - want).abs() < 1e-15, "{x}");
        }
    }
}
