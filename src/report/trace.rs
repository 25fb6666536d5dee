//! The per-step trace: one row per sample from `t = 0` to `t = t_f` inclusive.
//!
//! Columns: `t,x1,x2,c1,c2,u1,u2,uc1,uc2,xi,slack,qp_status,qp_path,v1,v2,f1,f2,xi2,angle,spin,torque,qp_rows`,
//! then every obstacle's pose `o<j>_x,o<j>_y,o<j>_angle`, every debris body's pose
//! `p<k>_x,p<k>_y,p<k>_angle`, then the judge's signed distance `d<j>` and swept bound `s<j>`
//! per obstacle (`s<j>` bounds the step that ends at the row; the first row's is `inf`).
//! A world of several bodies has one such block of body columns per body, prefixed `b<i>_`,
//! and `b<i>_d<j>`, `b<i>_s<j>` per body ([`Layout`]). Floats are written in Rust's shortest
//! round-trip form, so re-reading gives the same bits.

use super::ReportError;
use crate::control::{QpPath, QpStatus};
use crate::world::Kinematics;
use nalgebra::Vector2;
use std::path::PathBuf;

mod memo;
mod pick;
use memo::{Memo, write_line_reusing};
pub use pick::Pick;

/// Which obstacles' `d<j>` and `s<j>` a trace gives at each row.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Distances {
    /// Every obstacle's, at every row.
    #[default]
    All,
    /// Only those the judge's broad phase did not prune over the step that ends at the row
    /// (within its margin, 0.5 m, or near a smallest value the certificate reports); `NaN`
    /// for the others, whose proof is the swept-ball gap. For big runs: a far obstacle costs
    /// the trace its pose and two short cells, and the judge no exact distance.
    Near,
}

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

/// One body's columns at one sample, by name: the loop fills the fields and only this module
/// knows the column order they are written in.
#[derive(Clone, Copy, Debug, Default)]
pub struct BodyRow {
    /// The body's true position `x`.
    pub position: Vector2<f64>,
    /// The zone centre `c`.
    pub zone_center: Vector2<f64>,
    /// The command `u` (NaN once confinement is lost).
    pub input: Vector2<f64>,
    /// The zone's velocity `u_c` (the QP's answer).
    pub zone_velocity: Vector2<f64>,
    /// The confinement barrier `xi`.
    pub xi1: f64,
    /// The reach slack.
    pub slack: f64,
    /// How the QP ended.
    pub qp_status: QpStatus,
    /// Which solver answered.
    pub qp_path: QpPath,
    /// The body's true velocity.
    pub velocity: Vector2<f64>,
    /// The force the actuator applied over the step that starts here (NaN at the last sample).
    pub force: Vector2<f64>,
    /// The velocity barrier `xi2`.
    pub xi2: f64,
    /// The body's true angle.
    pub angle: f64,
    /// The body's true spin.
    pub spin: f64,
    /// The commanded torque.
    pub torque: f64,
    /// Rows the QP kept.
    pub qp_rows: usize,
}

impl BodyRow {
    fn head(&self) -> [f64; 10] {
        [
            self.position.x,
            self.position.y,
            self.zone_center.x,
            self.zone_center.y,
            self.input.x,
            self.input.y,
            self.zone_velocity.x,
            self.zone_velocity.y,
            self.xi1,
            self.slack,
        ]
    }

    fn tail(&self) -> [f64; 9] {
        [
            self.velocity.x,
            self.velocity.y,
            self.force.x,
            self.force.y,
            self.xi2,
            self.angle,
            self.spin,
            self.torque,
            self.qp_rows as f64,
        ]
    }
}

/// One sample of a run: every body's columns, the obstacles' and debris' poses, and the
/// judge's distances and swept bounds (body-major: body 0's per obstacle, then body 1's).
#[derive(Clone, Copy, Debug)]
pub struct TraceRow<'a> {
    /// Sample time `t`.
    pub t: f64,
    /// Every body's columns, in file order.
    pub bodies: &'a [BodyRow],
    /// Every obstacle's true pose.
    pub obstacles: &'a [Kinematics],
    /// Every debris body's true pose.
    pub debris: &'a [Kinematics],
    /// The judge's signed distance from each body to each obstacle.
    pub distances: &'a [f64],
    /// The judge's swept bound per body and obstacle over the step that ends here.
    pub swept: &'a [f64],
    /// Per body and obstacle, whether the judge could not prove this sample or the step that
    /// ends here clear although its values are (not written to the CSV: a requirement's
    /// clearance signal reads it, `crate::requirement`).
    pub doubtful: &'a [bool],
}

/// Numeric columns of one body (`HEAD` but `t`, then `TAIL`).
const BODY_WIDTH: usize = HEAD.len() - 1 + TAIL.len();

impl TraceRow<'_> {
    /// Appends the numeric columns in header order (without `qp_status` and `qp_path`).
    pub fn extend_numeric(&self, out: &mut Vec<f64>) {
        out.push(self.t);
        for b in self.bodies {
            out.extend(b.head());
            out.extend(b.tail());
        }
        let poses = self.obstacles.iter().chain(self.debris);
        out.extend(poses.flat_map(|p| [p.position.x, p.position.y, p.angle]));
        out.extend_from_slice(self.distances);
        out.extend_from_slice(self.swept);
    }
}

/// The shape of a run's trace: how many bodies, obstacles and loose bodies it has.
///
/// One body's columns are unprefixed (`x1, x2, ...`, `d<j>`, `s<j>`); with several, each
/// body's carry `b<i>_` (`b0_x1, ..., b1_x1, ...`, `b0_d<j>`, ...), the obstacles' and
/// debris' poses staying shared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Controlled bodies (at least one).
    pub bodies: usize,
    /// Obstacles (poses, `d<j>` and `s<j>`).
    pub obstacles: usize,
    /// Debris bodies (poses).
    pub debris: usize,
}

impl Default for Layout {
    fn default() -> Layout {
        Layout {
            bodies: 1,
            obstacles: 0,
            debris: 0,
        }
    }
}

impl Layout {
    /// Number of numeric columns in a row.
    pub fn width(&self) -> usize {
        1 + BODY_WIDTH * self.bodies
            + 3 * (self.obstacles + self.debris)
            + 2 * self.bodies * self.obstacles
    }

    /// Body `i`'s column prefix: none for a one-body trace, else `b<i>_`.
    fn prefix(&self, i: usize) -> String {
        if self.bodies == 1 {
            String::new()
        } else {
            format!("b{i}_")
        }
    }

    /// The header names, in order.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["t".to_string()];
        for i in 0..self.bodies {
            let p = self.prefix(i);
            h.extend(HEAD[1..].iter().map(|s| format!("{p}{s}")));
            h.push(format!("{p}qp_status"));
            h.push(format!("{p}qp_path"));
            h.extend(TAIL.iter().map(|s| format!("{p}{s}")));
        }
        for j in 0..self.obstacles {
            h.extend([format!("o{j}_x"), format!("o{j}_y"), format!("o{j}_angle")]);
        }
        for k in 0..self.debris {
            h.extend([format!("p{k}_x"), format!("p{k}_y"), format!("p{k}_angle")]);
        }
        for i in 0..self.bodies {
            let p = self.prefix(i);
            h.extend((0..self.obstacles).map(|j| format!("{p}d{j}")));
        }
        for i in 0..self.bodies {
            let p = self.prefix(i);
            h.extend((0..self.obstacles).map(|j| format!("{p}s{j}")));
        }
        h
    }
}

/// Where a run's rows go as they are made: held in memory ([`Trace`]) or streamed as CSV
/// ([`CsvTrace`]), so a long horizon never needs memory in proportion to it.
pub trait TraceSink {
    /// Called once, before the first row, when the plant's shape is known; `rows` is the
    /// most rows the run can give (a hint, never an allocation size).
    fn begin(&mut self, layout: Layout, rows: usize) -> Result<(), ReportError>;
    /// Takes one row.
    fn record(&mut self, row: &TraceRow<'_>) -> Result<(), ReportError>;
}

/// Appends one CSV line: the numeric values with each body's `qp_status` and `qp_path` after
/// its [`HEAD`] columns, in Rust's shortest round-trip float form.
/// [`Trace::to_csv`]'s, formatting every cell: the reference that the streamed bytes of
/// [`CsvTrace`] (which copies repeats) are tested against (`tests/trace_stream.rs`).
fn write_line(out: &mut String, numeric: &[f64], qp: &[(QpStatus, QpPath)]) {
    let at = |c: usize| {
        let k = c.checked_sub(HEAD.len())?;
        (k % BODY_WIDTH == 0).then_some(k / BODY_WIDTH)
    };
    for (c, v) in numeric.iter().enumerate() {
        if let Some(&(status, path)) = at(c).and_then(|b| qp.get(b)) {
            out.push_str(status.as_str());
            out.push(',');
            out.push_str(path.as_str());
            out.push(',');
        }
        super::decimal::push_f64(out, *v);
        if c + 1 < numeric.len() {
            out.push(',');
        }
    }
    out.push('\n');
}

/// The header line.
fn write_header(out: &mut String, layout: &Layout) {
    out.push_str(&layout.header().join(","));
    out.push('\n');
}

/// A trace streamed as CSV to any writer, one line per row: it holds one row, never the run.
/// The bytes are those of [`Trace::to_csv`] for the same rows.
pub struct CsvTrace<W: std::io::Write> {
    out: W,
    label: PathBuf,
    line: String,
    values: Vec<f64>,
    qp: Vec<(QpStatus, QpPath)>,
    rows: usize,
    memo: Memo,
    /// Only these obstacles' columns (`None`: every obstacle's).
    pick: Option<Pick>,
}

impl<W: std::io::Write> CsvTrace<W> {
    /// A CSV trace into `out`; `label` names it in errors.
    pub fn new(out: W, label: impl Into<PathBuf>) -> CsvTrace<W> {
        CsvTrace {
            out,
            label: label.into(),
            line: String::new(),
            values: Vec::new(),
            qp: Vec::new(),
            rows: 0,
            memo: Memo::default(),
            pick: None,
        }
    }

    /// The same trace with only `pick`'s obstacles' columns (`None`: all, the default bytes).
    pub fn with_pick(mut self, pick: Option<Pick>) -> CsvTrace<W> {
        self.pick = pick;
        self
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Rows held in memory: none (the sink keeps only the line it is writing).
    pub fn retained_rows(&self) -> usize {
        0
    }

    fn emit(&mut self) -> Result<(), ReportError> {
        let r = self.out.write_all(self.line.as_bytes());
        self.line.clear();
        r.map_err(|source| ReportError::Io {
            path: self.label.clone(),
            source,
        })
    }

    /// Flushes and hands back the writer.
    pub fn finish(mut self) -> Result<W, ReportError> {
        self.out.flush().map_err(|source| ReportError::Io {
            path: self.label.clone(),
            source,
        })?;
        Ok(self.out)
    }
}

impl<W: std::io::Write> TraceSink for CsvTrace<W> {
    fn begin(&mut self, layout: Layout, _rows: usize) -> Result<(), ReportError> {
        self.values = Vec::with_capacity(layout.width());
        self.memo = Memo::default();
        match &self.pick {
            None => write_header(&mut self.line, &layout),
            Some(p) => {
                self.line.push_str(&p.header(&layout).join(","));
                self.line.push('\n');
            }
        }
        self.emit()
    }

    fn record(&mut self, row: &TraceRow<'_>) -> Result<(), ReportError> {
        self.values.clear();
        match &self.pick {
            None => row.extend_numeric(&mut self.values),
            Some(p) => p.extend_numeric(row, &mut self.values),
        }
        self.qp.clear();
        self.qp
            .extend(row.bodies.iter().map(|b| (b.qp_status, b.qp_path)));
        write_line_reusing(&mut self.line, &self.values, &self.qp, &mut self.memo);
        self.rows += 1;
        // The line written is the next row's memo; the memo's old text is the next line.
        let r = self.out.write_all(self.line.as_bytes());
        std::mem::swap(&mut self.line, &mut self.memo.line);
        self.line.clear();
        r.map_err(|source| ReportError::Io {
            path: self.label.clone(),
            source,
        })
    }
}

/// A trace held in memory as a flat table.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    layout: Layout,
    width: usize,
    values: Vec<f64>,
    /// Each row's `(qp_status, qp_path)` per body, row-major.
    qp: Vec<(QpStatus, QpPath)>,
}

impl Trace {
    /// An empty one-body trace for `obstacles` obstacles and `debris` loose bodies, expecting
    /// `rows` rows. It reserves at most [`INITIAL_ROWS`] of them and grows as rows come: a run
    /// may stop early, and a horizon must never turn into one huge allocation up front.
    pub fn new(obstacles: usize, debris: usize, rows: usize) -> Trace {
        Trace::with_layout(
            Layout {
                bodies: 1,
                obstacles,
                debris,
            },
            rows,
        )
    }

    /// An empty trace of `layout`'s columns, expecting `rows` rows (as [`Trace::new`]).
    pub fn with_layout(layout: Layout, rows: usize) -> Trace {
        let width = layout.width();
        let rows = rows.min(INITIAL_ROWS);
        Trace {
            layout,
            width,
            values: Vec::with_capacity(rows.saturating_mul(width)),
            qp: Vec::with_capacity(rows.saturating_mul(layout.bodies)),
        }
    }

    /// Rows reserved now (the rest grows as pushed).
    pub fn capacity(&self) -> usize {
        self.qp.capacity() / self.layout.bodies.max(1)
    }

    /// The trace's shape.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// The header names, in order.
    pub fn header(&self) -> Vec<String> {
        self.layout().header()
    }

    /// Appends a one-body row: `numeric` holds every numeric column in header order (without
    /// `qp_status` and `qp_path`); its length must be the trace's width.
    pub fn push(&mut self, numeric: &[f64], status: QpStatus, path: QpPath) {
        debug_assert_eq!(numeric.len(), self.width);
        debug_assert_eq!(self.layout.bodies, 1);
        self.values.extend_from_slice(numeric);
        self.qp.push((status, path));
    }

    /// Number of numeric columns in a row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.values.len() / self.width.max(1)
    }

    /// Whether no row was pushed.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Row `i`'s numeric values.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.width..(i + 1) * self.width]
    }

    /// Row `i`'s QP status (body 0's).
    pub fn status(&self, i: usize) -> QpStatus {
        self.qp[i * self.layout.bodies].0
    }

    /// Row `i`'s QP path (body 0's).
    pub fn path(&self, i: usize) -> QpPath {
        self.qp[i * self.layout.bodies].1
    }

    /// The CSV text.
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(self.values.len() * 12);
        write_header(&mut out, &self.layout());
        let n = self.layout.bodies;
        for i in 0..self.len() {
            write_line(&mut out, self.row(i), &self.qp[i * n..(i + 1) * n]);
        }
        out
    }
}

impl TraceSink for Trace {
    /// Starts over with `layout`'s columns.
    fn begin(&mut self, layout: Layout, rows: usize) -> Result<(), ReportError> {
        *self = Trace::with_layout(layout, rows);
        Ok(())
    }

    fn record(&mut self, row: &TraceRow<'_>) -> Result<(), ReportError> {
        row.extend_numeric(&mut self.values);
        debug_assert_eq!(self.values.len(), (self.len()) * self.width);
        self.qp
            .extend(row.bodies.iter().map(|b| (b.qp_status, b.qp_path)));
        Ok(())
    }
}
