//! Screening for many obstacles: constraint generation around the exact path (paper eq. 9).
//!
//! Let `P` be the CBF-QP on all rows and `P_W` the same cost on a working set `W` of its rows.
//! `P_W` has the larger feasible set, so its optimum `x_W` costs at most `P`'s. When `x_W`
//! meets every row outside `W` it is feasible for `P` as well, hence `P`'s optimum (unique:
//! the cost is strictly convex). So the answer is exact whatever `W` was; `W` only decides how
//! many rounds it takes. Each round checks every dropped row at `x_W` to the exact path's own
//! tolerance ([`ExactQp::meets`]) and adds the violated ones; after [`ROUNDS`] rounds, or when
//! the exact path cannot decide `P_W` (degenerate, or infeasible: then so is `P`), the caller
//! hands `P` to clarabel on all rows.
//!
//! `W` starts as the fixed rows (reach, slack, box), the avoid rows active at the last
//! sample's answer, and the [`START`] avoid rows closest to violation at `x0 = (u_nom, 0)`.
//! An avoid row with `offset - |coef|_1 u_max >= 0` holds for every input inside the box
//! `|u_i| <= u_max` (`zone_speed_limit`), so it never enters `W`; it is still checked at the
//! end like every other dropped row. Nothing allocates after [`Screen::new`].

use super::super::exact::{ExactQp, MAX_ROWS};
use nalgebra::Vector3;

/// Avoid rows taken at the start of a sample besides last sample's active ones.
pub const START: usize = 6;

/// Rounds of constraint generation before the problem goes to clarabel whole.
pub const ROUNDS: usize = 6;

/// What screening did, summed over the samples it answered or handed on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ScreenStats {
    /// Samples that went through screening (more than [`MAX_ROWS`] rows, `x0` infeasible).
    pub samples: usize,
    /// Rows those samples had in all.
    pub rows: u64,
    /// Rows the answering solver saw: `|W|` when screening answered, every row otherwise.
    pub kept: u64,
    /// The most rows one sample kept.
    pub max_kept: usize,
    /// Avoid rows dropped because they hold over the whole speed-limit box.
    pub box_dropped: u64,
    /// Exact solves, summed over rounds.
    pub rounds: u64,
    /// Samples handed to clarabel on all rows.
    pub handed_on: usize,
    /// Samples proved infeasible on the working set alone, by either test below.
    pub infeasible_subsets: usize,
    /// Of those, the ones the plane test proved (`plane`: no input in 2-D, no clarabel).
    pub plane_infeasible: usize,
    /// Undecided working sets the plane test proved feasible (degenerate for the exact path:
    /// handed on without asking clarabel on the working set first).
    pub plane_feasible: usize,
}

impl ScreenStats {
    /// Mean rows kept per screened sample.
    pub fn mean_kept(&self) -> f64 {
        self.kept as f64 / self.samples.max(1) as f64
    }

    /// Share of rows the answering solver did not see (0 before any screened sample).
    pub fn rate(&self) -> f64 {
        if self.rows == 0 {
            return 0.0;
        }
        1.0 - self.kept as f64 / self.rows as f64
    }
}

/// Scratch of the screening loop, sized once for `obstacles` avoid rows.
#[derive(Clone, Debug)]
pub struct Screen {
    order: Vec<(f64, usize)>,
    in_work: Vec<bool>,
    work: [usize; MAX_ROWS],
    n: usize,
    a: [f64; 3 * MAX_ROWS],
    b: [f64; MAX_ROWS],
    last_active: [usize; 3],
    n_last: usize,
    stats: ScreenStats,
}

/// Row `i` of the column-major `a x <= b` data as `g . x + g0 >= 0`.
fn row(a: &[f64], b: &[f64], rows: usize, i: usize) -> (Vector3<f64>, f64) {
    (-Vector3::new(a[i], a[rows + i], a[2 * rows + i]), b[i])
}

impl Screen {
    /// Scratch for `obstacles` avoid rows.
    pub fn new(obstacles: usize) -> Screen {
        Screen {
            order: Vec::with_capacity(obstacles),
            in_work: vec![false; obstacles],
            work: [0; MAX_ROWS],
            n: 0,
            a: [0.0; 3 * MAX_ROWS],
            b: [0.0; MAX_ROWS],
            last_active: [0; 3],
            n_last: 0,
            stats: ScreenStats::default(),
        }
    }

    /// Room for `obstacles` avoid rows; last sample's active rows are forgotten when the rows
    /// changed (their indices may now name other rows: they only seed the working set).
    pub fn resize(&mut self, obstacles: usize) {
        if obstacles != self.in_work.len() {
            self.in_work.resize(obstacles, false);
            self.n_last = 0;
        }
    }

    /// The counts so far.
    pub fn stats(&self) -> ScreenStats {
        self.stats
    }

    /// `P`'s optimum for the `rows` rows in `a`, `b` (avoid rows first, then the fixed rows);
    /// `Err(true)` when the exact path could not decide the working set (left packed, see
    /// [`Screen::working`]), `Err(false)` when the rounds ran out.
    pub fn solve(
        &mut self,
        exact: &mut ExactQp,
        (a, b, rows): (&[f64], &[f64], usize),
        obstacles: usize,
        speed_limit: Option<f64>,
        x0: Vector3<f64>,
    ) -> Result<Vector3<f64>, bool> {
        self.stats.samples += 1;
        self.stats.rows += rows as u64;
        self.start(a, b, rows, obstacles, speed_limit, x0);
        for _ in 0..ROUNDS {
            self.stats.rounds += 1;
            self.pack(a, b, rows);
            let x = exact
                .solve(&self.a, &self.b, self.n, x0)
                .map_err(|_| true)?;
            if self.add_violated(exact, (a, b, rows), obstacles, &x) {
                self.n_last = 0;
                for &k in exact.active() {
                    if self.work[k] < obstacles {
                        self.last_active[self.n_last] = self.work[k];
                        self.n_last += 1;
                    }
                }
                self.stats.kept += self.n as u64;
                self.stats.max_kept = self.stats.max_kept.max(self.n);
                return Ok(x);
            }
        }
        Err(false)
    }

    /// The working set as last packed: column-major `a`, `b` and its row count.
    pub fn working(&self) -> (&[f64], &[f64], usize) {
        (&self.a[..3 * self.n], &self.b[..self.n], self.n)
    }

    /// Counts a sample whose working set was proved infeasible (so is the whole problem), by
    /// the plane test (`plane`) or by clarabel.
    pub fn infeasible_subset(&mut self, plane: bool) {
        self.stats.infeasible_subsets += 1;
        self.stats.plane_infeasible += usize::from(plane);
        self.stats.kept += self.n as u64;
        self.stats.max_kept = self.stats.max_kept.max(self.n);
        self.n_last = 0;
    }

    /// Counts an undecided working set the plane test proved feasible.
    pub fn plane_feasible(&mut self) {
        self.stats.plane_feasible += 1;
    }

    /// Counts a sample handed to clarabel on all `rows` rows (after [`Screen::solve`] said so).
    pub fn handed_on(&mut self, rows: usize) {
        self.stats.handed_on += 1;
        self.stats.kept += rows as u64;
        self.stats.max_kept = self.stats.max_kept.max(rows);
        self.n_last = 0;
    }

    /// The first working set: fixed rows, last sample's active rows, the closest others.
    fn start(
        &mut self,
        a: &[f64],
        b: &[f64],
        rows: usize,
        obstacles: usize,
        speed_limit: Option<f64>,
        x0: Vector3<f64>,
    ) {
        self.in_work.iter_mut().for_each(|w| *w = false);
        self.n = 0;
        for i in obstacles..rows {
            self.push(i, obstacles);
        }
        for k in 0..self.n_last {
            self.push(self.last_active[k], obstacles);
        }
        self.order.clear();
        for j in 0..obstacles {
            let (g, g0) = row(a, b, rows, j);
            // Holds at every u with |u_i| <= m: g . u + g0 >= g0 - |g|_1 m.
            if speed_limit.is_some_and(|m| g0 - (g.x.abs() + g.y.abs()) * m >= 0.0) {
                self.stats.box_dropped += 1;
            } else if !self.in_work[j] {
                self.order.push((g.dot(&x0) + g0, j));
            }
        }
        let k = START.min(self.order.len()).min(MAX_ROWS - self.n);
        if k > 0 && k < self.order.len() {
            self.order
                .select_nth_unstable_by(k - 1, |p, q| p.0.total_cmp(&q.0));
        }
        for idx in 0..k {
            self.push(self.order[idx].1, obstacles);
        }
    }

    /// Adds row `i` to the working set.
    fn push(&mut self, i: usize, obstacles: usize) {
        if i < obstacles {
            if self.in_work[i] {
                return;
            }
            self.in_work[i] = true;
        }
        self.work[self.n] = i;
        self.n += 1;
    }

    /// Copies the working set's rows into the exact path's column-major layout.
    fn pack(&mut self, a: &[f64], b: &[f64], rows: usize) {
        let n = self.n;
        for (k, &i) in self.work[..n].iter().enumerate() {
            for col in 0..3 {
                self.a[col * n + k] = a[col * rows + i];
            }
            self.b[k] = b[i];
        }
    }

    /// Checks every dropped row at `x`; `true` when all hold. Otherwise the most violated go
    /// into the working set, in place of rows the answer left inactive when it is full.
    fn add_violated(
        &mut self,
        exact: &ExactQp,
        (a, b, rows): (&[f64], &[f64], usize),
        obstacles: usize,
        x: &Vector3<f64>,
    ) -> bool {
        self.order.clear();
        for j in 0..obstacles {
            let (g, g0) = row(a, b, rows, j);
            if !self.in_work[j] && !exact.meets(g, g0, x) {
                self.order.push((g.dot(x) + g0, j));
            }
        }
        if self.order.is_empty() {
            return true;
        }
        let fixed = rows - obstacles;
        if self.n + self.order.len() > MAX_ROWS {
            // Keep the fixed rows and the active ones; the others leave (they may come back).
            let active = exact.active();
            let mut kept = 0;
            for k in 0..self.n {
                let i = self.work[k];
                if i >= obstacles || active.contains(&k) {
                    self.work[kept] = i;
                    kept += 1;
                } else {
                    self.in_work[i] = false;
                }
            }
            self.n = kept;
        }
        let room = (MAX_ROWS - self.n).min(self.order.len());
        if room < self.order.len() {
            self.order
                .select_nth_unstable_by(room - 1, |p, q| p.0.total_cmp(&q.0));
        }
        for idx in 0..room {
            self.push(self.order[idx].1, obstacles);
        }
        debug_assert!(self.n >= fixed);
        false
    }
}
