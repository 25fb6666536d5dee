//! What the multi-body figures and replay page read from a run folder: the fleet's world, its
//! trace (`b{i}_*` per body, `o{j}_*` per obstacle) and its summary (read leniently, as JSON).

use super::super::data::{self, Mover, Table, read, sample_times};
use crate::report::ReportError;
use crate::report::set;
use crate::world::Schedule;
use crate::world::bodies::Fleet;
use crate::world::shape::ShapeSpec;
use std::path::{Path, PathBuf};

/// One body's traced run.
#[derive(Clone, Debug)]
pub struct BodyTrack {
    /// Its label (`name`, or `#i`).
    pub label: String,
    /// Its true shape (`None`: a point).
    pub shape: Option<ShapeSpec>,
    /// Its reach about the reference point.
    pub reach: f64,
    /// Its schedule (zone radius, reach radii).
    pub schedule: Schedule,
    /// Target centre and radius.
    pub target: ((f64, f64), f64),
    /// Per-row pose.
    pub x: Vec<f64>,
    /// See `x`.
    pub y: Vec<f64>,
    /// See `x`.
    pub angle: Vec<f64>,
    /// Per-row zone centre.
    pub cx: Vec<f64>,
    /// See `cx`.
    pub cy: Vec<f64>,
}

/// A multi-body run folder, loaded.
#[derive(Clone, Debug)]
pub struct FleetData {
    /// The run folder.
    pub dir: PathBuf,
    /// The world, from the folder's `world.toml`.
    pub fleet: Fleet,
    /// `summary.json` as JSON (verdict, worst pair), if it parses.
    pub summary: Option<serde_json::Value>,
    /// Sample times.
    pub t: Vec<f64>,
    /// The bodies in world order.
    pub bodies: Vec<BodyTrack>,
    /// The shared obstacles in world order, with their traced poses.
    pub obstacles: Vec<Mover>,
}

/// Whether the run folder `dir` holds a multi-body world (`[[bodies]]` in its `world.toml`).
pub fn is_fleet_dir(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("world.toml"))
        .is_ok_and(|text| crate::world::bodies::has_bodies_key(&text))
}

impl FleetData {
    /// Reads `dir/trace.csv`, `dir/world.toml` and `dir/summary.json` of one whole set (the
    /// manifest is checked as for a single-body run).
    pub fn load(dir: &Path) -> Result<FleetData, ReportError> {
        set::verify(dir, &["trace.csv", "world.toml", "summary.json"])?;
        let world_path = dir.join("world.toml");
        let fleet =
            Fleet::parse(&read(&world_path)?, &world_path).map_err(|e| ReportError::Read {
                path: world_path.clone(),
                message: e.to_string(),
            })?;
        let trace_path = dir.join("trace.csv");
        let bad = |message: String| ReportError::Read {
            path: trace_path.clone(),
            message,
        };
        let table = Table::parse(&read(&trace_path)?).map_err(bad)?;
        let t = sample_times(&table, bad)?;
        let column = |name: String| -> Result<Vec<f64>, ReportError> {
            table
                .col(&name)
                .map(<[f64]>::to_vec)
                .ok_or_else(|| bad(format!("no `{name}` column")))
        };
        let mut bodies = Vec::with_capacity(fleet.bodies.len());
        for (i, (w, label)) in fleet.bodies.iter().zip(&fleet.labels).enumerate() {
            let c = w.target_center();
            bodies.push(BodyTrack {
                label: label.clone(),
                shape: w.body_shape(),
                reach: w.body_radius(),
                schedule: w.schedule(),
                target: ((c.x, c.y), w.target.radius.0),
                x: column(format!("b{i}_x1"))?,
                y: column(format!("b{i}_x2"))?,
                angle: column(format!("b{i}_angle"))?,
                cx: column(format!("b{i}_c1"))?,
                cy: column(format!("b{i}_c2"))?,
            });
        }
        let mut obstacles = Vec::new();
        for (j, o) in fleet.obstacles().iter().enumerate() {
            let pose = table
                .pose(&format!("o{j}"))
                .ok_or_else(|| bad(format!("no pose columns for obstacle o{j}")))?;
            obstacles.push(Mover::traced(o.label(j), o.shape.clone(), pose));
        }
        let summary = read(&dir.join("summary.json"))
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok());
        Ok(FleetData {
            dir: dir.to_path_buf(),
            fleet,
            summary,
            t,
            bodies,
            obstacles,
        })
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.t.len()
    }

    /// The row index at or just before time `t`.
    pub fn row_at(&self, t: f64) -> usize {
        data::row_at(&self.t, t)
    }

    /// The summary's overall verdict and worst pair, in words, for legends.
    pub fn notes(&self) -> Vec<String> {
        let Some(s) = &self.summary else {
            return Vec::new();
        };
        let mut out = Vec::new();
        if let Some(v) = s.get("verdict").and_then(|v| v.as_str()) {
            out.push(format!("verdict: {v}"));
        }
        let pair = s
            .pointer("/pairs/min_clearance_pair")
            .and_then(|p| p.as_array())
            .and_then(|p| Some((p.first()?.as_u64()?, p.get(1)?.as_u64()?)));
        let label = |k: u64| {
            s.pointer(&format!("/bodies/{k}/label"))
                .and_then(|v| v.as_str())
                .unwrap_or("?")
                .to_string()
        };
        let clearance = s.pointer("/pairs/min_clearance").and_then(|c| c.as_f64());
        let time = s
            .pointer("/pairs/min_clearance_time")
            .and_then(|c| c.as_f64());
        if let (Some((i, j)), Some(c), Some(t)) = (pair, clearance, time) {
            out.push(format!(
                "worst pair {} & {}: {c:.3} m at t = {t:.2} s",
                label(i),
                label(j)
            ));
        }
        let margin = s.pointer("/pairs/prune_margin").and_then(|m| m.as_f64());
        if let (Some(m), true) = (margin, pair.is_none() && self.bodies.len() >= 2) {
            out.push(format!(
                "no two bodies came within {m} m (the pair judge's margin)"
            ));
        }
        if let Some(v) = s.pointer("/pairs/first_violation").filter(|v| !v.is_null()) {
            let pair = v.get("pair").and_then(|p| p.as_array());
            let idx = |k: usize| {
                pair.and_then(|p| p.get(k))
                    .and_then(|x| x.as_u64())
                    .map_or("?".to_string(), |x| x.to_string())
            };
            let t = v.get("time").and_then(|t| t.as_f64()).unwrap_or(f64::NAN);
            out.push(format!(
                "bodies #{} and #{} touched at t = {t:.3} s",
                idx(0),
                idx(1)
            ));
        }
        out
    }
}
