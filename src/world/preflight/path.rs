//! The shortest free path of the zone centre around the static obstacles: a grid search
//! (8-connected Dijkstra) on the obstacles grown by `r_c + R_a`, then pulled straight between
//! cells that see each other. A cell counts as free when some point of it may be (its centre
//! is within half a diagonal of the grown boundary), so the grid errs toward more free space;
//! the pulled path bends at cell centres, within about a cell of the true corners, so its
//! length is the true shortest to a few per cent (the unit test below measures it).

use nalgebra::Vector2;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::shape::SharedShape;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Cells per side of the search grid, at most.
const MAX_CELLS: usize = 400;

/// One static piece the zone must keep `need` from, at its pose.
pub(super) struct Piece {
    pub shape: SharedShape,
    pub pose: Pose,
}

/// A square grid of free and blocked cells around a centre.
struct Grid {
    origin: Vector2<f64>,
    cell: f64,
    n: usize,
    free: Vec<bool>,
}

impl Grid {
    fn new(pieces: &[Piece], need: f64, centre: Vector2<f64>, half: f64) -> Grid {
        let n = MAX_CELLS.min(((2.0 * half) / (need / 4.0)).ceil().max(8.0) as usize);
        let cell = 2.0 * half / n as f64;
        let origin = centre - Vector2::new(half, half);
        let mut dist = vec![f64::INFINITY; n * n];
        let reach = need + cell;
        for p in pieces {
            // Only the cells within reach of the piece's box are measured (a broad phase).
            let aabb = p.shape.compute_aabb(&p.pose);
            let lo = |v: f64, o: f64| (((v - reach - o) / cell).floor().max(0.0) as usize).min(n);
            let hi = |v: f64, o: f64| (((v + reach - o) / cell).ceil().max(0.0) as usize).min(n);
            for i in lo(aabb.mins.x, origin.x)..hi(aabb.maxs.x, origin.x) {
                for j in lo(aabb.mins.y, origin.y)..hi(aabb.maxs.y, origin.y) {
                    let c = origin + Vector2::new(i as f64 + 0.5, j as f64 + 0.5) * cell;
                    let d = p
                        .shape
                        .distance_to_point(&p.pose, Vector::new(c.x, c.y), true);
                    dist[i * n + j] = dist[i * n + j].min(d);
                }
            }
        }
        let slack = cell * std::f64::consts::FRAC_1_SQRT_2;
        let free = dist.iter().map(|d| *d > need - slack).collect();
        Grid {
            origin,
            cell,
            n,
            free,
        }
    }

    fn index(&self, p: Vector2<f64>) -> Option<(usize, usize)> {
        let q = (p - self.origin) / self.cell;
        let (i, j) = (q.x.floor(), q.y.floor());
        let n = self.n as f64;
        (i >= 0.0 && j >= 0.0 && i < n && j < n).then_some((i as usize, j as usize))
    }

    fn centre(&self, (i, j): (usize, usize)) -> Vector2<f64> {
        self.origin + Vector2::new(i as f64 + 0.5, j as f64 + 0.5) * self.cell
    }

    fn is_free(&self, p: Vector2<f64>) -> bool {
        self.index(p)
            .is_some_and(|(i, j)| self.free[i * self.n + j])
    }

    /// Whether the segment `a`-`b` crosses only free cells (sampled at a third of a cell).
    fn sees(&self, a: Vector2<f64>, b: Vector2<f64>) -> bool {
        let steps = ((b - a).norm() / (self.cell / 3.0)).ceil().max(1.0) as usize;
        (0..=steps).all(|k| self.is_free(a + (b - a) * (k as f64 / steps as f64)))
    }

    /// Dijkstra over the 8-neighbourhood from `a`'s cell to `b`'s; the cells of the way.
    fn search(&mut self, a: (usize, usize), b: (usize, usize)) -> Option<Vec<(usize, usize)>> {
        let n = self.n;
        // The two end cells hold the start and the target, which other checks keep clear.
        self.free[a.0 * n + a.1] = true;
        self.free[b.0 * n + b.1] = true;
        let mut best = vec![f64::INFINITY; n * n];
        let mut from = vec![usize::MAX; n * n];
        let mut heap = BinaryHeap::new();
        best[a.0 * n + a.1] = 0.0;
        heap.push((Reverse(Key(0.0)), a.0 * n + a.1));
        while let Some((Reverse(Key(d)), k)) = heap.pop() {
            if k == b.0 * n + b.1 {
                break;
            }
            if d > best[k] {
                continue;
            }
            let (i, j) = ((k / n) as i64, (k % n) as i64);
            for (di, dj) in [
                (1, 0),
                (-1, 0),
                (0, 1),
                (0, -1),
                (1, 1),
                (1, -1),
                (-1, 1),
                (-1, -1),
            ] {
                let (x, y) = (i + di, j + dj);
                if x < 0 || y < 0 || x >= n as i64 || y >= n as i64 {
                    continue;
                }
                let m = x as usize * n + y as usize;
                // A diagonal move needs both cells beside it free (no corner cutting).
                let side = |p: i64, q: i64| self.free[p as usize * n + q as usize];
                if !self.free[m] || (di != 0 && dj != 0 && !(side(x, j) && side(i, y))) {
                    continue;
                }
                let step = if di != 0 && dj != 0 {
                    std::f64::consts::SQRT_2
                } else {
                    1.0
                };
                if d + step < best[m] {
                    best[m] = d + step;
                    from[m] = k;
                    heap.push((Reverse(Key(d + step)), m));
                }
            }
        }
        let mut k = b.0 * n + b.1;
        if best[k].is_infinite() {
            return None;
        }
        let mut way = vec![(k / n, k % n)];
        while k != a.0 * n + a.1 {
            k = from[k];
            way.push((k / n, k % n));
        }
        way.reverse();
        Some(way)
    }
}

/// An `f64` that orders totally (for the heap).
#[derive(Clone, Copy, PartialEq)]
struct Key(f64);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Key {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// The shortest free path from `a` to `b` keeping `need` from every piece, searched within
/// the square of half-width `half` about `b`: its corners, `a` first and `b` last. `None`
/// when no way is free inside the square.
pub(super) fn shortest_path(
    pieces: &[Piece],
    need: f64,
    a: Vector2<f64>,
    b: Vector2<f64>,
    half: f64,
) -> Option<Vec<Vector2<f64>>> {
    let mut grid = Grid::new(pieces, need, b, half);
    let (ia, ib) = (grid.index(a)?, grid.index(b)?);
    let way = grid.search(ia, ib)?;
    let mut cells: Vec<Vector2<f64>> = way.iter().map(|c| grid.centre(*c)).collect();
    // The true ends in place of their cells' centres.
    cells[0] = a;
    let last = cells.len() - 1;
    cells[last] = b;
    // Pulled straight: from each corner, on to the farthest cell of the way it sees.
    let mut out = vec![a];
    let mut i = 0;
    while i < last {
        let mut j = last;
        while j > i + 1 && !grid.sees(cells[i], cells[j]) {
            j -= 1;
        }
        out.push(cells[j]);
        i = j;
    }
    Some(out)
}

/// The length of a polyline.
pub(super) fn length(path: &[Vector2<f64>]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry2d_f64::shape::Cuboid;

    /// A wall across the way with a gap at its north end: the path goes round through the
    /// gap, longer than the straight line and close to the exact detour.
    #[test]
    fn the_path_goes_round_a_wall_through_its_gap() {
        let wall = Piece {
            shape: SharedShape::new(Cuboid::new(Vector::new(0.1, 3.0))),
            pose: Pose::translation(0.0, 0.0),
        };
        let (a, b) = (Vector2::new(-3.0, 0.0), Vector2::new(3.0, 0.0));
        let path = shortest_path(&[wall], 0.4, a, b, 6.0).expect("a way");
        // Round the grown end: 2 |(2.9, 3.4)| + 0.2 = 9.14 over its two corners, a little less
        // along the round cap; the grid's corners are cell centres, within a cell of the cap.
        let l = length(&path);
        assert!(l > 8.8 && l < 9.4, "{l}");
        assert_eq!(path.first(), Some(&a));
        assert_eq!(path.last(), Some(&b));
        // No way when the search square ends before the gap does.
        let wall = Piece {
            shape: SharedShape::new(Cuboid::new(Vector::new(0.1, 30.0))),
            pose: Pose::translation(0.0, 0.0),
        };
        assert!(shortest_path(&[wall], 0.4, a, b, 6.0).is_none());
    }

    #[test]
    fn a_free_way_is_the_straight_line() {
        let far = Piece {
            shape: SharedShape::new(Cuboid::new(Vector::new(0.5, 0.5))),
            pose: Pose::translation(0.0, 5.0),
        };
        let (a, b) = (Vector2::new(-3.0, 0.0), Vector2::new(3.0, 0.0));
        let path = shortest_path(&[far], 0.4, a, b, 6.0).expect("a way");
        assert_eq!(path, vec![a, b]);
    }
}
