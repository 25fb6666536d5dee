//! A campaign's folder: started fresh, replaced whole (`--force`), or resumed (`--resume`).
//!
//! A campaign writes `campaign.json` (marked `interrupted`) before its first line, so a folder
//! with lines always names the campaign they belong to. A fresh start refuses a folder that
//! holds results; `--force` removes them all first (summary, lines, traces, figures), so two
//! campaigns never mix; `--resume` checks the folder holds this very campaign, drops a torn
//! last line and reports which episodes are already done.
//!
//! One writer at a time: [`prepare`] takes the folder's lock ([`FolderLock`]) and the campaign
//! holds it to its end, so a second campaign into the same folder is refused with the holder's
//! pid. Readers ([`check_lines`], `--resume`, `vcz merge`) refuse a folder with a line that is
//! not its `campaign.json`'s: each line's run seed is a function of the campaign seed and the
//! episode index, so a line of another seed shows.

use super::stats::Row;
use super::{Campaign, Shard, StressError};
use crate::report::lock::FolderLock;
use std::io::BufRead;
use std::path::{Path, PathBuf};

/// The lines file.
pub const EPISODES: &str = "episodes.jsonl";
/// The summary file.
pub const SUMMARY: &str = "campaign.json";
/// The figures `vcz stress --plot` draws, replaced with the set.
const FIGURES: [&str; 3] = ["clearance_histogram", "success_rate", "clearance_scatter"];

/// How a campaign treats a folder that already holds results.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Start {
    /// Refuse a folder with results.
    #[default]
    Fresh,
    /// Remove the folder's results first.
    Force,
    /// Complete the campaign the folder holds.
    Resume,
}

/// What a folder already holds of this campaign.
#[derive(Debug, Default)]
pub struct Prior {
    /// Rows of the episodes done.
    pub rows: Vec<Row>,
    /// `done[k]`: the shard's `k`-th episode is done.
    pub done: Vec<bool>,
    /// The folder's lock: hold it until the campaign's last write.
    pub lock: Option<FolderLock>,
}

/// The shard's `k`-th episode.
pub fn episode_at(k: u64, shard: Option<Shard>) -> u64 {
    shard.map_or(k, |s| s.index + k * s.count)
}

/// Where episode `i` falls in the shard's order (`None`: not in the shard).
pub fn position(i: u64, shard: Option<Shard>) -> Option<u64> {
    match shard {
        None => Some(i),
        Some(s) => s.contains(i).then_some(i / s.count),
    }
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> StressError + '_ {
    move |source| StressError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn usage(out: &Path, m: String) -> StressError {
    StressError::Usage(format!("{}: {m}", out.display()))
}

/// Readies `out` for the campaign: see the module documentation.
pub fn prepare(
    out: &Path,
    campaign: &Campaign,
    shard: Option<Shard>,
    planned: u64,
    start: Start,
) -> Result<Prior, StressError> {
    std::fs::create_dir_all(out).map_err(io(out))?;
    let lock = FolderLock::acquire(out)?;
    let summary = out.join(SUMMARY);
    let holds = summary.exists() || out.join(EPISODES).exists();
    let fresh = || Prior {
        rows: Vec::new(),
        done: vec![false; planned as usize],
        lock: None,
    };
    let prior = match start {
        Start::Resume if !summary.exists() => Err(usage(
            out,
            format!("nothing to resume: no {SUMMARY} (start the campaign without --resume)"),
        )),
        Start::Resume => resume(out, campaign, shard, planned),
        Start::Fresh if holds => Err(usage(
            out,
            format!(
                "holds a campaign's results ({}); pass --resume to complete it, --force to \
                 replace it, or choose another --out",
                describe(&summary)
            ),
        )),
        Start::Force | Start::Fresh => {
            clear(out)?;
            Ok(fresh())
        }
    };
    prior.map(|p| Prior {
        lock: Some(lock),
        ..p
    })
}

/// Why `row` is not a line of the campaign `(seed, runs)` in `shard`, if it is not.
pub fn foreign(row: &Row, seed: u64, runs: u64, shard: &[Shard]) -> Option<String> {
    if row.episode >= runs {
        return Some(format!(
            "episode {} is past the campaign's {runs} runs",
            row.episode
        ));
    }
    if !shard.is_empty() && !shard.iter().any(|s| s.contains(row.episode)) {
        let names: Vec<String> = shard.iter().map(Shard::to_string).collect();
        return Some(format!(
            "episode {} is not in the shard(s) {}",
            row.episode,
            names.join("+")
        ));
    }
    let want = super::sample::run_seed(seed, row.episode);
    (row.seed != want).then(|| {
        format!(
            "episode {} has run seed {}, but campaign seed {seed} gives it {want}: the line \
             is another campaign's",
            row.episode, row.seed
        )
    })
}

/// The shards a `campaign.json` names (`K/N`, several joined by `+`; empty: all).
pub fn shards(text: Option<&str>) -> Result<Vec<Shard>, String> {
    text.map_or(Ok(Vec::new()), |s| s.split('+').map(str::parse).collect())
}

/// Checks that every line of `dir/episodes.jsonl` is one of `dir/campaign.json`'s episodes,
/// once, and that a finished campaign has no more lines than it counted. A torn last line
/// (a killed writer) is left to the readers that skip it.
pub fn check_lines(dir: &Path) -> Result<(), StressError> {
    let summary = dir.join(SUMMARY);
    let (campaign, shard, finished) = header(&summary)?;
    let text = std::fs::read_to_string(&summary).map_err(io(&summary))?;
    let interrupted = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v["interrupted"].as_bool())
        .unwrap_or(true);
    let shard = shards(shard.as_deref()).map_err(|e| usage(&summary, e))?;
    let path = dir.join(EPISODES);
    let file = std::fs::File::open(&path).map_err(io(&path))?;
    let mut seen = std::collections::HashSet::new();
    let mut lines = 0u64;
    for (n, l) in std::io::BufReader::new(file).lines().enumerate() {
        let l = l.map_err(io(&path))?;
        let Ok(row) = Row::parse(&l) else {
            continue;
        };
        let at = |m: String| {
            usage(
                &path,
                format!(
                    "line {}: {m}; the folder mixes campaigns (rerun it with --force)",
                    n + 1
                ),
            )
        };
        if let Some(why) = foreign(&row, campaign.seed, campaign.runs, &shard) {
            return Err(at(why));
        }
        if !seen.insert(row.episode) {
            return Err(at(format!("episode {} appears twice", row.episode)));
        }
        lines += 1;
    }
    if !interrupted && lines > finished {
        return Err(usage(
            &path,
            format!(
                "holds {lines} episodes but {SUMMARY} counts {finished} finished: the folder \
                 mixes campaigns (rerun it with --force)"
            ),
        ));
    }
    Ok(())
}

/// A few words on the campaign `summary` describes.
fn describe(summary: &Path) -> String {
    match header(summary) {
        Ok((c, shard, finished)) => format!(
            "`{}`, seed {}, {} runs{}, {finished} finished",
            c.name,
            c.seed,
            c.runs,
            shard.map_or(String::new(), |s| format!(", shard {s}"))
        ),
        Err(_) => "an unreadable campaign".to_string(),
    }
}

/// Removes the summary first, then the lines, traces and figures.
fn clear(out: &Path) -> Result<(), StressError> {
    let mut files: Vec<PathBuf> = vec![out.join(SUMMARY), out.join(EPISODES)];
    for f in FIGURES {
        files.extend(["svg", "png"].map(|x| out.join(format!("{f}.{x}"))));
    }
    for p in files {
        match std::fs::remove_file(&p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(&p)(e)),
            _ => {}
        }
    }
    let traces = out.join("traces");
    if traces.is_dir() {
        std::fs::remove_dir_all(&traces).map_err(io(&traces))?;
    }
    Ok(())
}

/// The campaign, shard and finished count in `campaign.json`.
fn header(path: &Path) -> Result<(Campaign, Option<String>, u64), StressError> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    let bad = |e: serde_json::Error| {
        StressError::Usage(format!("{}: not a campaign summary: {e}", path.display()))
    };
    let v: serde_json::Value = serde_json::from_str(&text).map_err(bad)?;
    let c: Campaign = serde_json::from_value(v["campaign"].clone()).map_err(bad)?;
    let shard = v["shard"].as_str().map(str::to_string);
    Ok((c, shard, v["finished"].as_u64().unwrap_or(0)))
}

/// Checks `out` holds this campaign, truncates a torn last line and reads the done episodes.
fn resume(
    out: &Path,
    campaign: &Campaign,
    shard: Option<Shard>,
    planned: u64,
) -> Result<Prior, StressError> {
    let (old, old_shard, _) = header(&out.join(SUMMARY))?;
    let shard_text = shard.map(|s| s.to_string());
    let show = |s: &Option<String>| s.clone().unwrap_or_else(|| "none".into());
    let mut differ = Vec::new();
    if old.world_hash != campaign.world_hash {
        differ.push(format!(
            "world file hash {} there, {} here",
            old.world_hash, campaign.world_hash
        ));
    }
    if old.seed != campaign.seed {
        differ.push(format!("seed {} there, {} here", old.seed, campaign.seed));
    }
    if old.runs != campaign.runs {
        differ.push(format!("runs {} there, {} here", old.runs, campaign.runs));
    }
    if old_shard != shard_text {
        differ.push(format!(
            "shard {} there, {} here",
            show(&old_shard),
            show(&shard_text)
        ));
    }
    if old.unchecked != campaign.unchecked {
        differ.push("--unchecked differs".into());
    }
    if !differ.is_empty() {
        return Err(usage(
            out,
            format!(
                "cannot resume: it holds another campaign ({}); resume with the same world \
                 file, --seed, --runs and --shard, or replace it with --force",
                differ.join("; ")
            ),
        ));
    }
    read_done(out, campaign, shard, planned)
}

/// Reads the whole lines of `episodes.jsonl`, cutting off a torn last one.
fn read_done(
    out: &Path,
    campaign: &Campaign,
    shard: Option<Shard>,
    planned: u64,
) -> Result<Prior, StressError> {
    let path = out.join(EPISODES);
    let mut prior = Prior {
        rows: Vec::new(),
        done: vec![false; planned as usize],
        lock: None,
    };
    let shard_list: Vec<Shard> = shard.into_iter().collect();
    let Ok(file) = std::fs::File::open(&path) else {
        return Ok(prior);
    };
    let mut reader = std::io::BufReader::new(file);
    let (mut whole, mut buf, mut n) = (0u64, Vec::new(), 0usize);
    loop {
        buf.clear();
        let got = reader.read_until(b'\n', &mut buf).map_err(io(&path))?;
        if got == 0 || buf.last() != Some(&b'\n') {
            break;
        }
        n += 1;
        whole += got as u64;
        let at = |m: String| usage(&path, format!("line {n}: {m}; cannot resume (use --force)"));
        let text = std::str::from_utf8(&buf).map_err(|e| at(e.to_string()))?;
        let row = Row::parse(text.trim_end()).map_err(at)?;
        if let Some(why) = foreign(&row, campaign.seed, campaign.runs, &shard_list) {
            return Err(at(why));
        }
        let k = position(row.episode, shard)
            .filter(|&k| k < planned)
            .ok_or_else(|| at(format!("episode {} is not in this campaign", row.episode)))?;
        if std::mem::replace(&mut prior.done[k as usize], true) {
            return Err(at(format!("episode {} appears twice", row.episode)));
        }
        prior.rows.push(row);
    }
    let len = std::fs::metadata(&path).map_err(io(&path))?.len();
    if len > whole {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(io(&path))?;
        f.set_len(whole).map_err(io(&path))?;
        f.sync_all().map_err(io(&path))?;
    }
    Ok(prior)
}
