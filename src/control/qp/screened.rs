//! The screened CBF-QP (paper eq. 9 past [`MAX_ROWS`](super::super::exact::MAX_ROWS) rows): the exact path on a working set
//! ([`Screen`]), and when it cannot decide the working set, the plane test ([`Clipper`]) before
//! clarabel on the working set ([`SmallClarabel`]), which decides only the band the plane test
//! leaves open. A working set without an input proves the whole problem infeasible (adding
//! rows only shrinks the feasible set).

use super::super::QpPath;
use super::super::exact::ExactQp;
use super::QpError;
use super::plane::{Clipper, Plane};
use super::screen::{Screen, ScreenStats};
use super::small::SmallClarabel;
use clarabel::algebra::CscMatrix;
use nalgebra::Vector3;

/// How a screened sample ended.
pub enum Screened {
    /// `P`'s optimum, and the rows of the working set that gave it.
    Solved(Vector3<f64>, usize),
    /// The working set (of `usize` rows) admits no input; the path that proved it.
    Infeasible(QpPath, usize),
    /// Not decided here: clarabel on every row.
    HandedOn,
}

/// The screening scratch and its two infeasibility tests, built once per run.
pub struct ScreenedQp {
    screen: Screen,
    small: SmallClarabel,
    plane: Clipper,
    speed_limit: Option<f64>,
}

impl ScreenedQp {
    /// For `obstacles` avoid rows under the cost `p` (upper triangle, as clarabel takes it).
    pub fn new(
        obstacles: usize,
        speed_limit: Option<f64>,
        p: &CscMatrix<f64>,
    ) -> Result<ScreenedQp, QpError> {
        Ok(ScreenedQp {
            screen: Screen::new(obstacles),
            small: SmallClarabel::new(p)?,
            plane: Clipper::default(),
            speed_limit,
        })
    }

    /// Room for `obstacles` avoid rows (a sample with more near peers than before).
    pub fn resize(&mut self, obstacles: usize) {
        self.screen.resize(obstacles);
    }

    /// The counts so far.
    pub fn stats(&self) -> ScreenStats {
        self.screen.stats()
    }

    /// One sample: `data` is every row in clarabel's column-major `a x <= b` (avoid rows
    /// first), `q` the cost's linear term, `x0 = (u_nom, 0)`.
    pub fn solve(
        &mut self,
        exact: &mut ExactQp,
        data: (&[f64], &[f64], usize),
        obstacles: usize,
        x0: Vector3<f64>,
        q: &[f64],
    ) -> Screened {
        let undecided = match self
            .screen
            .solve(exact, data, obstacles, self.speed_limit, x0)
        {
            Ok(x) => return Screened::Solved(x, self.screen.working().2),
            Err(undecided) => undecided,
        };
        if undecided {
            let (a, b, n) = self.screen.working();
            match self.plane.decide(a, b, n) {
                Plane::Empty => {
                    self.screen.infeasible_subset(true);
                    return Screened::Infeasible(QpPath::Exact, n);
                }
                // An input exists: the exact path met a degenerate working set.
                Plane::NonEmpty => self.screen.plane_feasible(),
                Plane::Unsure => {
                    if self.small.infeasible(a, b, n, q) {
                        self.screen.infeasible_subset(false);
                        return Screened::Infeasible(QpPath::Clarabel, n);
                    }
                }
            }
        }
        self.screen.handed_on(data.2);
        Screened::HandedOn
    }
}
