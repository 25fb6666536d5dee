//! `vcz compare`: one world under each controller, judged alike (the paper's Table 1).

use super::{AppError, json};
use crate::sim::{self, RunOptions};
use crate::world::World;
use crate::world::bodies::Fleet;

/// One controller's row in `vcz compare` (in the spirit of the paper's Table 1).
#[derive(Debug, serde::Serialize)]
pub struct CompareRow {
    /// Controller name.
    pub controller: String,
    /// Its summary.
    pub summary: crate::Summary,
}

/// The controllers `vcz compare` runs, in its rows' order.
const KINDS: [sim::ControllerKind; 3] = [
    sim::ControllerKind::Vcz,
    sim::ControllerKind::CbfModel,
    sim::ControllerKind::Nominal,
];

/// One row per controller of [`KINDS`], each run by `run` under options that name it.
fn rows(
    limits: sim::Limits,
    run: impl Fn(&RunOptions) -> Result<crate::Summary, AppError>,
) -> Result<Vec<CompareRow>, AppError> {
    KINDS
        .into_iter()
        .map(|kind| {
            let options = RunOptions {
                controller: kind,
                limits,
                ..RunOptions::default()
            };
            Ok(CompareRow {
                controller: kind.name().to_string(),
                summary: run(&options)?,
            })
        })
        .collect()
}

/// Runs a world of several bodies with each controller (every body driven by that kind; the
/// baselines see no other body), within `limits`: the same rows as a one-body world's.
pub fn compare_fleet(fleet: &Fleet, limits: sim::Limits) -> Result<Vec<CompareRow>, AppError> {
    rows(limits, |options| super::run(fleet, options, None))
}

/// [`compare_fleet`] on a one-body world.
pub fn compare(world: &World, limits: sim::Limits) -> Result<Vec<CompareRow>, AppError> {
    compare_fleet(&Fleet::of_one(world.clone()), limits)
}

/// `compare`'s claim is the method's: the `vcz` row is certified.
pub fn compare_holds(rows: &[CompareRow]) -> bool {
    rows.iter()
        .find(|r| r.controller == sim::ControllerKind::Vcz.name())
        .is_some_and(|r| r.summary.certified())
}

/// `vcz compare --json`: the claim, the `vcz` row's verdict and guarantee, and every row.
pub fn compare_json(rows: &[CompareRow]) -> String {
    let code = json::claim_code(compare_holds(rows));
    let vcz = rows
        .iter()
        .find(|r| r.controller == sim::ControllerKind::Vcz.name());
    let fields = serde_json::json!({
        "verdict": vcz.map(|r| r.summary.verdict),
        "guarantee": vcz.map(|r| &r.summary.guarantee),
        "rows": rows,
    });
    json::object("compare", code, fields)
}

/// The first true touch (with an obstacle, or between two bodies, whichever came first),
/// else the first engine-only contact with its true gap, else why the run is not certified
/// (a missed target), in a few words.
fn first_contact(s: &crate::Summary) -> String {
    let c = &s.certificate;
    let pair = s.pairs.as_ref().and_then(|p| p.first_violation.as_ref());
    if let Some(p) = pair
        && c.first_violation.as_ref().is_none_or(|v| p.time < v.time)
    {
        format!(
            "bodies #{} and #{} at t = {:.3}",
            p.pair.0, p.pair.1, p.time
        )
    } else if let Some(v) = &c.first_violation {
        format!("obstacle #{} at t = {:.3}", v.obstacle, v.time)
    } else if let Some(e) = &c.first_engine_contact {
        format!(
            "engine only: obstacle #{} at t = {:.3}, true gap {:.1e}",
            e.obstacle, e.time, e.gap
        )
    } else if let Some(e) = s
        .pairs
        .as_ref()
        .and_then(|p| p.first_engine_contact.as_ref())
    {
        format!(
            "engine only: bodies #{} and #{} at t = {:.3}, true gap {:.1e}",
            e.pair.0, e.pair.1, e.time, e.gap
        )
    } else if c.completed && !c.reached {
        "none (missed the target)".into()
    } else {
        "none".into()
    }
}

/// The `vcz compare` table.
pub fn compare_table(world: &World, rows: &[CompareRow]) -> String {
    compare_table_of((&world.name, &world.description), rows)
}

/// The `vcz compare` table of a world named `name`, described by `description`.
pub fn compare_table_of((name, description): (&str, &str), rows: &[CompareRow]) -> String {
    let mut s = format!(
        "world {}: {}\n{:<10} {:<13} {:<24} {:>8} {:>10} {:>11} {:>9}  {}\n",
        name,
        description.lines().next().unwrap_or(""),
        "controller",
        "verdict",
        "guarantee",
        "reached",
        "final dist",
        "clearance",
        "max |F|",
        "first contact"
    );
    for r in rows {
        let x = &r.summary;
        let contact = first_contact(x);
        s.push_str(&format!(
            "{:<10} {:<13} {:<24} {:>8} {:>10.4} {:>11.4} {:>9.3}  {}\n",
            r.controller,
            x.verdict,
            x.guarantee.describe(),
            x.reached,
            x.final_distance,
            x.min_clearance,
            x.max_force,
            contact
        ));
    }
    s
}
