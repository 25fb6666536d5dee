//! The per-step trace: one row per sample from `t = 0` to `t = t_f` inclusive.
//!
//! Columns: `t,x1,x2,c1,c2,u1,u2,uc1,uc2,xi,slack,qp_status,qp_path,v1,v2,f1,f2,xi2,angle,spin,torque,qp_rows`,
//! then every obstacle's pose `o<j>_x,o<j>_y,o<j>_angle`, every debris body's pose
//! `p<k>_x,p<k>_y,p<k>_angle`, then the judge's signed distance `d<j>` and swept bound `s<j>`
//! per obstacle (`s<j>` bounds the step that ends at the row; the first row's is `inf`). Floats are written in Rust's shortest
//! round-trip form, so re-reading gives the same bits.

use crate::control::{QpPath, QpStatus};
use std::fmt::Write;

/// Numeric columns before `qp_status`.
pub const HEAD: [&str; 11] = [
    "t", "x1", "x2", "c1", "c2", "u1", "u2", "uc1", "uc2", "xi", "slack",
];
/// Numeric columns after `qp_status` and `qp_path`, before the per-obstacle ones.
pub const TAIL: [&str; 9] = [
    "v1", "v2", "f1", "f2", "xi2", "angle", "spin", "torque", "qp_rows",
];

/// The most rows [`Trace::new`] reserves before any is pushed.
pub const INITIAL_ROWS: usize = 4096;

/// A trace held in memory as a flat table.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    obstacles: usize,
    debris: usize,
    width: usize,
    values: Vec<f64>,
    status: Vec<QpStatus>,
    paths: Vec<QpPath>,
}

impl Trace {
    /// An empty trace for `obstacles` obstacles and `debris` loose bodies, expecting `rows`
    /// rows. It reserves at most [`INITIAL_ROWS`] of them and grows as rows come: a run may
    /// stop early, and a horizon must never turn into one huge allocation up front.
    pub fn new(obstacles: usize, debris: usize, rows: usize) -> Trace {
        let width = HEAD.len() + TAIL.len() + 5 * obstacles + 3 * debris;
        let rows = rows.min(INITIAL_ROWS);
        Trace {
            obstacles,
            debris,
            width,
            values: Vec::with_capacity(rows.saturating_mul(width)),
            status: Vec::with_capacity(rows),
            paths: Vec::with_capacity(rows),
        }
    }

    /// Rows reserved now (the rest grows as pushed).
    pub fn capacity(&self) -> usize {
        self.status.capacity()
    }

    /// The header names, in order.
    pub fn header(&self) -> Vec<String> {
        let mut h: Vec<String> = HEAD.iter().map(|s| s.to_string()).collect();
        h.push("qp_status".into());
        h.push("qp_path".into());
        h.extend(TAIL.iter().map(|s| s.to_string()));
        for j in 0..self.obstacles {
            h.extend([format!("o{j}_x"), format!("o{j}_y"), format!("o{j}_angle")]);
        }
        for k in 0..self.debris {
            h.extend([format!("p{k}_x"), format!("p{k}_y"), format!("p{k}_angle")]);
        }
        h.extend((0..self.obstacles).map(|j| format!("d{j}")));
        h.extend((0..self.obstacles).map(|j| format!("s{j}")));
        h
    }

    /// Appends a row: `numeric` holds every numeric column in header order (without
    /// `qp_status` and `qp_path`); its length must be the trace's width.
    pub fn push(&mut self, numeric: &[f64], status: QpStatus, path: QpPath) {
        debug_assert_eq!(numeric.len(), self.width);
        self.values.extend_from_slice(numeric);
        self.status.push(status);
        self.paths.push(path);
    }

    /// Number of numeric columns in a row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.status.len()
    }

    /// Whether no row was pushed.
    pub fn is_empty(&self) -> bool {
        self.status.is_empty()
    }

    /// Row `i`'s numeric values.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.width..(i + 1) * self.width]
    }

    /// Row `i`'s QP status.
    pub fn status(&self, i: usize) -> QpStatus {
        self.status[i]
    }

    /// Row `i`'s QP path.
    pub fn path(&self, i: usize) -> QpPath {
        self.paths[i]
    }

    /// The CSV text.
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(self.values.len() * 12);
        out.push_str(&self.header().join(","));
        out.push('\n');
        for i in 0..self.len() {
            let row = self.row(i);
            for (c, v) in row.iter().enumerate() {
                if c == HEAD.len() {
                    out.push_str(self.status[i].as_str());
                    out.push(',');
                    out.push_str(self.paths[i].as_str());
                    out.push(',');
                }
                let _ = write!(out, "{v}");
                if c + 1 < row.len() {
                    out.push(',');
                }
            }
            out.push('\n');
        }
        out
    }
}
