//! A multi-body run's `trace.csv`: one row per sample, with per-body columns
//! `b{i}_x, b{i}_y, ...` and per-obstacle columns `o{j}_x, o{j}_y, o{j}_angle`. (Its
//! `summary.json` is the one [`super::summary::Summary`], joined over the bodies.)

use std::fmt::Write as _;

/// The trace header: `t`, per-body columns, per-obstacle columns.
pub fn trace_header(bodies: usize, obstacles: usize) -> String {
    let mut s = String::from("t");
    for i in 0..bodies {
        for c in BODY_COLUMNS {
            let _ = write!(s, ",b{i}_{c}");
        }
    }
    for j in 0..obstacles {
        let _ = write!(s, ",o{j}_x,o{j}_y,o{j}_angle");
    }
    s.push('\n');
    s
}

/// Each body's columns, in order.
pub const BODY_COLUMNS: [&str; 15] = [
    "x", "y", "angle", "vx", "vy", "cx", "cy", "ucx", "ucy", "ux", "uy", "xi1", "xi2", "slack",
    "qp",
];

/// One body's values at one sample, in [`BODY_COLUMNS`] order (`qp` as its name).
#[derive(Clone, Copy, Debug)]
pub struct BodyRow {
    /// `[x, y, angle, vx, vy, cx, cy, ucx, ucy, ux, uy, xi1, xi2, slack]`.
    pub values: [f64; 14],
    /// The QP status's name.
    pub qp: &'static str,
}

/// Appends one trace row to `out`.
pub fn trace_row(out: &mut String, t: f64, bodies: &[BodyRow], obstacles: &[[f64; 3]]) {
    let _ = write!(out, "{t}");
    for b in bodies {
        for v in b.values {
            let _ = write!(out, ",{v}");
        }
        let _ = write!(out, ",{}", b.qp);
    }
    for o in obstacles {
        let _ = write!(out, ",{},{},{}", o[0], o[1], o[2]);
    }
    out.push('\n');
}
