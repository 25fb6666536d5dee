//! `vcz compare`: one world under each controller, judged alike (the paper's Table 1).

use super::{AppError, json, run_world};
use crate::sim::{self, RunOptions};
use crate::world::World;

/// One controller's row in `vcz compare` (in the spirit of the paper's Table 1).
#[derive(Debug, serde::Serialize)]
pub struct CompareRow {
    /// Controller name.
    pub controller: String,
    /// Its summary.
    pub summary: crate::Summary,
}

/// Runs the world with each controller, within `limits`.
pub fn compare(world: &World, limits: sim::Limits) -> Result<Vec<CompareRow>, AppError> {
    use crate::sim::ControllerKind;
    [
        ControllerKind::Vcz,
        ControllerKind::CbfModel,
        ControllerKind::Nominal,
    ]
    .into_iter()
    .map(|kind| {
        let options = RunOptions {
            controller: kind,
            limits,
            ..RunOptions::default()
        };
        run_world(world, &options).map(|r| CompareRow {
            controller: kind.name().to_string(),
            summary: r.summary,
        })
    })
    .collect()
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

/// The first true touch, else the first engine-only contact with its true gap, else why the
/// run is not certified (a missed target), in a few words.
fn first_contact(c: &crate::Certificate) -> String {
    if let Some(v) = &c.first_violation {
        format!("obstacle #{} at t = {:.3}", v.obstacle, v.time)
    } else if let Some(e) = &c.first_engine_contact {
        format!(
            "engine only: obstacle #{} at t = {:.3}, true gap {:.1e}",
            e.obstacle, e.time, e.gap
        )
    } else if c.completed && !c.reached {
        "none (missed the target)".into()
    } else {
        "none".into()
    }
}

/// The `vcz compare` table.
pub fn compare_table(world: &World, rows: &[CompareRow]) -> String {
    let mut s = format!(
        "world {}: {}\n{:<10} {:<13} {:<24} {:>8} {:>10} {:>11} {:>9}  {}\n",
        world.name,
        world.description.lines().next().unwrap_or(""),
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
        let contact = first_contact(&x.certificate);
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
