//! The exact path of the CBF-QP (paper eq. 9): enumeration of active sets on `x = (u1, u2, s)`.
//!
//! The cost `1/2 x^T Q x + c^T x` with `Q = diag(H, p)` SPD is strictly convex, so the optimum
//! is unique, and (three variables, Caratheodory) it meets the KKT conditions with multipliers
//! on a linearly independent active set `A` of at most three rows. With every row written
//! `g . x + g0 >= 0` (unit `|g|`, as clarabel sees them), `x0 = -Q^-1 c = (u_nom, 0)` and
//! `r = G x0 + g0` (each row's value at `x0`), stationarity `Q x + c = G_A^T lambda` and
//! activity `G_A x + g0_A = 0` give
//!
//! ```text
//! (G_A Q^-1 G_A^T) lambda = -r_A,        x = x0 + Q^-1 G_A^T lambda.
//! ```
//!
//! A candidate with `lambda >= 0` whose other rows hold is that optimum. Sets are tried by size
//! (1, 2, then 3 rows), and a set none of whose rows is violated at `x0` is skipped: for it
//! `lambda^T S lambda = -lambda^T r_A <= 0` forces `lambda = 0`, i.e. `x = x0`, which the caller
//! has already found infeasible. Nothing allocates: rows live in fixed arrays of [`MAX_ROWS`].

use nalgebra::{Matrix2, Matrix3, Vector3};

/// The most rows (avoid, reach, slack and box rows together) the exact path takes on; past it
/// the enumeration's `O(m^4)` worst case loses to the interior-point method.
pub const MAX_ROWS: usize = 16;

/// Acceptance tolerance, relative to each row's scale.
///
/// A row value `g . x + g0` (unit `g`, `x = x0 + sum lambda_a v_a`) computed in floating point
/// carries a rounding error of a few `u (|g0| + |x| + |x0|)`, `u = 1.1e-16`, plus `u` per term
/// of the sum, `u sum |lambda_a| |v_a|` (a sustained slack at `p = 1e4` makes that 1e6 times
/// `|x|`; one step of refinement applied to `x` in place removes most of it along the active
/// rows). Accepting a violation up to `1e-11 (|g0| + |x| + |x0|) + 8 u sum |lambda_a| |v_a|`
/// absorbs the rounding; the referee (`tests/qp_referee.rs`) checks independently that every answer
/// meets its rows to 1e-9 relative to `|offset| + |u| + |u_nom|`. Active rows must vanish to the same tolerance, and a multiplier
/// may be negative by `1e-11 sum |lambda|`: the accepted `x` is then the exact optimum of a
/// problem whose offsets and cost gradient moved by that much, whatever the set's conditioning.
const ACCEPT: f64 = 1e-11;

/// The most a row may be violated, whatever the rounding allowance above: `CAP (|g0| + |u| +
/// |u_nom| + |g_s s|)`, ten times inside the referee's 1e-9. A set whose multipliers make the
/// allowance larger (two nearly antiparallel rows pinching a thin strip, multipliers near 1e7
/// that cancel) can leave its answer outside a row by more; such an answer is refused and the
/// problem left to clarabel (the million-problem referee found one missing its row by 3.2e-8).
/// The cap bounds violations only: an active row's residue and the multipliers keep the
/// allowance.
const CAP: f64 = 1e-10;

/// Row `g . x + g0`'s tolerances: [`ACCEPT`] on the rounding scale `xn` (for the KKT test),
/// and that at most [`CAP`] on the row's own sizes (`base = |u| + |u_nom|`, the slack's term)
/// for a violation.
fn tolerance(g: &Vector3<f64>, g0: f64, x: &Vector3<f64>, (xn, base): (f64, f64)) -> (f64, f64) {
    let kkt = ACCEPT * (g0.abs() + xn);
    (kkt, kkt.min(CAP * (g0.abs() + base + (g.z * x.z).abs())))
}

/// A set whose normalised Gram determinant (`det S / prod S_aa`, 1 for orthogonal rows in the
/// `Q^-1` metric, 0 for dependent ones) is below this is degenerate and skipped: its solve
/// would amplify rounding by about the inverse. A smaller independent set carries the same
/// optimum when the rows are duplicates; when none does, the caller hands the problem on.
const SINGULAR: f64 = 1e-12;

/// Why the exact path did not answer (the caller then asks clarabel).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Undecided {
    /// More than [`MAX_ROWS`] rows.
    TooManyRows,
    /// No candidate passed: the problem is infeasible, or its optimum sits only on degenerate
    /// (near-parallel or dependent) sets.
    NoCandidate,
}

/// Scratch for the enumeration, sized once.
#[derive(Clone, Debug)]
pub struct ExactQp {
    q_inv: Matrix3<f64>,
    m: usize,
    g: [Vector3<f64>; MAX_ROWS],
    g0: [f64; MAX_ROWS],
    v: [Vector3<f64>; MAX_ROWS],
    r: [f64; MAX_ROWS],
    gram: [[f64; MAX_ROWS]; MAX_ROWS],
    x0: Vector3<f64>,
    multipliers: f64,
    scale: (f64, f64),
    active: [usize; 3],
    n_active: usize,
}

impl ExactQp {
    /// For the cost `diag(H, p)`; `None` unless it is positive definite.
    pub fn new(cost: Matrix2<f64>, slack_penalty: f64) -> Option<ExactQp> {
        let h_inv = cost.try_inverse()?;
        let pd = cost[(0, 0)] > 0.0 && cost.determinant() > 0.0 && slack_penalty > 0.0;
        if !pd || !h_inv.iter().all(|v| v.is_finite()) {
            return None;
        }
        let mut q_inv = Matrix3::zeros();
        q_inv.fixed_view_mut::<2, 2>(0, 0).copy_from(&h_inv);
        q_inv[(2, 2)] = 1.0 / slack_penalty;
        Some(ExactQp {
            q_inv,
            m: 0,
            g: [Vector3::zeros(); MAX_ROWS],
            g0: [0.0; MAX_ROWS],
            v: [Vector3::zeros(); MAX_ROWS],
            r: [0.0; MAX_ROWS],
            gram: [[0.0; MAX_ROWS]; MAX_ROWS],
            x0: Vector3::zeros(),
            multipliers: 0.0,
            scale: (0.0, 0.0),
            active: [0; 3],
            n_active: 0,
        })
    }

    /// Sum of the KKT multipliers of the last answer (unit rows).
    pub fn multiplier_sum(&self) -> f64 {
        self.multipliers
    }

    /// The rows (indices into the last call's rows) the last answer's KKT set made active.
    pub fn active(&self) -> &[usize] {
        &self.active[..self.n_active]
    }

    /// Whether the row `g . x + g0 >= 0` (unit `g`) holds at the last answer `x` to the same
    /// tolerance [`ExactQp::solve`] held its own rows to (`ACCEPT`, `CAP`): a dropped row
    /// checked with it is as met as a row the enumeration saw.
    pub fn meets(&self, g: Vector3<f64>, g0: f64, x: &Vector3<f64>) -> bool {
        g.dot(x) + g0 >= -tolerance(&g, g0, x, self.scale).1
    }

    /// The optimum of `min 1/2 (x - x0)^T Q (x - x0)` over the `rows` rows held column-major
    /// in clarabel's form `a x <= b` (row `i` is `-a_i . x + b_i >= 0`).
    pub fn solve(
        &mut self,
        a: &[f64],
        b: &[f64],
        rows: usize,
        x0: Vector3<f64>,
    ) -> Result<Vector3<f64>, Undecided> {
        if rows > MAX_ROWS {
            return Err(Undecided::TooManyRows);
        }
        self.load(a, b, rows, x0);
        self.enumerate().ok_or(Undecided::NoCandidate)
    }

    /// Step 1: rows, `v_i = Q^-1 g_i`, values at `x0` and the Gram matrix `g_i . Q^-1 g_j`.
    fn load(&mut self, a: &[f64], b: &[f64], rows: usize, x0: Vector3<f64>) {
        self.m = rows;
        self.x0 = x0;
        for i in 0..rows {
            let g = -Vector3::new(a[i], a[rows + i], a[2 * rows + i]);
            self.g[i] = g;
            self.g0[i] = b[i];
            self.v[i] = self.q_inv * g;
            self.r[i] = g.dot(&x0) + b[i];
        }
        for i in 0..rows {
            for j in i..rows {
                let s = self.g[i].dot(&self.v[j]);
                self.gram[i][j] = s;
                self.gram[j][i] = s;
            }
        }
    }

    /// Step 2: candidate sets by size; the first that passes [`ExactQp::accept`] wins.
    fn enumerate(&mut self) -> Option<Vector3<f64>> {
        let m = self.m;
        let v = |r: &[f64; MAX_ROWS], i: usize| r[i] < 0.0;
        for a in 0..m {
            if v(&self.r, a)
                && let Some(x) = self.candidate(&[a])
            {
                return Some(x);
            }
        }
        for a in 0..m {
            for b in a + 1..m {
                if (v(&self.r, a) || v(&self.r, b))
                    && let Some(x) = self.candidate(&[a, b])
                {
                    return Some(x);
                }
            }
        }
        for a in 0..m {
            for b in a + 1..m {
                for c in b + 1..m {
                    if (v(&self.r, a) || v(&self.r, b) || v(&self.r, c))
                        && let Some(x) = self.candidate(&[a, b, c])
                    {
                        return Some(x);
                    }
                }
            }
        }
        None
    }

    /// Solves `S_A y = rhs` for a set of 1 to 3 rows in closed form; `None` when the set is
    /// degenerate (normalised Gram determinant below [`SINGULAR`]).
    fn solve_set(&self, set: &[usize], rhs: &[f64; 3]) -> Option<[f64; 3]> {
        let g = |i: usize, j: usize| self.gram[set[i]][set[j]];
        match set.len() {
            1 => (g(0, 0) > 0.0).then(|| [rhs[0] / g(0, 0), 0.0, 0.0]),
            2 => {
                let (saa, sbb, sab) = (g(0, 0), g(1, 1), g(0, 1));
                let det = saa * sbb - sab * sab;
                (det > SINGULAR * saa * sbb).then(|| {
                    [
                        (sbb * rhs[0] - sab * rhs[1]) / det,
                        (saa * rhs[1] - sab * rhs[0]) / det,
                        0.0,
                    ]
                })
            }
            _ => {
                let s = Matrix3::from_fn(g);
                let scale = s[(0, 0)] * s[(1, 1)] * s[(2, 2)];
                // Written so that a NaN determinant also counts as degenerate.
                if s.determinant().partial_cmp(&(SINGULAR * scale))
                    != Some(std::cmp::Ordering::Greater)
                {
                    return None;
                }
                let y = s.try_inverse()? * Vector3::new(rhs[0], rhs[1], rhs[2]);
                Some([y.x, y.y, y.z])
            }
        }
    }

    /// `x = x0 + sum lambda_a v_a`.
    fn point(&self, set: &[usize], lambda: &[f64; 3]) -> Vector3<f64> {
        let mut x = self.x0;
        for (&i, &l) in set.iter().zip(lambda) {
            x += self.v[i] * l;
        }
        x
    }

    /// One candidate set: multipliers from `S_A lambda = -r_A`, one step of iterative
    /// refinement on the set's own residual (an ill-conditioned `S_A` leaves about
    /// `u cond(S_A) |x - x0|` in it, above [`ACCEPT`] at large scales), then the KKT test.
    fn candidate(&mut self, set: &[usize]) -> Option<Vector3<f64>> {
        let mut rhs = [0.0; 3];
        for (k, &i) in set.iter().enumerate() {
            rhs[k] = -self.r[i];
        }
        let mut lambda = self.solve_set(set, &rhs)?;
        let mut x = self.point(set, &lambda);
        for (k, &i) in set.iter().enumerate() {
            rhs[k] = -(self.g[i].dot(&x) + self.g0[i]);
        }
        // The correction is applied to x in place: recomputing x from x0 would bring back the
        // cancellation of the large terms `lambda_a v_a` that it removes.
        if let Some(d) = self.solve_set(set, &rhs) {
            for ((l, d), &i) in lambda.iter_mut().zip(d).zip(set) {
                *l += d;
                x += self.v[i] * d;
            }
        }
        self.accept(set, &lambda, x)
    }

    /// Step 3: the KKT test of one candidate, to [`ACCEPT`]: multipliers nonnegative, every row
    /// held, the set's own rows active. Returns `x` and records the multipliers.
    fn accept(
        &mut self,
        set: &[usize],
        lambda: &[f64; 3],
        x: Vector3<f64>,
    ) -> Option<Vector3<f64>> {
        let total: f64 = lambda.iter().map(|l| l.abs()).sum();
        if lambda[..set.len()].iter().any(|&l| l < -ACCEPT * total) {
            return None;
        }
        // Cheap screen on the Gram matrix first (the value of row j at x), then the direct
        // check on the computed x, which is what the answer is judged by.
        // Rounding of the sum `x0 + sum lambda_a v_a` (8 u per term), below ACCEPT's margin.
        let sum: f64 = set
            .iter()
            .zip(lambda)
            .map(|(&i, l)| l.abs() * self.v[i].norm())
            .sum();
        let base = x.xy().norm() + self.x0.norm();
        let scale = (
            x.norm() + self.x0.norm() + 8.0 * f64::EPSILON / ACCEPT * sum,
            base,
        );
        for j in 0..self.m {
            let tol = tolerance(&self.g[j], self.g0[j], &x, scale).0;
            // The screen is ten times looser than the test: it only saves the direct check.
            let est: f64 = self.r[j]
                + set
                    .iter()
                    .zip(lambda)
                    .map(|(&i, &l)| l * self.gram[j][i])
                    .sum::<f64>();
            if est < -tol * 10.0 {
                return None;
            }
        }
        for j in 0..self.m {
            let value = self.g[j].dot(&x) + self.g0[j];
            let (kkt, violation) = tolerance(&self.g[j], self.g0[j], &x, scale);
            if value < -violation || (set.contains(&j) && value > kkt) {
                return None;
            }
        }
        self.multipliers = lambda.iter().map(|l| l.max(0.0)).sum();
        self.scale = scale;
        self.n_active = set.len();
        self.active[..set.len()].copy_from_slice(set);
        Some(x)
    }
}
