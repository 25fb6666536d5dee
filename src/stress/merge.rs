//! `vcz merge DIR...`: shard outputs into the summary one run would have given.
//!
//! Every folder must hold `campaign.json` and `episodes.jsonl` of the same campaign (same
//! world file bytes, seed, runs and ranges, one shard count), every line an episode below
//! `runs` and inside its folder's shard, and together every episode, unless `--partial`. Lines are read one at a time; an episode found in two
//! folders must have the same line in both. The merged folder holds every line once (in no
//! particular order, as a parallel run writes them) and a `campaign.json` whose `stats` are
//! computed exactly as a single run's.

use super::campaign::Report;
use super::stats::{self, Row};
use super::{Campaign, Shard, StressError};
use crate::report::write_atomic;
use std::collections::BTreeMap;
use std::hash::{Hash, Hasher};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

fn bad(m: String) -> StressError {
    StressError::Merge(m)
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> StressError + '_ {
    move |source| StressError::Io {
        path: path.to_path_buf(),
        source,
    }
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
/// Unless `partial`, the folders must cover every episode `0..runs` between them.
// About 80 lines on purpose: the refusals, in the order a user reads them, then one write.
pub fn merge(dirs: &[PathBuf], out: &Path, partial: bool) -> Result<Report, StressError> {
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
        if !same || c.world_hash != campaign.world_hash {
            return Err(bad(format!(
                "{} is another campaign than {} (world file, seed, runs or ranges differ)",
                d.display(),
                first.display()
            )));
        }
        if let Some(s) = shards.iter().find(|s| s.count != shards[0].count) {
            return Err(bad(format!(
                "{}: shard {s} mixes shard counts",
                d.display()
            )));
        }
        match (&mut cover, shards.is_empty()) {
            (_, true) => cover = None,
            (Some(v), false) => v.extend(shards),
            (None, false) => {}
        }
    }
    // Lines are copied as they are read (the merged file, like a parallel run's, is in no
    // particular order); only a hash of each line is kept, to check repeated episodes.
    let merged = out.join("episodes.jsonl");
    let tmp = out.join(format!(".episodes.jsonl.merge-{}", std::process::id()));
    std::fs::create_dir_all(out).map_err(io(out))?;
    let _lock = crate::report::lock::FolderLock::acquire(out)?;
    let mut sink = std::io::BufWriter::new(std::fs::File::create(&tmp).map_err(io(&tmp))?);
    let rows = copy_lines(dirs, &campaign, &mut sink, &tmp)?;
    sink.into_inner()
        .map_err(|e| io(&tmp)(e.into_error()))?
        .sync_all()
        .map_err(io(&tmp))?;
    let finished = rows.len() as u64;
    if finished < campaign.runs && !partial {
        let _ = std::fs::remove_file(&tmp);
        return Err(bad(format!(
            "the folders hold {finished} of the campaign's {} episodes (a shard is missing \
             or was interrupted); add the missing shards, or pass --partial to merge them anyway",
            campaign.runs
        )));
    }
    std::fs::rename(&tmp, &merged).map_err(io(&merged))?;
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

/// Copies every folder's lines into `sink` once, checking each episode against the campaign
/// and its folder's shards, and that an episode found twice is the same line; returns the rows.
fn copy_lines(
    dirs: &[PathBuf],
    campaign: &Campaign,
    sink: &mut impl Write,
    tmp: &Path,
) -> Result<Vec<Row>, StressError> {
    let mut seen: BTreeMap<u64, u64> = BTreeMap::new();
    let mut rows = Vec::new();
    for d in dirs {
        let (_, shards) = header(d)?;
        let path = d.join("episodes.jsonl");
        let file = std::fs::File::open(&path).map_err(io(&path))?;
        for (n, l) in std::io::BufReader::new(file).lines().enumerate() {
            let l = l.map_err(io(&path))?;
            if l.trim().is_empty() {
                continue;
            }
            let at = |m: String| bad(format!("{}:{}: {m}", path.display(), n + 1));
            let row = Row::parse(&l).map_err(at)?;
            if let Some(why) = super::folder::foreign(&row, campaign.seed, campaign.runs, &shards) {
                return Err(at(why));
            }
            let mut h = std::collections::hash_map::DefaultHasher::new();
            l.hash(&mut h);
            match seen.insert(row.episode, h.finish()) {
                Some(prev) if prev != h.finish() => {
                    return Err(at(format!(
                        "episode {} differs from the same episode in another folder",
                        row.episode
                    )));
                }
                Some(_) => {}
                None => {
                    writeln!(sink, "{l}").map_err(io(tmp))?;
                    rows.push(row);
                }
            }
        }
    }
    Ok(rows)
}
