//! A trace of some obstacles' columns only (issue #28, item 4): for big runs, the obstacles
//! named on the command line (`vcz run --trace-obstacles`) keep their pose, `d<j>` and `s<j>`
//! columns under their world index `j`; the others have none, so a far obstacle costs a row
//! nothing. Every column kept is the full trace's, cell for cell (the readers go by name, and
//! take a missing pose from the world's motion law).

use super::{Layout, TraceRow};

/// The obstacles whose columns a trace keeps, by world index, ascending and distinct.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Pick {
    obstacles: Vec<usize>,
}

impl Pick {
    /// The obstacles `indices` (sorted and deduplicated here).
    pub fn new(indices: &[usize]) -> Pick {
        let mut obstacles = indices.to_vec();
        obstacles.sort_unstable();
        obstacles.dedup();
        Pick { obstacles }
    }

    /// The kept obstacles' indices.
    pub fn obstacles(&self) -> &[usize] {
        &self.obstacles
    }

    /// The kept ones below `n` (an index past the world's obstacles has no column).
    fn within(&self, n: usize) -> impl Iterator<Item = usize> + Clone + '_ {
        self.obstacles.iter().copied().filter(move |&j| j < n)
    }

    /// The header names of `layout`'s trace with only the kept obstacles' columns.
    pub fn header(&self, layout: &Layout) -> Vec<String> {
        let n = layout.obstacles;
        let full = layout.header();
        let body = 1 + layout.bodies * (super::BODY_WIDTH + 2);
        let mut h: Vec<String> = full[..body].to_vec();
        for j in self.within(n) {
            h.extend([format!("o{j}_x"), format!("o{j}_y"), format!("o{j}_angle")]);
        }
        let debris = body + 3 * n;
        h.extend_from_slice(&full[debris..debris + 3 * layout.debris]);
        for tag in ["d", "s"] {
            for i in 0..layout.bodies {
                let p = layout.prefix(i);
                h.extend(self.within(n).map(|j| format!("{p}{tag}{j}")));
            }
        }
        h
    }

    /// Appends `row`'s numeric columns in [`Pick::header`]'s order (without `qp_status` and
    /// `qp_path`).
    pub fn extend_numeric(&self, row: &TraceRow<'_>, out: &mut Vec<f64>) {
        out.push(row.t);
        for b in row.bodies {
            out.extend(b.head());
            out.extend(b.tail());
        }
        let n = row.obstacles.len();
        for j in self.within(n) {
            let p = &row.obstacles[j];
            out.extend([p.position.x, p.position.y, p.angle]);
        }
        out.extend(
            row.debris
                .iter()
                .flat_map(|p| [p.position.x, p.position.y, p.angle]),
        );
        for cells in [row.distances, row.swept] {
            for i in 0..row.bodies.len() {
                let at = |j: usize| cells.get(i * n + j).copied().unwrap_or(f64::NAN);
                out.extend(self.within(n).map(at));
            }
        }
    }
}
