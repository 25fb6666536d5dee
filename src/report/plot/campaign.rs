//! Figures of a stress campaign, drawn from `DIR/episodes.jsonl` (and `DIR/campaign.json` for
//! the campaign's name and parameter order), each as PNG and SVG:
//!
//! - `clearance_histogram`: minimum clearance over episodes, stacked by verdict;
//! - `success_rate`: the certified fraction with its Wilson 95% interval (all episodes and the
//!   admissible ones), beside the count of each outcome;
//! - `clearance_scatter`: minimum clearance against the sampled parameter with the largest
//!   absolute Spearman rank correlation with it, colored by verdict.
//!
//! Episodes are sorted by index first (the campaign writes them in completion order), so the
//! figures, like the campaign summary, do not depend on thread timing. Episodes without a
//! finite clearance (errors, worlds without obstacles) and unreadable lines are skipped and
//! counted in the legends.

use super::render;
use super::style::{Entry, Key};
use crate::report::ReportError;
use crate::report::episode::Row;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod figures;
mod scatter;

pub use figures::{Histogram, SuccessRate};
pub use scatter::Scatter;

struct Episode {
    row: Row,
    params: BTreeMap<String, f64>,
}

impl Episode {
    fn clearance(&self) -> Option<f64> {
        self.row.clearance.filter(|c| c.is_finite())
    }
}

/// A campaign's episodes, read back for drawing.
pub struct CampaignData {
    notes: Vec<String>,
    parameters: Vec<String>,
    episodes: Vec<Episode>,
    unreadable: usize,
}

impl CampaignData {
    /// Reads `dir/episodes.jsonl` and, if present, `dir/campaign.json`.
    pub fn load(dir: &Path) -> Result<CampaignData, ReportError> {
        let path = dir.join("episodes.jsonl");
        let text = std::fs::read_to_string(&path).map_err(|e| ReportError::Read {
            path: path.clone(),
            message: format!("cannot read: {e}"),
        })?;
        let (mut episodes, mut unreadable) = (Vec::new(), 0);
        for line in text.lines().filter(|l| !l.trim().is_empty()) {
            let v = serde_json::from_str::<serde_json::Value>(line);
            let (Ok(row), Ok(v)) = (Row::parse(line), v) else {
                unreadable += 1;
                continue;
            };
            let params = v["params"].as_object().map_or_else(BTreeMap::new, |m| {
                let f = |x: &serde_json::Value| x.as_f64().unwrap_or(f64::NAN);
                m.iter().map(|(k, x)| (k.clone(), f(x))).collect()
            });
            episodes.push(Episode { row, params });
        }
        episodes.sort_by_key(|e| e.row.episode);
        episodes.dedup_by_key(|e| e.row.episode);
        let info: serde_json::Value = std::fs::read_to_string(dir.join("campaign.json"))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or_default();
        let c = &info["campaign"];
        let mut parameters: Vec<String> = c["parameters"].as_array().map_or_else(Vec::new, |a| {
            a.iter()
                .filter_map(|x| x.as_str().map(str::to_string))
                .collect()
        });
        for k in episodes.iter().flat_map(|e| e.params.keys()) {
            if !parameters.contains(k) {
                parameters.push(k.clone());
            }
        }
        let mut notes = Vec::new();
        if let (Some(n), Some(w)) = (c["name"].as_str(), c["world"].as_str()) {
            notes.push(format!("campaign: {n}"));
            notes.push(format!("world: {w}, seed {}", c["seed"]));
        }
        Ok(CampaignData {
            notes,
            parameters,
            episodes,
            unreadable,
        })
    }

    /// Plain legend rows: identity, episodes read, and what was skipped.
    fn entries(&self, plotted: usize) -> Vec<Entry> {
        let mut v: Vec<Entry> = self
            .notes
            .iter()
            .map(|n| Entry::new(Key::Note, n))
            .collect();
        let n = self.episodes.len();
        v.push(Entry::new(
            Key::Note,
            format!("episodes: {n}, plotted {plotted}"),
        ));
        v.push(Entry::new(
            Key::Note,
            format!("skipped (no finite clearance): {}", n - plotted),
        ));
        if self.unreadable > 0 {
            let u = self.unreadable;
            v.push(Entry::new(
                Key::Note,
                format!("unreadable lines skipped: {u}"),
            ));
        }
        v
    }
}

/// Draws the campaign figures of `dir` (a `vcz stress` output folder) and returns the files.
pub fn plot_campaign(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let data = CampaignData::load(dir)?;
    let mut out = render(dir, &Histogram(&data))?;
    out.extend(render(dir, &SuccessRate(&data))?);
    out.extend(render(dir, &Scatter(&data))?);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skips_errors_null_clearance_and_torn_lines() {
        let dir = std::env::temp_dir().join(format!("vcz-campaign-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let ok = |i: u64, c: &str, v: &str| {
            format!(
                r#"{{"episode":{i},"seed":1,"params":{{"a":{i}.5,"b":1.0}},"inadmissible":[],"error":null,"summary":{{"verdict":"{v}","reached":true,"min_clearance":{c},"max_zone_error":0.1,"max_velocity_error":0.0,"confinement_lost":false,"qp_failures":0,"slack_steps":0,"saturated_steps":0,"certificate":{{"first_violation":null}}}}}}"#
            )
        };
        let err = r#"{"episode":9,"seed":2,"params":{"a":null},"inadmissible":["x"],"error":"boom","summary":null}"#;
        let lines = [
            ok(3, "0.9", "certified"),
            ok(1, "0.2", "violated"),
            ok(2, "null", "inconclusive"),
        ];
        let text = format!(
            "{}\n{err}\n{}\n{}\n{{\"episode\":4,",
            lines[0], lines[1], lines[2]
        );
        std::fs::write(dir.join("episodes.jsonl"), text).unwrap();
        let files = plot_campaign(&dir).unwrap();
        assert_eq!(files.len(), 6);
        let svg = std::fs::read_to_string(dir.join("clearance_scatter.svg")).unwrap();
        assert!(svg.contains("skipped (no finite clearance): 2"), "{svg}");
        assert!(svg.contains("unreadable lines skipped: 1"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
