//! A uniform grid over the published points, so that a body's query visits the cells its
//! window meets instead of a whole strip of the plane (a sweep on x alone visits every body
//! of a column band: `O(N^1.5)` on a square fleet).
//!
//! Only the cost depends on the cell size: a query visits every cell its window meets, so
//! every point within the window is offered, whatever the size. The size is half the widest
//! window `w` (a query meets at most 5 x 5 cells, `6.25 w^2` of plane against `9 w^2` for 3 x 3
//! cells of `w`: fewer points offered to the exact test), but never so small that the grid
//! has more than about `6 N` cells.

use nalgebra::Vector2;

/// Points bucketed by cell; rebuilt every sample, its buffers reused.
#[derive(Clone, Debug, Default)]
pub(super) struct Cells {
    origin: Vector2<f64>,
    size: f64,
    dims: (usize, usize),
    /// Cell `k`'s points are `items[start[k]..start[k + 1]]`.
    start: Vec<u32>,
    items: Vec<u32>,
    cell_of: Vec<u32>,
    fill: Vec<u32>,
}

impl Cells {
    /// Buckets the points `order` names (finite ones) into cells at least `widest` across.
    pub(super) fn build(&mut self, points: &[Vector2<f64>], order: &[u32], widest: f64) {
        let (mut lo, mut hi) = (
            Vector2::repeat(f64::INFINITY),
            Vector2::repeat(-f64::INFINITY),
        );
        for &j in order {
            let p = points[j as usize];
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
        let n = order.len().max(1) as f64;
        let (w, h) = ((hi.x - lo.x).max(0.0), (hi.y - lo.y).max(0.0));
        let size = (0.5 * widest)
            .max((w * h / (2.0 * n)).sqrt())
            .max(w.max(h) / (2.0 * n));
        // One cell for everything when the extent or the window is not usable.
        let (size, dims) = if order.is_empty() || !(size.is_finite() && size > 0.0) {
            (f64::INFINITY, (1, 1))
        } else {
            let d = |e: f64| (e / size) as usize + 1;
            (size, (d(w), d(h)))
        };
        self.origin = if order.is_empty() {
            Vector2::zeros()
        } else {
            lo
        };
        self.size = size;
        self.dims = dims;
        let cells = dims.0 * dims.1;
        self.start.clear();
        self.start.resize(cells + 1, 0);
        self.cell_of.clear();
        for &j in order {
            let k = self.cell(points[j as usize]);
            self.cell_of.push(k as u32);
            self.start[k + 1] += 1;
        }
        for k in 0..cells {
            self.start[k + 1] += self.start[k];
        }
        self.items.clear();
        self.items.resize(order.len(), 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.start);
        for (&j, &k) in order.iter().zip(&self.cell_of) {
            self.items[self.fill[k as usize] as usize] = j;
            self.fill[k as usize] += 1;
        }
    }

    /// The cell of a point inside the grid's bounds.
    fn cell(&self, p: Vector2<f64>) -> usize {
        let at = |v: f64, o: f64, d: usize| (((v - o) / self.size) as usize).min(d - 1);
        at(p.y, self.origin.y, self.dims.1) * self.dims.0 + at(p.x, self.origin.x, self.dims.0)
    }

    /// The cells `[lo, hi]` (inclusive) along one axis that `[v - r, v + r]` meets, widened by
    /// a hair so that rounding cannot drop a point on the window's edge; `None` when none.
    fn span(&self, v: f64, o: f64, r: f64, d: usize) -> Option<(usize, usize)> {
        if d == 1 {
            return Some((0, 0));
        }
        let (f, s) = ((v - o) / self.size, r / self.size);
        let pad = 1e-9 * (1.0 + f.abs() + s);
        let (a, b) = (floor(f - s - pad), floor(f + s + pad));
        if !(a.is_finite() && b.is_finite()) {
            return Some((0, d - 1));
        }
        if b < 0.0 || a > (d - 1) as f64 {
            return None;
        }
        Some((a.max(0.0) as usize, (b as usize).min(d - 1)))
    }

    /// Every point in a cell that the square `[q - r, q + r]^2` meets (a superset of the
    /// points within `r` of `q`), cell by cell.
    pub(super) fn within(&self, q: Vector2<f64>, r: f64, mut f: impl FnMut(u32)) {
        let (gx, gy) = self.dims;
        let Some((x0, x1)) = self.span(q.x, self.origin.x, r, gx) else {
            return;
        };
        let Some((y0, y1)) = self.span(q.y, self.origin.y, r, gy) else {
            return;
        };
        for cy in y0..=y1 {
            let row = cy * gx;
            let (a, b) = (self.start[row + x0], self.start[row + x1 + 1]);
            for &j in &self.items[a as usize..b as usize] {
                f(j);
            }
        }
    }
}

/// `x.floor()` without the call into libm that the x86-64 baseline (no SSE4.1) makes of it
/// (1 % of a 256-body run, four a query): the integer part, one less for a negative fraction.
/// Every `f64` of magnitude `2^52` or more is an integer already, and NaN and the infinities
/// are returned as they are; only the sign of a zero may differ, which no comparison sees.
fn floor(x: f64) -> f64 {
    if x.abs() < 4_503_599_627_370_496.0 {
        let t = x as i64 as f64;
        if t > x { t - 1.0 } else { t }
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn floor_is_std_floor() {
        let mut cases = vec![
            0.0,
            -0.5,
            0.5,
            -1.0,
            1.0,
            -1.5,
            2.5,
            1e15 + 0.5,
            -1e15 - 0.5,
        ];
        cases.extend([
            4.5e15,
            -4.5e15,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ]);
        cases.extend([
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            0.999_999_999_999_999_9,
        ]);
        cases.extend((0..2000).map(|k| (k as f64 - 1000.0) * 0.37));
        for x in cases {
            assert_eq!(super::floor(x), x.floor(), "{x}");
        }
        assert!(super::floor(f64::NAN).is_nan());
    }
}
