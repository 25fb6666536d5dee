//! The controller-side broad phase: which peer rows ([`super::peers`]) can bind at a sample,
//! found once per sample for every body by one uniform grid over the published zones
//! (`broad/cells.rs`; a sort-and-sweep on x until issue #28's 1,024 bodies).
//!
//! **Why a row can be left out.** Body `i`'s row against zone `j` is
//! `n . u + share alpha h_ij >= 0`, `|n| = 1`, `h_ij = |c_i - p_j| - (own_i + r_j)`, with `p_j`
//! the point the row sees ([`seen_at`]) and `share` 1/2 (reciprocal) or 1 (static). The QP's
//! answer meets its box rows `|u_1|, |u_2| <= u_max` (`zone_speed_limit`), so
//! `n . u >= -|n|_1 u_max >= -sqrt 2 u_max`. Hence when `share alpha h_ij > sqrt 2 u_max`, i.e.
//! `|c_i - p_j| > own_i + r_j + D_i` with `D_i = sqrt 2 u_max / (alpha / 2)` ([`reach`], the
//! smaller share, so it covers both rules), the row holds strictly at every input the QP can
//! return: it is not active at the optimum and leaving it out moves no optimum (the QP's cost is
//! strictly convex, and the optimum of the rows kept meets the row left out). The test below
//! asks for a margin more ([`Near::update`]: 0.1 % of the distance, and rounding), so that an
//! answer that meets its box rows only to a solver's tolerance, and the rounding of
//! `|c_i - p_j|`, cannot bring a left-out row within reach. It is the screen's box test (`qp/screen.rs`, `offset - |coef|_1 u_max >= 0`)
//! with the bound `|n|_1 <= sqrt 2` in place of the row's own normal.
//!
//! A body without a speed limit, or whose controller states no [`PeerReach`], gets every other
//! zone; so does every body for a zone that is not finite (its row fails the QP, as before).
//! The kept peers are in file order, as the rows of all peers were: the exact path then meets
//! the same sets in the same order and answers the same bits.

use super::peers::{PeerRule, PeerZone};
use nalgebra::Vector2;

mod cells;

/// What a controller says of its peer rows before a sample: where its zone is, and beyond
/// which gap the rows hold for every admissible input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeerReach {
    /// `c_i`, the zone centre the rows will be written at.
    pub center: Vector2<f64>,
    /// `D_i`: a row with `|c_i - p_j| > own_i + r_j + D_i` cannot bind ([`reach`]).
    pub reach: f64,
    /// The period the controller steps a published zone by (`p_j = c_j + h u_j`).
    pub period: f64,
}

/// `D = sqrt 2 u_max / (alpha / 2)`: beyond it (plus both radii) a peer row holds for every
/// input in the box `|u_i| <= u_max`, under either rule (see the module text).
pub fn reach(alpha: f64, speed_limit: f64) -> f64 {
    std::f64::consts::SQRT_2 * speed_limit / (0.5 * alpha)
}

/// Relative margin of the left-out test on `own_i + r_j + D_i`: an answer outside the box by up
/// to this share of `u_max` (clarabel's reduced tolerance for an inaccurate answer is 1e-4)
/// still meets every row left out.
const MARGIN: f64 = 1e-3;
/// Rounding margin of the left-out test, relative to the coordinates (`|c_i| + |p_j|`).
const ROUNDING: f64 = 1e-9;

/// The point a row sees of `peer` under `rule`, and the row's share of `alpha h`.
pub fn seen_at(peer: &PeerZone, period: f64, rule: PeerRule) -> (Vector2<f64>, f64) {
    match rule {
        PeerRule::Reciprocal => (peer.center + peer.velocity * period, 0.5),
        PeerRule::Static => (peer.center, 1.0),
    }
}

/// The near peers of every body at one sample, as one compact list (no per-body copies).
#[derive(Clone, Debug, Default)]
pub struct Near {
    points: Vec<Vector2<f64>>,
    /// `|p_j|`, once a sample (the left-out test's rounding term reads it for every query).
    norms: Vec<f64>,
    order: Vec<u32>,
    cells: cells::Cells,
    /// Body `i`'s peers are `list[start[i]..start[i + 1]]`, or every other one when `all[i]`.
    start: Vec<usize>,
    all: Vec<bool>,
    list: Vec<u32>,
    strays: Vec<u32>,
}

impl Near {
    /// Body `i`'s near peers (ascending), or `None` for every other body.
    pub fn of(&self, i: usize) -> Option<&[u32]> {
        if *self.all.get(i)? {
            return None;
        }
        Some(&self.list[self.start[i]..self.start[i + 1]])
    }

    /// Peers kept over all bodies at the last update (every other one for an `all` body).
    pub fn kept(&self) -> usize {
        let n = self.all.len();
        (0..n)
            .map(|i| self.of(i).map_or(n.saturating_sub(1), <[u32]>::len))
            .sum()
    }

    /// Finds every body's near peers: `zones` as published (the rows see them through
    /// [`seen_at`] at `period`), `own[i]` body `i`'s `r_c + R_a`, `reaches[i]` what its
    /// controller states. One uniform grid over the points ([`cells`]): `O(N + pairs
    /// visited)`, each body visiting the cells its window meets.
    pub fn update(
        &mut self,
        zones: &[PeerZone],
        own: &[f64],
        reaches: &[Option<PeerReach>],
        (period, rule): (f64, PeerRule),
    ) {
        let n = zones.len();
        self.points.clear();
        self.points
            .extend(zones.iter().map(|z| seen_at(z, period, rule).0));
        self.norms.clear();
        self.norms.extend(self.points.iter().map(|p| p.norm()));
        let finite = |p: &Vector2<f64>, r: f64| p.x.is_finite() && p.y.is_finite() && r.is_finite();
        self.order.clear();
        self.strays.clear();
        let (mut r_max, mut p_max) = (0.0_f64, 0.0_f64);
        for (j, (p, z)) in self.points.iter().zip(zones).enumerate() {
            if finite(p, z.radius) {
                self.order.push(j as u32);
                r_max = r_max.max(z.radius);
                p_max = p_max.max(p.norm());
            } else {
                self.strays.push(j as u32);
            }
        }
        self.start.clear();
        self.all.clear();
        self.list.clear();
        let usable = |i: usize| {
            reaches
                .get(i)
                .copied()
                .flatten()
                .filter(|r| r.period == period && finite(&r.center, r.reach) && r.reach >= 0.0)
        };
        let widest = own.iter().enumerate().take(n);
        let widest = widest.filter_map(|(i, &o)| Some(window(o, &usable(i)?, (r_max, p_max))));
        let widest = widest.fold(0.0, f64::max);
        self.cells.build(&self.points, &self.order, widest);
        for (i, &own_i) in own.iter().enumerate().take(n) {
            self.start.push(self.list.len());
            let Some(r) = usable(i) else {
                self.all.push(true);
                continue;
            };
            self.all.push(false);
            self.sweep(i, &r, own_i, zones, (r_max, p_max));
        }
        self.start.push(self.list.len());
    }

    /// Body `i`'s peers: every finite zone in the cells its window meets, kept by the exact
    /// test ([`keeps`]), and every zone that is not finite; sorted by index.
    fn sweep(&mut self, i: usize, r: &PeerReach, own: f64, zones: &[PeerZone], big: (f64, f64)) {
        let from = self.list.len();
        let (points, norms, list) = (&self.points, &self.norms, &mut self.list);
        let qn = r.center.norm();
        self.cells.within(r.center, window(own, r, big), |j| {
            let ju = j as usize;
            if ju != i && keeps_at((r, qn), own, zones[ju].radius, (points[ju], norms[ju])) {
                list.push(j);
            }
        });
        self.list
            .extend(self.strays.iter().filter(|&&j| j as usize != i));
        self.list[from..].sort_unstable();
    }
}

/// Whether body `i` (its zone at `r.center`, `own = r_ci + R_i`) keeps the row of a zone of
/// radius `r_j` seen at `p`: unless proven far (module text), with the margins; a NaN
/// distance keeps the row.
pub fn keeps(r: &PeerReach, own: f64, r_j: f64, p: Vector2<f64>) -> bool {
    keeps_at((r, r.center.norm()), own, r_j, (p, p.norm()))
}

/// [`keeps`] with `|c_i|` and `|p|` given (computed once a query and once a sample): the same
/// operations in the same order, so the same answer.
fn keeps_at((r, qn): (&PeerReach, f64), own: f64, r_j: f64, (p, pn): (Vector2<f64>, f64)) -> bool {
    let keep = (own + r_j + r.reach) * (1.0 + MARGIN) + ROUNDING * (1.0 + qn + pn);
    (r.center - p).norm().partial_cmp(&keep) != Some(std::cmp::Ordering::Greater)
}

/// The distance within which body `i` may keep any zone: [`keeps`]'s bound at the largest
/// radius `r_max` and the largest `|p| = p_max`.
fn window(own: f64, r: &PeerReach, (r_max, p_max): (f64, f64)) -> f64 {
    (own + r_max + r.reach) * (1.0 + MARGIN) + ROUNDING * (1.0 + r.center.norm() + p_max)
}

/// The most peers one body can keep while the zones stay apart (the premises): disjoint balls of
/// radius at least `r_min` with centres within `rho` (the kept test's distance with `r_max`, for
/// coordinates within 1e7 m) of `c_i` fit in the disc of radius `rho + r_min`, so there are at
/// most `((rho + r_min) / r_min)^2` of them; never more than `others`.
pub fn kept_bound(own: f64, reach: f64, (r_min, r_max): (f64, f64), others: usize) -> usize {
    let rho = (own + r_max + reach) * (1.0 + MARGIN) + ROUNDING * (1.0 + 2e7);
    let k = ((rho + r_min) / r_min).powi(2);
    if k.is_finite() && k < others as f64 {
        k as usize
    } else {
        others
    }
}
