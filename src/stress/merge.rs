//! `vcz merge DIR...`: shard outputs into the summary one run would have given.
//!
//! Every folder must hold `campaign.json` and `episodes.jsonl` of the same campaign (same
//! world, seed, runs and ranges). Lines are read one at a time; an episode found in two
//! folders must have the same line in both. The merged folder holds every line sorted by
//! episode and a `campaign.json` whose `stats` are computed exactly as a single run's.

use super::campaign::Report;
use super::stats::{self, Row};
use super::{Campaign, Shard, StressError};
use crate::report::write_atomic;
use std::collections::BTreeMap;
use std::io::BufRead;
use std::path::{Path, PathBuf};

fn bad(m: String) -> StressError {
    StressError::Merge(m)
}

fn read(path: &Path) -> Result<String, StressError> {
    std::fs::read_to_string(path).map_err(|source| StressError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// A folder's campaign and the shards it covers (empty: all of it).
fn header(dir: &Path) -> Result<(Campaign, Vec<Shard>), StressError> {
    let path = dir.join("campaign.json");
    let v: serde_json::Value =
        serde_json::from_str(&read(&path)?).map_err(|e| bad(format!("{}: {e}", path.display())))?;
    let campaign: Campaign = serde_json::from_value(v["campaign"].clone())
        .map_err(|e| bad(format!("{}: not a campaign summary: {e}", path.display())))?;
    let shards = match v["shard"].as_str() {
        None => vec![],
        Some(s) => s
            .split('+')
            .map(str::parse)
            .collect::<Result<Vec<Shard>, String>>()
            .map_err(|e| bad(format!("{}: {e}", path.display())))?,
    };
    Ok((campaign, shards))
}

/// Merges `dirs` and writes `out/episodes.jsonl` and `out/campaign.json`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Report, StressError> {
    let Some(first) = dirs.first() else {
        return Err(StressError::Usage("merge needs at least one folder".into()));
    };
    let (campaign, _) = header(first)?;
    // Coverage: `None` once any folder covers the whole campaign.
    let mut cover: Option<Vec<Shard>> = Some(vec![]);
    for d in dirs {
        let (c, shards) = header(d)?;
        let same = (&c.world, c.seed, c.runs, &c.ranges, &c.parameters)
            == (
                &campaign.world,
                campaign.seed,
                campaign.runs,
                &campaign.ranges,
                &campaign.parameters,
            );
        if !same {
            return Err(bad(format!(
                "{} is another campaign than {} (world, seed, runs or ranges differ)",
                d.display(),
                first.display()
            )));
        }
        match (&mut cover, shards.is_empty()) {
            (_, true) => cover = None,
            (Some(v), false) => v.extend(shards),
            (None, false) => {}
        }
    }
    let mut lines: BTreeMap<u64, String> = BTreeMap::new();
    let mut rows = Vec::new();
    for d in dirs {
        let path = d.join("episodes.jsonl");
        let file = std::fs::File::open(&path).map_err(|source| StressError::Io {
            path: path.clone(),
            source,
        })?;
        for (n, l) in std::io::BufReader::new(file).lines().enumerate() {
            let l = l.map_err(|source| StressError::Io {
                path: path.clone(),
                source,
            })?;
            if l.trim().is_empty() {
                continue;
            }
            let row =
                Row::parse(&l).map_err(|e| bad(format!("{}:{}: {e}", path.display(), n + 1)))?;
            match lines.get(&row.episode) {
                Some(prev) if *prev != l => {
                    return Err(bad(format!(
                        "{}:{}: episode {} differs from the same episode in another folder",
                        path.display(),
                        n + 1,
                        row.episode
                    )));
                }
                Some(_) => {}
                None => {
                    lines.insert(row.episode, l);
                    rows.push(row);
                }
            }
        }
    }
    let runs = campaign.runs;
    let (shard, planned) = match cover.as_mut() {
        None => (None, runs),
        Some(v) => {
            v.sort_by_key(|s| (s.count, s.index));
            v.dedup();
            let n = (0..runs)
                .filter(|&i| v.iter().any(|s| s.contains(i)))
                .count() as u64;
            let all = n == runs;
            let label = v.iter().map(Shard::to_string).collect::<Vec<_>>().join("+");
            (if all { None } else { Some(label) }, n)
        }
    };
    let mut text = String::new();
    for l in lines.values() {
        text.push_str(l);
        text.push('\n');
    }
    write_atomic(&out.join("episodes.jsonl"), text.as_bytes())?;
    let finished = rows.len() as u64;
    let report = Report {
        shard,
        planned,
        finished,
        interrupted: finished < planned,
        stats: stats::summarize(rows, |i| campaign.command(i)),
        run: serde_json::json!({ "merged_from": dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>() }),
        campaign,
    };
    let json = serde_json::to_string_pretty(&report).unwrap_or_default();
    write_atomic(&out.join("campaign.json"), json.as_bytes())?;
    Ok(report)
}
