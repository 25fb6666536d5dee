//! A finished run of N bodies read back from its folder, for the figures and the replay page.
//!
//! N comes from the trace's columns (unprefixed `x1`: one body; `b0_x1, b1_x1, ...`: one
//! per prefix), never from sniffing the world file, and each body's geometry from the folder's
//! `world.toml`. Everything after the load loops over [`RunData::bodies`]: one body is N = 1.

use super::data::{Mover, Table, or_zeros, read, row_at, sample_times};
use crate::control::barrier::ReachSchedule;
use crate::report::summary::Summary;
use crate::report::{ReportError, set};
use crate::world::bodies::{Communication, Fleet};
use crate::world::{PlantSpec, Schedule, World};
use std::path::{Path, PathBuf};

/// One body's traced run: its own world (plant, target, controller; the shared rest) and the
/// rows of its pose and zone centre.
#[derive(Clone, Debug)]
pub struct BodyTrack {
    /// Its label (`name`, or `#i`).
    pub label: String,
    /// Its world: its plant, target and controller, and the shared time and obstacles.
    pub world: World,
    /// Its derived schedule (`r_c`, `r_r0`, `r_rf`), computed once.
    pub schedule: Schedule,
    /// Its column prefix in the trace: none for one body, else `b<i>_`.
    prefix: String,
    /// Per-row reference point.
    pub x: Vec<f64>,
    /// See `x`.
    pub y: Vec<f64>,
    /// Per-row angle (zeros for a point).
    pub angle: Vec<f64>,
    /// Per-row zone centre.
    pub cx: Vec<f64>,
    /// See `cx`.
    pub cy: Vec<f64>,
}

impl BodyTrack {
    /// The trace column `name` of this body (`xi`, `d0`, ...), if the trace has it.
    pub fn col<'a>(&self, table: &'a Table, name: &str) -> Option<&'a [f64]> {
        table.col(&format!("{}{name}", self.prefix))
    }

    /// The target's centre and radius.
    pub fn target(&self) -> ((f64, f64), f64) {
        let c = self.world.target_center();
        ((c.x, c.y), self.world.target.radius.0)
    }

    /// The reach ball's radius `r_r(t)`, from the controller's own [`ReachSchedule`].
    pub fn reach_radius(&self, t: f64) -> f64 {
        ReachSchedule {
            start: self.schedule.reach_start,
            end: self.schedule.reach_end,
            horizon: self.world.horizon.0,
        }
        .radius(t)
    }

    /// The force limit of a rigid plant's actuator, if it has one.
    pub fn force_limit(&self) -> Option<f64> {
        match &self.world.plant {
            PlantSpec::Rigid(r) => r.actuator.force_limit.map(|p| p.0),
            PlantSpec::Ode(_) => None,
        }
    }
}

/// Everything the figures and the replay page read from a run folder.
#[derive(Clone, Debug)]
pub struct RunData {
    /// The run folder.
    pub dir: PathBuf,
    /// The world's name.
    pub name: String,
    /// The shared horizon `t_f`.
    pub horizon: f64,
    /// What the bodies know of each other's zones (several bodies only).
    pub communication: Option<Communication>,
    /// `summary.json` (checked to be of this run and of this trace).
    pub summary: Option<Summary>,
    /// The trace.
    pub table: Table,
    /// Sample times.
    pub t: Vec<f64>,
    /// The bodies in world order (at least one).
    pub bodies: Vec<BodyTrack>,
    /// Obstacles in world order, with their traced poses.
    pub obstacles: Vec<Mover>,
    /// Debris bodies (rigid one-body worlds), with their traced poses.
    pub debris: Vec<Mover>,
}

/// The number of bodies a trace holds: one if it has unprefixed `x1`, else as many as its
/// consecutive `b<i>_x1` columns.
fn bodies_in(table: &Table) -> usize {
    if table.col("x1").is_some() {
        return 1;
    }
    (0..)
        .take_while(|i| table.col(&format!("b{i}_x1")).is_some())
        .count()
}

/// The folder's world as its bodies' worlds, labels and communication model (one world type
/// for any number of bodies, [`Fleet::parse`]), checked to have the trace's `n` bodies.
fn bodies_of(path: &Path, n: usize) -> Result<(Vec<World>, Vec<String>, Communication), String> {
    let text = read(path).map_err(|e| e.to_string())?;
    let f = Fleet::parse(&text, path).map_err(|e| e.to_string())?;
    if f.bodies.len() != n {
        return Err(format!(
            "has {} bodies, the trace {n}: the folder mixes runs; rerun",
            f.bodies.len()
        ));
    }
    Ok((f.bodies, f.labels, f.communication))
}

/// `dir/summary.json`, checked to be of run `run_id` and of a trace with `rows` rows.
fn whole_summary(dir: &Path, run_id: &str, rows: usize) -> Result<Summary, ReportError> {
    let path = dir.join("summary.json");
    let bad = |message: String| ReportError::Read {
        path: path.clone(),
        message,
    };
    let summary: Summary =
        serde_json::from_str(&read(&path)?).map_err(|e| bad(format!("not a run summary: {e}")))?;
    let stamp = summary.run_id.as_deref();
    if stamp != Some(run_id) {
        return Err(bad(format!(
            "is of run {}, the folder's manifest of run {run_id}: the folder mixes runs; rerun",
            stamp.unwrap_or("(none)")
        )));
    }
    if summary.steps.checked_add(1) != Some(rows) {
        return Err(bad(format!(
            "says {} steps, so {} trace rows, but trace.csv has {rows}: the trace is cut; rerun",
            summary.steps,
            summary.steps.saturating_add(1),
        )));
    }
    Ok(summary)
}

/// Obstacle `j`'s poses: traced, or (an older trace without poses) from its motion law.
fn obstacle(table: &Table, t: &[f64], world: &World, j: usize) -> Mover {
    let o = &world.obstacles[j];
    match table.pose(&format!("o{j}")) {
        Some(pose) => Mover::traced(o.label(j), o.shape.clone(), pose),
        None => {
            let k: Vec<_> = t.iter().map(|&s| o.kinematics(s)).collect();
            Mover {
                label: o.label(j),
                shape: o.shape.clone(),
                x: k.iter().map(|k| k.position.x).collect(),
                y: k.iter().map(|k| k.position.y).collect(),
                angle: k.iter().map(|k| k.angle).collect(),
            }
        }
    }
}

/// The debris of a rigid world, placed by their centroid (as the engine places them).
fn debris(table: &Table, world: &World) -> Vec<Mover> {
    let PlantSpec::Rigid(r) = &world.plant else {
        return Vec::new();
    };
    let traced = r.debris.iter().enumerate().filter_map(|(k, d)| {
        let pose = table.pose(&format!("p{k}"))?;
        Some(Mover::traced(
            format!("debris #{k}"),
            d.shape.centered(),
            pose,
        ))
    });
    traced.collect()
}

impl RunData {
    /// Reads `dir/trace.csv`, `dir/world.toml` and `dir/summary.json`, refusing a folder
    /// that is not one whole set: a file that is not the one its `manifest.json` lists, a
    /// summary of another run, a trace with other than `steps + 1` rows, or a world with
    /// other than the trace's number of bodies.
    pub fn load(dir: &Path) -> Result<RunData, ReportError> {
        let manifest = set::verify(dir, &["trace.csv", "world.toml", "summary.json"])?;
        let trace_path = dir.join("trace.csv");
        let bad = |message: String| ReportError::Read {
            path: trace_path.clone(),
            message,
        };
        let table = Table::parse(&read(&trace_path)?).map_err(bad)?;
        let t = sample_times(&table, bad)?;
        let n = bodies_in(&table);
        if n == 0 {
            return Err(bad("no `x1` (or `b0_x1`) column".into()));
        }
        let world_path = dir.join("world.toml");
        let (worlds, labels, comm) =
            bodies_of(&world_path, n).map_err(|message| ReportError::Read {
                path: world_path.clone(),
                message,
            })?;
        let summary = whole_summary(dir, &manifest.run_id, table.rows())?;
        let first = worlds[0].clone();
        let mut bodies = Vec::with_capacity(n);
        for (i, (world, label)) in worlds.into_iter().zip(labels).enumerate() {
            let prefix = if n == 1 {
                String::new()
            } else {
                format!("b{i}_")
            };
            let col = |c: &str| or_zeros(table.col(&format!("{prefix}{c}")), t.len());
            bodies.push(BodyTrack {
                label,
                schedule: world.schedule(),
                x: col("x1"),
                y: col("x2"),
                angle: col("angle"),
                cx: col("c1"),
                cy: col("c2"),
                world,
                prefix,
            });
        }
        let obstacles = (0..first.obstacles.len())
            .map(|j| obstacle(&table, &t, &first, j))
            .collect();
        Ok(RunData {
            dir: dir.to_path_buf(),
            name: first.name.clone(),
            horizon: first.horizon.0,
            communication: (n > 1).then_some(comm),
            summary: Some(summary),
            debris: debris(&table, &first),
            table,
            t,
            bodies,
            obstacles,
        })
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.t.len()
    }

    /// Body `i`'s trace column `name`, or zeros when the trace lacks it.
    pub fn col(&self, i: usize, name: &str) -> Vec<f64> {
        or_zeros(self.bodies[i].col(&self.table, name), self.rows())
    }

    /// Whether the plants are force-driven (rigid) rather than the paper's first-order ones.
    pub fn is_rigid(&self) -> bool {
        matches!(self.bodies[0].world.plant, PlantSpec::Rigid(_))
    }

    /// The row index at or just before time `t`.
    pub fn row_at(&self, t: f64) -> usize {
        row_at(&self.t, t)
    }

    /// What joins the bodies, in words for legends: the communication model, the closest
    /// pair and any touch between bodies (nothing for one body).
    pub fn pair_notes(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(c) = self.communication {
            out.push(format!("communication {}", c.name()));
        }
        let Some(p) = self.summary.as_ref().and_then(|s| s.pairs.as_ref()) else {
            return out;
        };
        let label = |k: usize| self.bodies.get(k).map_or("?", |b| b.label.as_str());
        match p.min_clearance_pair {
            Some((i, j)) => out.push(format!(
                "worst pair {} & {}: {:.3} m at t = {:.2} s",
                label(i),
                label(j),
                p.min_clearance,
                p.min_clearance_time
            )),
            None if self.bodies.len() >= 2 => out.push(format!(
                "no two bodies came within {} m (the pair judge's margin)",
                p.prune_margin
            )),
            None => {}
        }
        if let Some(v) = &p.first_violation {
            out.push(format!(
                "bodies {} and {} touched at t = {:.3} s",
                label(v.pair.0),
                label(v.pair.1),
                v.time
            ));
        }
        out
    }
}
