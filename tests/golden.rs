//! Refactors keep results bit for bit: every world's trace and summary, and one small stress
//! campaign, hash to the values recorded in `tests/fixtures/golden_hashes.txt`.
//!
//! The hashes are FNV-1a 64 of the bytes `vcz run` writes (`trace.csv`, `summary.json` without
//! its run id) and of a campaign's `episodes.jsonl` and `campaign.json`. A change that means to
//! alter a result re-records them, and says so in its commit:
//!
//! ```text
//! VCZ_BLESS=1 cargo test --release --test integration golden::
//! ```
//!
//! Bit-identity is a promise of one build on one platform: the math library's `sin`, `exp` and
//! `ln` may round differently elsewhere. The file therefore records a fingerprint of the
//! platform's floating point (hashes of those functions over a fixed grid). Where the
//! fingerprint differs, exact hashes cannot be compared, and the test compares what survives
//! rounding instead: each world's verdict, steps and reach, and its minimum clearance to 1e-6.

use std::collections::BTreeMap;
use std::path::Path;

use crate::support::cli;

const GOLDEN: &str = "tests/fixtures/golden_hashes.txt";

use crate::support::cli::root;

use crate::support::cli::fnv;

/// Hashes of the platform's transcendental functions over a fixed grid.
fn fingerprint() -> String {
    let mut bytes = Vec::new();
    for i in 0..4096 {
        let x = (f64::from(i) - 2048.0) * 0.013_7 + 1e-3;
        for y in [
            x.sin(),
            x.cos(),
            x.exp(),
            x.abs().ln_1p(),
            (x.abs() + 1e-3).ln(),
            x.atan2(1.3),
            x.tanh(),
            x.abs().powf(0.37),
        ] {
            bytes.extend_from_slice(&y.to_bits().to_le_bytes());
        }
    }
    fnv(&bytes)
}

/// One world's record: hashes plus the facts compared across platforms.
#[derive(Clone, Debug, PartialEq)]
struct Record {
    trace: String,
    summary: String,
    verdict: String,
    steps: u64,
    reached: bool,
    min_clearance: f64,
}

impl Record {
    fn line(&self, name: &str) -> String {
        format!(
            "world {name} trace={} summary={} verdict={} steps={} reached={} min_clearance={:e}",
            self.trace, self.summary, self.verdict, self.steps, self.reached, self.min_clearance
        )
    }

    fn parse(fields: &BTreeMap<&str, &str>) -> Option<Record> {
        Some(Record {
            trace: fields.get("trace")?.to_string(),
            summary: fields.get("summary")?.to_string(),
            verdict: fields.get("verdict")?.to_string(),
            steps: fields.get("steps")?.parse().ok()?,
            reached: fields.get("reached")?.parse().ok()?,
            min_clearance: fields.get("min_clearance")?.parse().ok()?,
        })
    }
}

/// Runs `world` (one body or several) as `vcz run` does, its trace streamed as `vcz run`
/// streams it, and records its result. The run id is left out of the summary's hash: it
/// hashes the world file's bytes, so an edited comment would change it. `min_clearance` is
/// the closest any body came to an obstacle or another body (`f64::MAX` when none came
/// within the judges' margins, so that the facts still compare).
fn record(world: &Path) -> Record {
    let fleet = vcz::world::bodies::Fleet::load(world)
        .unwrap_or_else(|e| panic!("{}: {e}", world.display()));
    let mut csv = vcz::report::trace::CsvTrace::new(Vec::new(), "trace.csv");
    let options = vcz::sim::RunOptions {
        record_trace: true,
        ..vcz::sim::RunOptions::default()
    };
    let s = vcz::sim::run_fleet(&fleet, &options, Some(&mut csv))
        .unwrap_or_else(|e| panic!("{}: {e}", world.display()));
    let trace = csv.finish().expect("in memory");
    let mut summary = serde_json::to_value(&s).expect("summary serialises");
    if let Some(m) = summary.as_object_mut() {
        m.remove("run_id");
    }
    Record {
        trace: fnv(&trace),
        summary: fnv(serde_json::to_string_pretty(&summary)
            .expect("json")
            .as_bytes()),
        verdict: s.verdict.to_string().trim().to_string(),
        steps: s.steps as u64,
        reached: s.reached,
        min_clearance: if s.min_clearance.is_finite() {
            s.min_clearance
        } else {
            f64::MAX
        },
    }
}

fn stem(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// A small campaign through the binary: the hashes of what it writes.
fn campaign() -> (String, String) {
    let out = cli::tmp("golden-campaign");
    let dir = out.join("c");
    let o = cli::vcz(&[
        "stress",
        "tests/fixtures/stress/crossing.toml",
        "--runs",
        "6",
        "--seed",
        "3",
        "--jobs",
        "1",
        "--out",
        cli::s(&dir),
    ]);
    assert!(
        matches!(cli::code(&o), 0 | 1),
        "stress failed: {}",
        cli::stderr(&o)
    );
    let read = |n: &str| std::fs::read(dir.join(n)).unwrap_or_else(|e| panic!("{n}: {e}"));
    let mut episodes: Vec<String> = String::from_utf8_lossy(&read("episodes.jsonl"))
        .lines()
        .map(str::to_string)
        .collect();
    // `episodes.jsonl` is a set: its order follows completion.
    episodes.sort();
    // `campaign.json`'s `run` block is the wall clock and the job count, not a result.
    let mut campaign: serde_json::Value =
        serde_json::from_slice(&read("campaign.json")).expect("campaign.json is JSON");
    if let Some(m) = campaign.as_object_mut() {
        m.remove("run");
    }
    let campaign = serde_json::to_string_pretty(&campaign).expect("json");
    let _ = std::fs::remove_dir_all(&out);
    (
        fnv(episodes.join("\n").as_bytes()),
        fnv(campaign.as_bytes()),
    )
}

struct Golden {
    fingerprint: String,
    worlds: BTreeMap<String, Record>,
    campaign: Option<(String, String)>,
}

fn read_golden() -> Golden {
    let text = std::fs::read_to_string(root().join(GOLDEN)).unwrap_or_default();
    let mut g = Golden {
        fingerprint: String::new(),
        worlds: BTreeMap::new(),
        campaign: None,
    };
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let mut words = line.split_whitespace();
        let kind = words.next().unwrap_or_default();
        let name = words.next().unwrap_or_default();
        let fields: BTreeMap<&str, &str> = words.filter_map(|w| w.split_once('=')).collect();
        match kind {
            "platform" => g.fingerprint = name.to_string(),
            "world" => {
                let r = Record::parse(&fields).unwrap_or_else(|| panic!("bad line: {line}"));
                g.worlds.insert(name.to_string(), r);
            }
            "campaign" => {
                g.campaign = Some((
                    fields.get("episodes").unwrap_or(&"").to_string(),
                    fields.get("campaign").unwrap_or(&"").to_string(),
                ))
            }
            _ => {}
        }
    }
    g
}

fn write_golden(fingerprint: &str, worlds: &BTreeMap<String, Record>, campaign: &(String, String)) {
    let mut text = String::from(
        "# Bit-for-bit results of every world and one campaign; see tests/golden.rs.\n\
         # Re-record with: VCZ_BLESS=1 cargo test --release --test integration golden::\n",
    );
    text.push_str(&format!("platform {fingerprint}\n"));
    for (name, r) in worlds {
        text.push_str(&r.line(name));
        text.push('\n');
    }
    text.push_str(&format!(
        "campaign crossing-6-seed3 episodes={} campaign={}\n",
        campaign.0, campaign.1
    ));
    std::fs::write(root().join(GOLDEN), text).expect("golden file writable");
}

#[test]
fn every_world_and_a_campaign_keep_their_results_bit_for_bit() {
    let fingerprint = fingerprint();
    let now: BTreeMap<String, Record> =
        cli::worlds().iter().map(|p| (stem(p), record(p))).collect();
    assert!(now.len() >= 10, "only {} worlds found", now.len());
    let campaign = campaign();
    if std::env::var_os("VCZ_BLESS").is_some() {
        write_golden(&fingerprint, &now, &campaign);
        return;
    }
    let golden = read_golden();
    let exact = golden.fingerprint == fingerprint;
    let mut problems = Vec::new();
    for (name, r) in &now {
        let Some(g) = golden.worlds.get(name) else {
            problems.push(format!("{name}: not recorded (a new world? re-record)"));
            continue;
        };
        if exact {
            if g.trace != r.trace {
                problems.push(format!(
                    "{name}: trace.csv changed ({} -> {})",
                    g.trace, r.trace
                ));
            }
            if g.summary != r.summary {
                problems.push(format!(
                    "{name}: summary changed ({} -> {})",
                    g.summary, r.summary
                ));
            }
        }
        let close =
            (g.min_clearance - r.min_clearance).abs() <= 1e-6 * g.min_clearance.abs().max(1.0);
        if g.verdict != r.verdict || g.steps != r.steps || g.reached != r.reached || !close {
            problems.push(format!("{name}: {:?} -> {:?}", g, r));
        }
    }
    for name in golden.worlds.keys().filter(|n| !now.contains_key(*n)) {
        problems.push(format!("{name}: recorded but no longer in worlds/"));
    }
    if exact && golden.campaign.as_ref() != Some(&campaign) {
        problems.push(format!(
            "campaign changed: {:?} -> {campaign:?}",
            golden.campaign
        ));
    }
    assert!(
        problems.is_empty(),
        "results changed{}:\n  {}\n(if intended: VCZ_BLESS=1 cargo test --release --test integration golden::)",
        if exact {
            ""
        } else {
            " (other platform: facts only)"
        },
        problems.join("\n  ")
    );
}

/// The record's negative twin: a world that differs from `paper.toml` only by a wind term of
/// 1e-9 m/s, far below anything a figure shows, records a different trace and summary.
#[test]
fn a_tiny_change_changes_the_record() {
    let text = std::fs::read_to_string(root().join("worlds/paper.toml")).expect("paper.toml");
    let changed = text.replace("\"0.4*cos(t)\"", "\"0.4*cos(t) + 1e-9\"");
    assert_ne!(changed, text, "the wind line moved; update this test");
    let dir = cli::tmp("golden-twin");
    let path = dir.join("paper_twin.toml");
    std::fs::write(&path, changed).expect("scratch world");
    let (a, b) = (record(&root().join("worlds/paper.toml")), record(&path));
    assert_ne!(a.trace, b.trace);
    assert_ne!(a.summary, b.summary);
    assert_eq!((a.verdict.as_str(), a.steps), (b.verdict.as_str(), b.steps));
    let _ = std::fs::remove_dir_all(&dir);
}
