//! `vcz run WORLD --episode I` and `--eval K`: one campaign point replayed with its trace,
//! into a folder of its own kind (`stress-episode-I/` or `falsify-eval-K/`).

use crate::app::{self, AppError, Origin};
use crate::sim::{Limits, RunOptions};
use crate::stress::sample;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// How a replayed point is shown.
#[derive(Clone, Copy, Debug, Default)]
pub struct ReplayShow {
    /// Print the summary JSON.
    pub json: bool,
    /// Also draw the figures.
    pub plot: bool,
}

/// The default folder of a replay: kinds never share one.
pub fn default_dir(base: &Path, origin: Origin) -> PathBuf {
    match origin {
        Origin::Run => base.to_path_buf(),
        Origin::StressEpisode(i) => base.join(format!("stress-episode-{i}")),
        Origin::FalsifyEval(k) => base.join(format!("falsify-eval-{k}")),
    }
}

fn index(origin: Origin) -> u64 {
    match origin {
        Origin::Run => 0,
        Origin::StressEpisode(i) | Origin::FalsifyEval(i) => i,
    }
}

/// Replays point `origin` of the campaign `(world, seed)` with its trace, into `out`
/// (default [`default_dir`] under out/WORLD). `world.toml` there is the sampled world with
/// its run seed and `[imperfections]`: `vcz run` on it alone gives the same trace.
/// `episode.json` holds the campaign seed, the index and the drawn values. Returns whether
/// the replayed run is certified (the job's claim) and the report to print.
pub fn replay(
    world: &Path,
    seed: Option<u64>,
    origin: Origin,
    out: Option<PathBuf>,
    unchecked: bool,
    show: ReplayShow,
    limits: Limits,
) -> Result<(bool, String), AppError> {
    let w = app::load_checked(world, unchecked)?;
    let seed = seed.unwrap_or(w.seed);
    let i = index(origin);
    let Some(o) = sample::run_episode(&w, seed, i, true, limits) else {
        return Err(AppError::Input {
            path: world.to_path_buf(),
            message: "the world has no [stress] table, so it has no episodes".into(),
        });
    };
    let mut result = o.result.map_err(|source| AppError::Sim {
        path: world.to_path_buf(),
        source,
    })?;
    let dir = match out {
        Some(d) => d,
        None => default_dir(&app::default_out(&w)?, origin),
    };
    let params = w
        .stress
        .as_ref()
        .map(|s| s.parameters(&w))
        .unwrap_or_default();
    let drawn: serde_json::Map<String, serde_json::Value> = params
        .iter()
        .zip(&o.values)
        .map(|(p, &v)| (p.name.clone(), v.into()))
        .collect();
    let options = RunOptions {
        record_trace: true,
        limits,
        ..RunOptions::default()
    };
    let id = app::run_id(&app::world_bytes(&w)?, seed, origin, &options);
    let info = serde_json::json!({
        "run_id": id,
        "kind": match origin { Origin::FalsifyEval(_) => "falsify-eval", _ => "stress-episode" },
        "campaign_seed": seed,
        "episode": i,
        "run_seed": o.seed,
        "params": drawn,
        "inadmissible": o.inadmissible,
    });
    let info = format!("{info:#}\n");
    let sampled = toml::to_string(&o.world).map_err(|e| AppError::Input {
        path: world.to_path_buf(),
        message: format!("cannot write the sampled world: {e}"),
    })?;
    let extra: [(&str, &[u8]); 1] = [("episode.json", info.as_bytes())];
    app::write_results(&dir, sampled.as_bytes(), &mut result, &id, &extra)?;
    // What the CLI prints; the library only composes it.
    let mut report = String::new();
    if show.plot {
        for f in crate::report::plot::plot_dir(&dir)? {
            let _ = writeln!(report, "  wrote {}", f.display());
        }
    }
    if show.json {
        let _ = writeln!(report, "{}", app::summary_json(&result));
    } else {
        let _ = writeln!(
            report,
            "episode {i} of campaign seed {seed} (run seed {})",
            o.seed
        );
        for (p, v) in params.iter().zip(&o.values) {
            let _ = writeln!(report, "  {:<28} {v}", p.name);
        }
        for v in &o.inadmissible {
            let _ = writeln!(report, "  inadmissible: {v}");
        }
        report.push_str(&result.summary.to_text());
        let _ = writeln!(
            report,
            "  wrote {}/trace.csv, summary.json, world.toml, episode.json and manifest.json",
            dir.display()
        );
    }
    let holds = crate::check_certified(&result.summary).is_ok();
    Ok((holds, report))
}
