//! `--json`: one object on stdout that carries what the exit code says (README, Exit codes),
//! with the verdict, the guarantee, where results went and a campaign's counts; so a CI job
//! may read either and never parse the human table.

use super::exit;
use crate::Summary;
use serde_json::{Map, Value, json};
use std::path::{Path, PathBuf};

/// The exit code's name: `holds`, `fails`, `bad-input` or `interrupted`.
pub fn claim_name(code: u8) -> &'static str {
    match code {
        exit::HOLDS => "holds",
        exit::FAILS => "fails",
        exit::INTERRUPTED => "interrupted",
        _ => "bad-input",
    }
}

/// The exit code of a claim.
pub fn claim_code(holds: bool) -> u8 {
    if holds { exit::HOLDS } else { exit::FAILS }
}

/// `{"command", "claim", "exit", ...fields}` as pretty JSON.
pub fn object(command: &str, code: u8, fields: Value) -> String {
    let mut m = Map::new();
    m.insert("command".into(), command.into());
    m.insert("claim".into(), claim_name(code).into());
    m.insert("exit".into(), code.into());
    if let Value::Object(f) = fields {
        m.extend(f);
    }
    serde_json::to_string_pretty(&Value::Object(m)).unwrap_or_default()
}

/// Bad input or usage: nothing was judged.
pub fn error(command: &str, message: &str) -> String {
    object(command, exit::BAD_INPUT, json!({ "error": message }))
}

/// One run's fields: its verdict and guarantee, where it was written, and its summary.
pub fn run_fields(summary: &Summary, out: &Path, figures: &[PathBuf]) -> Value {
    json!({
        "verdict": summary.verdict,
        "guarantee": summary.guarantee,
        "plant_error": summary.plant_error.is_some(),
        "bodies": summary.body_count(),
        "out": out,
        "figures": figures,
        "run_id": summary.run_id,
        "summary": summary,
    })
}

/// `vcz run --json`: the exit code and the object.
pub fn run(summary: &Summary, out: &Path, figures: &[PathBuf]) -> (u8, String) {
    let code = claim_code(summary.certified());
    (code, object("run", code, run_fields(summary, out, figures)))
}
