//! `vcz suite`: a frozen, versioned benchmark suite (`suite/<version>/`) and the score card of
//! any controller on it.
//!
//! A suite is a folder named by its version with a `suite.toml` manifest: every benchmark ID,
//! its world file (in the folder), its fixed campaign (seed, episodes; the file's `[stress]`
//! table gives the ranges) and the FNV-1a 64 hash of the file's bytes. Loading checks every
//! hash: a file changed without a new version is refused, so "my controller scores X on
//! 2027.1" means the same worlds and episodes on every machine. Each ID runs as a campaign
//! ([`crate::stress::campaign`]) into `OUT/<id>/`, and [`card`] folds the campaigns into one
//! score card whose bytes depend on the suite, the controller and the build only: the timing
//! (CPU per step) is written apart, in `timing.json`.

pub mod card;

use crate::report::set::hash_hex;
use crate::sim::{ControllerFactory, ControllerKind, Limits};
use crate::stress::campaign::{self, Options};
use crate::stress::folder::Start;
use crate::stress::{Shard, StressError, Subject};
use crate::world::bodies::Fleet;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

pub use card::{Card, IdScore, Timing};

/// The manifest's file name inside a suite folder.
pub const MANIFEST: &str = "suite.toml";

/// Errors of a suite: a bad or changed manifest, or a campaign that failed.
#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    /// The manifest or a file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The manifest is not what a suite holds.
    #[error("{path}: {message}")]
    Manifest {
        /// The manifest.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A benchmark's file is not the one the version froze.
    #[error(
        "suite {version}, benchmark `{id}`: {file} has hash {found}, the manifest froze \
         {expected}; a changed benchmark needs a new suite version (a new folder), never an \
         edit in place"
    )]
    Changed {
        /// The suite version.
        version: String,
        /// The benchmark ID.
        id: String,
        /// Its file.
        file: PathBuf,
        /// The hash of the file as it is.
        found: String,
        /// The hash the manifest holds.
        expected: String,
    },
    /// A benchmark's world or campaign failed.
    #[error("benchmark `{id}`: {message}")]
    Benchmark {
        /// The benchmark ID.
        id: String,
        /// What failed.
        message: String,
    },
    /// A campaign failed.
    #[error(transparent)]
    Stress(#[from] StressError),
}

/// `suite.toml`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The version, also the folder's name (`2027.1`).
    pub version: String,
    /// Every benchmark, in card order.
    #[serde(rename = "benchmark")]
    pub benchmarks: Vec<Benchmark>,
}

/// One benchmark ID.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Benchmark {
    /// Its ID (`fleet-swap4`).
    pub id: String,
    /// Its world file, in the suite folder.
    pub file: String,
    /// What it stresses.
    pub about: String,
    /// The campaign seed.
    pub seed: u64,
    /// Episodes `0..runs`.
    pub runs: u64,
    /// In the `--quick` subset.
    #[serde(default)]
    pub quick: bool,
    /// FNV-1a 64 of the file's bytes.
    pub hash: String,
}

/// A loaded suite: its folder and manifest, every file's hash checked.
#[derive(Clone, Debug)]
pub struct Suite {
    /// The suite folder.
    pub dir: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
}

impl Suite {
    /// Reads `dir/suite.toml` and checks it: the version names the folder, IDs are unique
    /// and safe as folder names, and every file has the hash the manifest froze.
    pub fn load(dir: impl AsRef<Path>) -> Result<Suite, SuiteError> {
        let dir = dir.as_ref().to_path_buf();
        let path = dir.join(MANIFEST);
        let bad = |message: String| SuiteError::Manifest {
            path: path.clone(),
            message,
        };
        let text = std::fs::read_to_string(&path).map_err(|source| SuiteError::Io {
            path: path.clone(),
            source,
        })?;
        let manifest: Manifest = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
        let folder = dir.file_name().map(|n| n.to_string_lossy().into_owned());
        if folder.as_deref() != Some(manifest.version.as_str()) {
            return Err(bad(format!(
                "version `{}` is not the folder's name `{}`: a suite's folder is its version",
                manifest.version,
                folder.unwrap_or_default()
            )));
        }
        if manifest.benchmarks.is_empty() {
            return Err(bad("the suite lists no benchmark".into()));
        }
        let mut seen = std::collections::BTreeSet::new();
        for b in &manifest.benchmarks {
            if let Some(m) = crate::world::name_problem(&b.id) {
                return Err(bad(format!("benchmark ID `{}`: {m}", b.id)));
            }
            if !seen.insert(b.id.as_str()) {
                return Err(bad(format!("benchmark ID `{}` is listed twice", b.id)));
            }
            let file = dir.join(&b.file);
            let bytes = std::fs::read(&file).map_err(|source| SuiteError::Io {
                path: file.clone(),
                source,
            })?;
            let found = hash_hex(&bytes);
            if found != b.hash {
                return Err(SuiteError::Changed {
                    version: manifest.version.clone(),
                    id: b.id.clone(),
                    file,
                    found,
                    expected: b.hash.clone(),
                });
            }
        }
        Ok(Suite { dir, manifest })
    }

    /// The benchmarks a run covers: all, or the `--quick` subset.
    pub fn selected(&self, quick: bool) -> Vec<&Benchmark> {
        self.manifest
            .benchmarks
            .iter()
            .filter(|b| !quick || b.quick)
            .collect()
    }
}

/// Which controller a suite run scores.
#[derive(Clone, Debug)]
pub enum SuiteController {
    /// A built-in controller.
    Builtin(ControllerKind),
    /// A user's controller (through [`crate::Testbed`]'s factory).
    Factory(ControllerFactory),
}

impl SuiteController {
    /// The name the card carries.
    pub fn name(&self) -> String {
        match self {
            SuiteController::Builtin(k) => k.name().to_string(),
            SuiteController::Factory(f) => f.name().to_string(),
        }
    }

    /// The campaigns' controller: none for VCZ-CBF (the default), else a factory.
    fn factory(&self) -> Option<ControllerFactory> {
        match self {
            SuiteController::Builtin(ControllerKind::Vcz) => None,
            SuiteController::Builtin(kind) => {
                let kind = *kind;
                Some(ControllerFactory::new(kind.name(), move |w| {
                    crate::sim::controller(w, kind).map_err(|e| e.to_string())
                }))
            }
            SuiteController::Factory(f) => Some(f.clone()),
        }
    }
}

/// How to run a suite.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The output folder: one campaign folder per ID, and the card.
    pub out: PathBuf,
    /// The controller scored.
    pub controller: SuiteController,
    /// Worker threads (default: all cores).
    pub jobs: Option<usize>,
    /// Run only this shard of every ID's episodes (`vcz suite merge` joins the shards).
    pub shard: Option<Shard>,
    /// Only the `--quick` subset.
    pub quick: bool,
    /// Show each campaign's progress bar.
    pub progress: bool,
}

/// The process's CPU time so far, in seconds (user and system, every thread).
fn cpu_seconds() -> f64 {
    // SAFETY: `getrusage` only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return 0.0;
    }
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

/// Runs every selected benchmark's campaign into `opts.out/<id>/` and writes the card
/// (`card.json`, `card.md`, `card.xml`) and `timing.json`; `stop` ends it early.
pub fn run(suite: &Suite, opts: &RunOptions, stop: &AtomicBool) -> Result<Card, SuiteError> {
    let mut scores = Vec::new();
    let mut timing = Vec::new();
    for b in suite.selected(opts.quick) {
        let fail = |message: String| SuiteError::Benchmark {
            id: b.id.clone(),
            message,
        };
        let path = suite.dir.join(&b.file);
        let fleet = Fleet::load(&path).map_err(|e| fail(e.to_string()))?;
        let steps = fleet.time_grid().steps as u64 * b.runs;
        let subject = Subject::of(fleet);
        let campaign = Options {
            runs: b.runs,
            seed: b.seed,
            jobs: opts.jobs,
            shard: opts.shard,
            out: opts.out.join(&b.id),
            progress: opts.progress,
            keep_traces: false,
            world_file: path.display().to_string(),
            unchecked: false,
            limits: Limits::default(),
            start: Start::Force,
            controller: opts.controller.factory(),
        };
        let t0 = cpu_seconds();
        let report = campaign::run_subject(&subject, &campaign, stop)?;
        let cpu = cpu_seconds() - t0;
        timing.push((b.id.clone(), cpu, steps));
        scores.push(card::IdScore::read(b, &opts.out.join(&b.id), &report)?);
        if report.interrupted {
            break;
        }
    }
    let card = Card::new(suite, &opts.controller.name(), opts.quick, scores);
    card.write(&opts.out)?;
    Timing::new(&timing).write(&opts.out)?;
    Ok(card)
}

/// Joins the shards of one suite run (folders written with `--shard K/N`) into `out`: every
/// ID's campaign merged ([`crate::stress::merge`]), then the card written from the whole.
pub fn merge(suite: &Suite, dirs: &[PathBuf], out: &Path, quick: bool) -> Result<Card, SuiteError> {
    let mut scores = Vec::new();
    let mut controller = None;
    for b in suite.selected(quick) {
        let parts: Vec<PathBuf> = dirs.iter().map(|d| d.join(&b.id)).collect();
        let report = crate::stress::merge::merge(&parts, &out.join(&b.id), false)?;
        let name = report
            .campaign
            .controller
            .clone()
            .unwrap_or_else(|| ControllerKind::Vcz.name().to_string());
        if controller.get_or_insert_with(|| name.clone()) != &name {
            return Err(SuiteError::Benchmark {
                id: b.id.clone(),
                message: format!("its shards scored another controller (`{name}`)"),
            });
        }
        scores.push(card::IdScore::read(b, &out.join(&b.id), &report)?);
    }
    let card = Card::new(suite, &controller.unwrap_or_default(), quick, scores);
    card.write(out)?;
    Ok(card)
}
