//! `vcz run WORLD --episode I` and `--eval K`: one campaign point of a world of one body or
//! several replayed with its trace, into a folder of its own kind (`stress-episode-I/` or
//! `falsify-eval-K/`).

use crate::app::{self, AppError, Origin, json};
use crate::report::trace::TraceSink;
use crate::sim::{self, Limits, RunOptions};
use crate::stress::fleet as fleet_sample;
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

/// A campaign point drawn and ready to run, of one body or several: how a point is drawn
/// and applied differs by world type (`stress::sample`, `stress::fleet`); from here on
/// [`replay`] takes one path.
struct Prepared {
    seed: u64,
    run_seed: u64,
    params: Vec<crate::world::stress::Parameter>,
    values: Vec<f64>,
    /// Broken premises of the sampled world, if known before the run (else the run's
    /// summary says them).
    inadmissible: Option<Vec<String>>,
    toml: String,
    id: String,
    /// The world's output folder (`out/NAME`).
    base: PathBuf,
    run: RunPoint,
}

/// A prepared point's run into a trace sink.
type RunPoint = Box<dyn FnOnce(&mut dyn TraceSink) -> Result<crate::Summary, AppError>>;

fn input(world: &Path, message: &str) -> AppError {
    AppError::Input {
        path: world.to_path_buf(),
        message: message.into(),
    }
}

/// Which point of which campaign to replay, and how.
#[derive(Clone, Copy)]
struct Ask<'a> {
    world: &'a Path,
    seed: Option<u64>,
    origin: Origin,
    unchecked: bool,
    limits: Limits,
}

const NO_EPISODES: &str = "the world has no [stress] table, so it has no episodes";

/// Point `origin` of a one-body world's campaign.
fn prepare_one(ask: &Ask<'_>) -> Result<Prepared, AppError> {
    let Ask {
        world,
        seed,
        origin,
        unchecked,
        limits,
    } = *ask;
    let w = app::load_checked(world, unchecked)?;
    let seed = seed.unwrap_or(w.seed);
    let i = index(origin);
    let base = RunOptions {
        limits,
        ..RunOptions::default()
    };
    let (params, run_seed, values) =
        sample::episode_point(&w, seed, i).ok_or_else(|| input(world, NO_EPISODES))?;
    let (sampled, run_options) = sample::prepare(&w, &params, &values, run_seed, &base);
    let options = RunOptions {
        record_trace: true,
        limits,
        ..RunOptions::default()
    };
    let id = app::run_id(&app::world_bytes(&w)?, seed, origin, &options);
    let toml = toml::to_string(&sampled)
        .map_err(|e| input(world, &format!("cannot write the sampled world: {e}")))?;
    app::preflight(&sampled, &run_options)?;
    let path = world.to_path_buf();
    let run = move |sink: &mut dyn TraceSink| {
        let mut summary = sim::run_into(&sampled, &run_options, sink)
            .map_err(|source| AppError::Sim { path, source })?;
        summary.episode = Some(i);
        Ok(summary)
    };
    Ok(Prepared {
        seed,
        run_seed,
        params,
        values,
        inadmissible: None,
        toml,
        id,
        base: app::default_out(&w)?,
        run: Box::new(run),
    })
}

/// Episode `origin` of a multi-body world's campaign (stress episodes only).
fn prepare_many(ask: &Ask<'_>) -> Result<Prepared, AppError> {
    let world = ask.world;
    let Origin::StressEpisode(i) = ask.origin else {
        return Err(input(
            world,
            "`vcz falsify` takes one body: a multi-body world has stress episodes only",
        ));
    };
    let fleet = app::fleet::load_checked(world, ask.unchecked)?;
    let seed = ask.seed.unwrap_or(fleet.seed());
    let point =
        fleet_sample::episode_point(&fleet, seed, i).ok_or_else(|| input(world, NO_EPISODES))?;
    let sampled = fleet_sample::apply(&fleet, &point);
    let options = RunOptions {
        seed: Some(point.run_seed),
        limits: ask.limits,
        ..RunOptions::default()
    };
    let bytes = std::fs::read(world).map_err(|source| {
        AppError::World(crate::world::WorldError::Io {
            path: world.to_path_buf(),
            source,
        })
    })?;
    let toml = sampled
        .to_toml()
        .map_err(|e| input(world, &format!("cannot write the sampled world: {e}")))?;
    let base = app::default_out(&fleet.bodies[0])?;
    let inadmissible = Some(fleet_sample::inadmissible(&sampled));
    let id = app::run_id(&bytes, seed, ask.origin, &options);
    let run = move |sink: &mut dyn TraceSink| {
        crate::sim::run_fleet(&sampled, &options, Some(sink)).map_err(|source| AppError::Sim {
            path: sampled.source.clone(),
            source,
        })
    };
    Ok(Prepared {
        seed,
        run_seed: point.run_seed,
        id,
        params: point.params,
        values: point.values,
        inadmissible,
        toml,
        base,
        run: Box::new(run),
    })
}

/// Replays point `origin` of the campaign `(world, seed)` with its trace, into `out`
/// (default [`default_dir`] under out/WORLD), for a world of one body or several.
/// `world.toml` there is the sampled world with its run seed and `[imperfections]` (every
/// body's draws applied): `vcz run` on it alone gives the same trace. `episode.json` holds
/// the campaign seed, the index and the drawn values. Returns whether the replayed run is
/// certified (the job's claim) and the report to print.
pub fn replay(
    world: &Path,
    seed: Option<u64>,
    origin: Origin,
    out: Option<PathBuf>,
    unchecked: bool,
    show: ReplayShow,
    limits: Limits,
) -> Result<(bool, String), AppError> {
    // Which sampling applies; one world type for any number of bodies will make it one.
    let ask = Ask {
        world,
        seed,
        origin,
        unchecked,
        limits,
    };
    let p = if crate::world::bodies::is_multi_body_file(world) {
        prepare_many(&ask)?
    } else {
        prepare_one(&ask)?
    };
    let i = index(origin);
    let dir = out.unwrap_or_else(|| default_dir(&p.base, origin));
    let mut episode = episode_json(&p.id, origin, p.seed, i, p.run_seed, &p.params, &p.values);
    let mut inadmissible = Vec::new();
    let known = p.inadmissible;
    let extra = |summary: &crate::Summary| -> app::Extra {
        inadmissible = known.unwrap_or_else(|| sample::inadmissible_of(summary));
        episode["inadmissible"] = inadmissible.clone().into();
        vec![("episode.json", format!("{episode:#}\n").into_bytes())]
    };
    let result = app::run_to_set(&dir, p.toml.as_bytes(), &p.id, p.run, extra)?;
    let drawn = Drawn {
        params: &p.params,
        values: &p.values,
        inadmissible: &inadmissible,
    };
    let report = compose(show, &result.summary, &dir, episode, drawn)?;
    let holds = crate::check_certified(&result.summary).is_ok();
    Ok((holds, report))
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
        let code = json::claim_code(crate::check_certified(summary).is_ok());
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
