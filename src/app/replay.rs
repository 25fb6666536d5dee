//! `vcz run WORLD --episode I` and `--eval K`: one campaign point replayed with its trace,
//! into a folder of its own kind (`stress-episode-I/` or `falsify-eval-K/`).

use crate::app::{self, AppError, Origin, json};
use crate::report::trace::TraceSink;
use crate::sim::{Limits, RunOptions};
use crate::stress::Subject;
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
    let subject = Subject::of(app::load(world, unchecked)?);
    let w = subject.first();
    let seed = seed.unwrap_or(w.seed);
    let i = index(origin);
    let base = RunOptions {
        limits,
        ..RunOptions::default()
    };
    let no_episodes = || AppError::Input {
        path: world.to_path_buf(),
        message: "the world has no [stress] table, so it has no episodes".into(),
    };
    let spec = subject.spec().ok_or_else(no_episodes)?;
    let params = subject.parameters();
    let (run_seed, units) = sample::draw(&params, seed, i);
    let values = sample::values(spec, &params, &units);
    let (sampled, run_options, sampled_toml) = subject
        .sampled(&params, &values, run_seed, &base)
        .map_err(|e| AppError::Input {
        path: world.to_path_buf(),
        message: format!("cannot write the sampled world: {e}"),
    })?;
    let dir = match out {
        Some(d) => d,
        None => default_dir(&app::default_out(w)?, origin),
    };
    let options = RunOptions {
        record_trace: true,
        limits,
        ..RunOptions::default()
    };
    let id = app::run_id(&app::world_bytes(w)?, seed, origin, &options);
    app::run_limits(&sampled, &run_options).map_err(|e| AppError::Sim {
        path: world.to_path_buf(),
        source: e.into(),
    })?;
    let run = |sink: &mut dyn TraceSink| {
        let mut summary = app::run(&sampled, &run_options, Some(sink))?;
        summary.episode = Some(i);
        Ok(summary)
    };
    let mut episode = episode_json(&id, origin, seed, i, run_seed, &params, &values);
    let mut inadmissible = Vec::new();
    let extra = |summary: &crate::Summary| -> app::Extra {
        inadmissible = match &subject {
            Subject::One(_) => sample::inadmissible_of(summary),
            Subject::Many(_) => subject.inadmissible(&sampled),
        };
        episode["inadmissible"] = inadmissible.clone().into();
        vec![("episode.json", format!("{episode:#}\n").into_bytes())]
    };
    let result = app::run_to_set(&dir, sampled_toml.as_bytes(), &id, run, extra)?;
    let drawn = Drawn {
        params: &params,
        values: &values,
        inadmissible: &inadmissible,
    };
    let report = compose(show, &result.summary, &dir, episode, drawn)?;
    Ok((result.summary.certified(), report))
}

/// The `episode.json` record of a replayed point (its `inadmissible` is filled after the run).
fn episode_json(
    id: &str,
    origin: Origin,
    seed: u64,
    i: u64,
    run_seed: u64,
    params: &[crate::world::stress::Parameter],
    values: &[f64],
) -> serde_json::Value {
    serde_json::json!({
        "run_id": id,
        "kind": match origin { Origin::FalsifyEval(_) => "falsify-eval", _ => "stress-episode" },
        "campaign_seed": seed,
        "episode": i,
        "run_seed": run_seed,
        "params": params
            .iter()
            .zip(values)
            .map(|(p, &v)| (p.name.clone(), v.into()))
            .collect::<serde_json::Map<String, serde_json::Value>>(),
        "inadmissible": [],
    })
}

/// What the CLI prints (the library only composes it): figures first if asked, then the
/// JSON object or the text report.
fn compose(
    show: ReplayShow,
    summary: &crate::Summary,
    dir: &Path,
    episode: serde_json::Value,
    drawn: Drawn<'_>,
) -> Result<String, AppError> {
    let figures = if show.plot {
        crate::report::plot::plot_dir(dir)?
    } else {
        Vec::new()
    };
    Ok(if show.json {
        let code = json::claim_code(summary.certified());
        let mut fields = json::run_fields(summary, dir, &figures);
        fields["episode"] = episode;
        format!("{}\n", json::object("run", code, fields))
    } else {
        text(summary, dir, &figures, &episode, drawn)
    })
}

/// What a replayed point drew.
struct Drawn<'a> {
    params: &'a [crate::world::stress::Parameter],
    values: &'a [f64],
    inadmissible: &'a [String],
}

/// The replay's text: figures, the point, the summary and what was written.
fn text(
    summary: &crate::Summary,
    dir: &Path,
    figures: &[PathBuf],
    episode: &serde_json::Value,
    drawn: Drawn<'_>,
) -> String {
    let mut report = String::new();
    for f in figures {
        let _ = writeln!(report, "  wrote {}", f.display());
    }
    let _ = writeln!(
        report,
        "episode {} of campaign seed {} (run seed {})",
        episode["episode"], episode["campaign_seed"], episode["run_seed"]
    );
    for (p, v) in drawn.params.iter().zip(drawn.values) {
        let _ = writeln!(report, "  {:<28} {v}", p.name);
    }
    for v in drawn.inadmissible {
        let _ = writeln!(report, "  inadmissible: {v}");
    }
    report.push_str(&summary.to_text());
    let _ = writeln!(
        report,
        "  wrote {}/trace.csv, summary.json, world.toml, episode.json and manifest.json",
        dir.display()
    );
    report
}
