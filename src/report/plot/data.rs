//! What a finished run's folder holds, read back: the trace as named columns and the things
//! drawn at traced poses ([`super::run`] joins them with the world and the summary).
//!
//! Columns are found by header name, never by position, so traces with more or fewer
//! per-obstacle or debris columns (rigid-body worlds) read the same way.

use crate::report::ReportError;
use crate::world::shape::ShapeSpec;
use std::path::Path;

/// The trace as columns. Text columns (`qp_status`, `qp_path`) are kept apart from the numeric ones.
#[derive(Clone, Debug, Default)]
pub struct Table {
    names: Vec<String>,
    cols: Vec<Vec<f64>>,
    text: Vec<(String, Vec<String>)>,
}

/// Columns that hold words, not numbers.
const TEXT_COLUMNS: [&str; 2] = ["qp_status", "qp_path"];

/// A multi-body trace's per-body text columns, `b{i}_qp_status` and `b{i}_qp_path`: words too.
fn is_body_qp(name: &str) -> bool {
    let Some((body, column)) = name.strip_prefix('b').and_then(|r| r.split_once('_')) else {
        return false;
    };
    !body.is_empty() && body.bytes().all(|c| c.is_ascii_digit()) && TEXT_COLUMNS.contains(&column)
}

impl Table {
    /// Parses CSV text with a header row. `inf`, `-inf` and `NaN` are read as such; an
    /// unparsable number is an error naming its line and column.
    pub fn parse(text: &str) -> Result<Table, String> {
        let mut lines = text.lines();
        let header = lines.next().ok_or("the trace is empty")?;
        let all: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let is_text: Vec<bool> = all
            .iter()
            .map(|n| TEXT_COLUMNS.contains(&n.as_str()) || is_body_qp(n))
            .collect();
        let mut table = Table::default();
        for (n, &t) in all.iter().zip(&is_text) {
            if t {
                table.text.push((n.clone(), Vec::new()));
            } else {
                table.names.push(n.clone());
                table.cols.push(Vec::new());
            }
        }
        for (i, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != all.len() {
                return Err(format!(
                    "line {}: {} fields, the header has {}",
                    i + 2,
                    fields.len(),
                    all.len()
                ));
            }
            let (mut num, mut txt) = (0, 0);
            for (c, f) in fields.iter().enumerate() {
                if is_text[c] {
                    table.text[txt].1.push(f.trim().to_string());
                    txt += 1;
                } else {
                    let v: f64 = f.trim().parse().map_err(|_| {
                        format!("line {}, column `{}`: `{f}` is not a number", i + 2, all[c])
                    })?;
                    table.cols[num].push(v);
                    num += 1;
                }
            }
        }
        Ok(table)
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.cols.first().map_or(0, Vec::len)
    }

    /// A numeric column by name.
    pub fn col(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.cols[i].as_slice())
    }

    /// A text column by name.
    pub fn text(&self, name: &str) -> Option<&[String]> {
        self.text
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// A pose `(x, y, angle)` stored as `<prefix>_x, <prefix>_y, <prefix>_angle`.
    pub fn pose(&self, prefix: &str) -> Option<[&[f64]; 3]> {
        Some([
            self.col(&format!("{prefix}_x"))?,
            self.col(&format!("{prefix}_y"))?,
            self.col(&format!("{prefix}_angle"))?,
        ])
    }
}

/// A column, or a column of zeros when the trace lacks it.
pub fn or_zeros(c: Option<&[f64]>, n: usize) -> Vec<f64> {
    c.map_or_else(|| vec![0.0; n], <[f64]>::to_vec)
}

/// Something drawn at a pose: a true shape and where it was at every row.
#[derive(Clone, Debug)]
pub struct Mover {
    /// Label for legends.
    pub label: String,
    /// The true shape in its local frame.
    pub shape: ShapeSpec,
    /// Per-row `x`, `y`, angle.
    pub x: Vec<f64>,
    /// See `x`.
    pub y: Vec<f64>,
    /// See `x`.
    pub angle: Vec<f64>,
}

impl Mover {
    /// A mover whose pose is read from the trace's `[x, y, angle]` columns.
    pub(super) fn traced(label: String, shape: ShapeSpec, [x, y, a]: [&[f64]; 3]) -> Mover {
        Mover {
            label,
            shape,
            x: x.to_vec(),
            y: y.to_vec(),
            angle: a.to_vec(),
        }
    }

    /// Whether its pose changes over the run (a static obstacle is drawn once).
    pub fn moves(&self) -> bool {
        let moved = |v: &[f64]| {
            let first = v.first().copied().unwrap_or(0.0);
            v.iter().any(|a| (a - first).abs() > 1e-12)
        };
        moved(&self.x) || moved(&self.y) || moved(&self.angle)
    }
}

/// The file at `path` as text, or a read error naming it.
pub(super) fn read(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|e| ReportError::Read {
        path: path.to_path_buf(),
        message: format!("cannot read: {e}"),
    })
}

/// The trace's sample times: its `t` column, which must hold at least one row (`bad` words
/// the error as the trace's).
pub(super) fn sample_times(
    table: &Table,
    bad: impl Fn(String) -> ReportError,
) -> Result<Vec<f64>, ReportError> {
    let t = table
        .col("t")
        .ok_or_else(|| bad("no `t` column".into()))?
        .to_vec();
    if t.is_empty() {
        return Err(bad("the trace has no rows".into()));
    }
    Ok(t)
}

/// The row index at or just before time `t` among the sample times `times`.
pub(super) fn row_at(times: &[f64], t: f64) -> usize {
    times.partition_point(|&s| s <= t + 1e-9).saturating_sub(1)
}
