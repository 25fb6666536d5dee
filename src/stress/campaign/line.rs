//! One `episodes.jsonl` line per episode, and the summary row read back from it.

use crate::report::summary::Summary;
use crate::stress::sample::Outcome;
use crate::stress::stats::Row;
use crate::world::stress::Parameter;

fn number(v: f64) -> serde_json::Value {
    serde_json::Number::from_f64(v).map_or(serde_json::Value::Null, serde_json::Value::Number)
}

/// The summary an episode's line carries: none when it could not run, nor when its plant
/// failed (a plant error stays an error in the campaign; `run --episode` keeps its evidence).
fn kept_summary(o: &Outcome) -> Option<&Summary> {
    o.result
        .as_ref()
        .ok()
        .map(|r| &r.summary)
        .filter(|s| s.plant_error.is_none())
}

/// The summary row of episode `index`: what [`Row::parse`] reads back from its [`line()`].
pub fn row(index: u64, o: &Outcome) -> Row {
    Row::of(index, o.seed, !o.inadmissible.is_empty(), kept_summary(o))
}

/// One `episodes.jsonl` line (without its newline), as a JSON value: keys sorted.
pub fn line_value(params: &[Parameter], index: u64, o: &Outcome) -> serde_json::Value {
    let values: serde_json::Map<String, serde_json::Value> = params
        .iter()
        .zip(&o.values)
        .map(|(p, &v)| (p.name.clone(), number(v)))
        .collect();
    let (summary, error) = match &o.result {
        // A plant error stays an error in the campaign; `run --episode` keeps its evidence.
        Ok(r) if r.summary.plant_error.is_some() => (
            serde_json::Value::Null,
            serde_json::Value::String(r.summary.notes.last().cloned().unwrap_or_default()),
        ),
        Ok(r) => (
            serde_json::to_value(&r.summary).unwrap_or_default(),
            serde_json::Value::Null,
        ),
        Err(e) => (
            serde_json::Value::Null,
            serde_json::Value::String(e.to_string()),
        ),
    };
    serde_json::json!({
        "episode": index,
        "seed": o.seed,
        "params": values,
        "inadmissible": o.inadmissible,
        "error": error,
        "summary": summary,
    })
}

/// One `episodes.jsonl` line (without its newline).
pub fn line(params: &[Parameter], index: u64, o: &Outcome) -> String {
    line_value(params, index, o).to_string()
}
