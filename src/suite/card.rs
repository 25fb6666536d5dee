//! The score card: per benchmark ID the certified fraction with its Wilson interval, the
//! fraction that reached on time, the smallest certified clearance, collisions and mean peak
//! control effort; one headline score; as JSON, Markdown and JUnit. Every number comes from
//! the campaigns' `episodes.jsonl` lines, read in episode order, so the card's bytes depend on
//! the suite, the controller and the build only (never on `--jobs`, shards or the machine);
//! CPU per step is [`Timing`], written apart.

use super::{Benchmark, Suite, SuiteError};
use crate::report::junit::escape;
use crate::report::write_atomic;
use crate::stress::campaign::Report;
use crate::stress::stats::Rate;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// One benchmark ID's scores.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct IdScore {
    /// The benchmark ID.
    pub id: String,
    /// Episodes scored.
    pub episodes: u64,
    /// Episodes certified: admissible, the judge's verdict `certified` and no promise of the
    /// controller broken (guarantee intact, or none for a controller that makes none).
    pub certified: Rate,
    /// Episodes that reached the target by `t_f`.
    pub reached_on_time: Rate,
    /// The smallest clearance over the certified episodes (m).
    pub min_certified_clearance: Option<f64>,
    /// Episodes in which a body touched an obstacle or another body.
    pub collisions: u64,
    /// The mean over episodes of the peak control magnitude commanded (`max_control`).
    pub mean_peak_control: Option<f64>,
}

/// What one line says, for the card.
struct Line {
    episode: u64,
    certified: bool,
    reached: bool,
    clearance: Option<f64>,
    peak: Option<f64>,
}

fn line(text: &str) -> Option<Line> {
    let v: serde_json::Value = serde_json::from_str(text).ok()?;
    let episode = v["episode"].as_u64()?;
    let s = &v["summary"];
    let admissible = v["inadmissible"].as_array().is_none_or(Vec::is_empty);
    let certified = admissible
        && s["verdict"] == "certified"
        && s["guarantee"]["status"] != "void"
        && s["plant_error"].is_null();
    Some(Line {
        episode,
        certified,
        reached: s["reached"].as_bool().unwrap_or(false),
        clearance: s["min_clearance"].as_f64(),
        peak: s["max_control"].as_f64(),
    })
}

impl IdScore {
    /// The scores of benchmark `b`'s campaign in `dir`, whose report is `report` (its
    /// collisions count body–body touches too).
    pub fn read(b: &Benchmark, dir: &Path, report: &Report) -> Result<IdScore, SuiteError> {
        let path = dir.join(crate::stress::folder::EPISODES);
        let text = std::fs::read_to_string(&path).map_err(|source| SuiteError::Io {
            path: path.clone(),
            source,
        })?;
        let mut lines: Vec<Line> = text.lines().filter_map(line).collect();
        lines.sort_by_key(|l| l.episode);
        let n = lines.len() as u64;
        let count = |f: &dyn Fn(&Line) -> bool| lines.iter().filter(|l| f(l)).count() as u64;
        let min_certified_clearance = lines
            .iter()
            .filter(|l| l.certified)
            .filter_map(|l| l.clearance)
            .reduce(f64::min);
        let peaks: Vec<f64> = lines.iter().filter_map(|l| l.peak).collect();
        let mean_peak_control =
            (!peaks.is_empty()).then(|| peaks.iter().sum::<f64>() / peaks.len() as f64);
        Ok(IdScore {
            id: b.id.clone(),
            episodes: n,
            certified: Rate::new(count(&|l| l.certified), n),
            reached_on_time: Rate::new(count(&|l| l.reached), n),
            min_certified_clearance,
            collisions: report.stats.counts.collided,
            mean_peak_control,
        })
    }
}

/// The score card (`card.json`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Card {
    /// The suite version.
    pub suite: String,
    /// The controller scored.
    pub controller: String,
    /// The `vcz` version that ran it.
    pub build: String,
    /// Only the `--quick` subset.
    pub quick: bool,
    /// The headline: the mean over IDs of the certified fraction, in percent (README, "The
    /// benchmark suite").
    pub score: f64,
    /// IDs every episode of which was certified.
    pub ids_all_certified: u64,
    /// Per ID, in manifest order.
    pub ids: Vec<IdScore>,
}

impl Card {
    /// The card of `scores` (in manifest order).
    pub fn new(suite: &Suite, controller: &str, quick: bool, ids: Vec<IdScore>) -> Card {
        let fractions: Vec<f64> = ids
            .iter()
            .map(|s| s.certified.rate.unwrap_or(0.0))
            .collect();
        let score = if fractions.is_empty() {
            0.0
        } else {
            100.0 * fractions.iter().sum::<f64>() / fractions.len() as f64
        };
        let all = ids
            .iter()
            .filter(|s| s.episodes > 0 && s.certified.count == s.episodes)
            .count() as u64;
        Card {
            suite: suite.manifest.version.clone(),
            controller: controller.to_string(),
            build: env!("CARGO_PKG_VERSION").to_string(),
            quick,
            score,
            ids_all_certified: all,
            ids,
        }
    }

    /// Reads a `card.json`.
    pub fn load(path: &Path) -> Result<Card, SuiteError> {
        let text = std::fs::read_to_string(path).map_err(|source| SuiteError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|e| SuiteError::Manifest {
            path: path.to_path_buf(),
            message: format!("not a score card: {e}"),
        })
    }

    /// The card as pretty JSON, with a final newline.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }

    /// Writes `card.json`, `card.md` and `card.xml` (JUnit: one testcase per ID, failing
    /// when an episode was not certified) into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), SuiteError> {
        let io = |e: crate::report::ReportError| SuiteError::Benchmark {
            id: "card".into(),
            message: e.to_string(),
        };
        write_atomic(&dir.join("card.json"), self.to_json().as_bytes()).map_err(io)?;
        write_atomic(&dir.join("card.md"), self.markdown().as_bytes()).map_err(io)?;
        write_atomic(&dir.join("card.xml"), self.junit().as_bytes()).map_err(io)?;
        Ok(())
    }

    /// The card as a Markdown table.
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "suite {} · controller {} · score {:.1} ({} of {} IDs all certified){}\n\n\
             | ID | episodes | certified (Wilson 95 %) | reached on time | min certified clearance | collisions | mean peak control |\n\
             |---|---|---|---|---|---|---|\n",
            self.suite,
            self.controller,
            self.score,
            self.ids_all_certified,
            self.ids.len(),
            if self.quick { " · quick subset" } else { "" }
        );
        let pct = |r: &Rate| match (r.rate, r.wilson95) {
            (Some(p), Some([lo, hi])) => {
                format!("{:.0} % [{:.0}, {:.0}]", 100.0 * p, 100.0 * lo, 100.0 * hi)
            }
            _ => "-".into(),
        };
        let num = |v: Option<f64>, d: usize| v.map_or_else(|| "-".into(), |v| format!("{v:.d$}"));
        for i in &self.ids {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} |",
                i.id,
                i.episodes,
                pct(&i.certified),
                pct(&i.reached_on_time),
                num(i.min_certified_clearance, 4),
                i.collisions,
                num(i.mean_peak_control, 2)
            );
        }
        s
    }

    /// The card as JUnit XML: one testcase per ID.
    pub fn junit(&self) -> String {
        let failing = self
            .ids
            .iter()
            .filter(|i| i.certified.count < i.episodes)
            .count();
        let mut s = format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"vcz suite {}\" \
             tests=\"{}\" failures=\"{failing}\">\n  <testsuite name=\"{}\" tests=\"{}\" \
             failures=\"{failing}\" errors=\"0\">\n",
            escape(&self.suite),
            self.ids.len(),
            escape(&format!("{} {}", self.suite, self.controller)),
            self.ids.len()
        );
        for i in &self.ids {
            let _ = write!(
                s,
                "    <testcase name=\"{}\" classname=\"suite.{}\"",
                escape(&i.id),
                escape(&self.suite)
            );
            if i.certified.count < i.episodes {
                let msg = format!(
                    "{} of {} episodes certified, {} collisions",
                    i.certified.count, i.episodes, i.collisions
                );
                let _ = write!(
                    s,
                    ">\n      <failure message=\"{}\"/>\n    </testcase>\n",
                    escape(&msg)
                );
            } else {
                s.push_str("/>\n");
            }
        }
        s.push_str("  </testsuite>\n</testsuites>\n");
        s
    }
}

/// Two cards side by side, and the IDs where their certified counts differ.
pub fn compare(a: &Card, b: &Card) -> String {
    let mut s = format!(
        "{:<24} {:>22} {:>22}\n",
        "ID",
        format!("{} ({})", a.controller, a.suite),
        format!("{} ({})", b.controller, b.suite)
    );
    let mut differ = Vec::new();
    let ids: Vec<&str> = a
        .ids
        .iter()
        .map(|i| i.id.as_str())
        .chain(b.ids.iter().map(|i| i.id.as_str()))
        .fold(Vec::new(), |mut v, id| {
            if !v.contains(&id) {
                v.push(id);
            }
            v
        });
    let cell = |c: &Card, id: &str| {
        c.ids.iter().find(|i| i.id == id).map_or_else(
            || ("-".to_string(), None),
            |i| {
                (
                    format!("{}/{} certified", i.certified.count, i.episodes),
                    Some((i.certified.count, i.episodes)),
                )
            },
        )
    };
    for id in ids {
        let ((ta, ka), (tb, kb)) = (cell(a, id), cell(b, id));
        let mark = if ka != kb {
            differ.push(id.to_string());
            "  *"
        } else {
            ""
        };
        let _ = writeln!(s, "{id:<24} {ta:>22} {tb:>22}{mark}");
    }
    let _ = writeln!(s, "{:<24} {:>22.1} {:>22.1}", "score", a.score, b.score);
    let _ = writeln!(
        s,
        "{} ID(s) differ{}",
        differ.len(),
        if differ.is_empty() {
            String::new()
        } else {
            format!(": {}", differ.join(", "))
        }
    );
    s
}

/// CPU per step of each ID (`timing.json`): kept off the card, whose bytes must not depend on
/// the machine.
#[derive(Clone, Debug, Serialize)]
pub struct Timing {
    /// `[id, CPU seconds, steps, CPU microseconds per step]`, in run order.
    pub ids: Vec<(String, f64, u64, f64)>,
}

impl Timing {
    /// The timing of `(id, CPU seconds, steps)`.
    pub fn new(rows: &[(String, f64, u64)]) -> Timing {
        Timing {
            ids: rows
                .iter()
                .map(|(id, cpu, steps)| {
                    let per = if *steps > 0 {
                        1e6 * cpu / *steps as f64
                    } else {
                        0.0
                    };
                    (id.clone(), *cpu, *steps, per)
                })
                .collect(),
        }
    }

    /// Writes `timing.json` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), SuiteError> {
        let text = serde_json::to_string_pretty(self).unwrap_or_default() + "\n";
        write_atomic(&dir.join("timing.json"), text.as_bytes()).map_err(|e| SuiteError::Benchmark {
            id: "timing".into(),
            message: e.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(summary: &str, inadmissible: &str) -> Line {
        line(&format!(
            "{{\"episode\":3,\"inadmissible\":{inadmissible},\"summary\":{summary}}}"
        ))
        .expect("a line")
    }

    #[test]
    fn an_episode_is_certified_only_when_admissible_judged_and_no_promise_broken() {
        let ok = r#"{"verdict":"certified","guarantee":{"status":"intact"},"plant_error":null,"reached":true,"min_clearance":0.5,"max_control":2.0}"#;
        assert!(with(ok, "[]").certified);
        let none = ok.replace("intact", "none");
        assert!(
            with(&none, "[]").certified,
            "a controller that promises nothing"
        );
        let void = ok.replace("intact", "void");
        assert!(!with(&void, "[]").certified);
        assert!(!with(ok, "[\"A1: broken\"]").certified);
        let violated = ok.replace("\"certified\"", "\"violated\"");
        assert!(!with(&violated, "[]").certified);
        assert!(
            !with("null", "[]").certified,
            "an episode that could not run"
        );
        let l = with(ok, "[]");
        assert_eq!(
            (l.episode, l.reached, l.clearance, l.peak),
            (3, true, Some(0.5), Some(2.0))
        );
    }
}
