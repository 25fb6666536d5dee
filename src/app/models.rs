//! `vcz compare --obstacles ball,shape`: one world run with each obstacle model through the same
//! judge, with what the two models cost and buy (time to reach, path length, true clearance,
//! QP rows and controller time per step).

use super::AppError;
use crate::control::{Action, Controller, Observation};
use crate::sim::{self, RunOptions};
use crate::world::{ObstacleModel, World};
use std::time::{Duration, Instant};

/// One obstacle model's row.
#[derive(Debug, serde::Serialize)]
pub struct ModelRow {
    /// `ball` or `shape`.
    pub model: &'static str,
    /// First sample with the reference point inside the target, if any.
    pub time_to_reach: Option<f64>,
    /// Length of the body's path, m.
    pub path_length: f64,
    /// Mean QP rows per solved sample.
    pub qp_rows_mean: Option<f64>,
    /// Mean wall-clock time of one control step (QP and confinement law), microseconds.
    pub control_us_per_step: f64,
    /// The run's summary (verdict, guarantee, minimum true clearance).
    pub summary: crate::Summary,
}

/// Times every `act` of the controller it wraps (the clock is outside the controller).
struct Timed<'a> {
    inner: &'a mut dyn Controller,
    spent: Duration,
    calls: u32,
}

impl Controller for Timed<'_> {
    fn act(&mut self, obs: &Observation) -> Action {
        let start = Instant::now();
        let a = self.inner.act(obs);
        self.spent += start.elapsed();
        self.calls += 1;
        a
    }

    fn carries_guarantee(&self) -> bool {
        self.inner.carries_guarantee()
    }
}

/// Runs `world` with the VCZ controller under each of `models`, within `limits`.
pub fn compare_models(
    world: &World,
    models: &[ObstacleModel],
    limits: sim::Limits,
) -> Result<Vec<ModelRow>, AppError> {
    models
        .iter()
        .map(|&m| {
            let mut w = world.clone();
            w.controller.obstacles = m;
            model_row(&w, limits).map_err(|source| AppError::Sim {
                path: world.source.clone(),
                source,
            })
        })
        .collect()
}

fn model_row(w: &World, limits: sim::Limits) -> Result<ModelRow, sim::SimError> {
    let options = RunOptions {
        record_trace: true,
        limits,
        ..RunOptions::default()
    };
    let mut inner = sim::controller(w, sim::ControllerKind::Vcz)?;
    let mut timed = Timed {
        inner: inner.as_mut(),
        spent: Duration::ZERO,
        calls: 0,
    };
    let r = sim::run_with(w, &mut timed, "vcz", &options)?;
    let (b, rr) = (w.target_center(), w.target.radius.0);
    let (mut time_to_reach, mut path_length) = (None, 0.0);
    if let Some(tr) = &r.trace {
        for i in 0..tr.len() {
            let row = tr.row(i);
            let (t, x, y) = (row[0], row[1], row[2]);
            if time_to_reach.is_none() && (x - b.x).hypot(y - b.y) <= rr {
                time_to_reach = Some(t);
            }
            if i > 0 {
                let prev = tr.row(i - 1);
                path_length += (x - prev[1]).hypot(y - prev[2]);
            }
        }
    }
    Ok(ModelRow {
        model: w.controller.obstacles.name(),
        time_to_reach,
        path_length,
        qp_rows_mean: r.summary.qp_rows.mean,
        control_us_per_step: timed.spent.as_secs_f64() * 1e6 / f64::from(timed.calls.max(1)),
        summary: r.summary,
    })
}

/// The model comparison as a table.
pub fn models_table(world: &World, rows: &[ModelRow]) -> String {
    let mut s = format!(
        "world {}: the VCZ controller with each obstacle model, one judge\n\
         {:<6} {:<13} {:<24} {:>8} {:>9} {:>10} {:>8} {:>9}\n",
        world.name,
        "model",
        "verdict",
        "guarantee",
        "reach t",
        "path m",
        "clearance",
        "QP rows",
        "us/step"
    );
    for r in rows {
        let x = &r.summary;
        s.push_str(&format!(
            "{:<6} {:<13} {:<24} {:>8} {:>9.2} {:>10.4} {:>8} {:>9.1}\n",
            r.model,
            x.verdict,
            x.guarantee.describe(),
            r.time_to_reach
                .map_or_else(|| "never".to_string(), |t| format!("{t:.2}")),
            r.path_length,
            x.min_clearance,
            r.qp_rows_mean
                .map_or_else(|| "-".to_string(), |m| format!("{m:.1}")),
            r.control_us_per_step
        ));
    }
    s
}
