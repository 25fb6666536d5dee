//! `vcz run FLEET --episode I`: one episode of a multi-body campaign replayed with its trace
//! into `stress-episode-I/`, its `world.toml` the sampled fleet (every body's draws applied,
//! the run seed as its seed), so `vcz run` on that file alone gives the same trace.

use super::replay::{ReplayShow, default_dir};
use crate::app::{self, AppError, Origin, json};
use crate::sim::{Limits, RunOptions};
use crate::stress::fleet as sample;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Replays episode `origin` of the fleet campaign `(world, seed)` into `out` (default
/// `out/NAME/stress-episode-I/`). Returns whether it is certified and the report to print.
pub fn replay(
    world: &Path,
    seed: Option<u64>,
    origin: Origin,
    out: Option<PathBuf>,
    unchecked: bool,
    show: ReplayShow,
    limits: Limits,
) -> Result<(bool, String), AppError> {
    let input = |message: &str| AppError::Input {
        path: world.to_path_buf(),
        message: message.into(),
    };
    let Origin::StressEpisode(i) = origin else {
        return Err(input(
            "`vcz falsify` takes one body: a multi-body world has stress episodes only",
        ));
    };
    let fleet = app::fleet::load_checked(world, unchecked)?;
    let seed = seed.unwrap_or(fleet.seed());
    let point = sample::episode_point(&fleet, seed, i)
        .ok_or_else(|| input("the world has no [stress] table, so it has no episodes"))?;
    let sampled = sample::apply(&fleet, &point);
    let dir = match out {
        Some(d) => d,
        None => default_dir(&app::default_out(&fleet.bodies[0])?, origin),
    };
    let options = RunOptions {
        seed: Some(point.run_seed),
        limits,
        ..RunOptions::default()
    };
    let bytes = std::fs::read(world).map_err(|source| {
        AppError::World(crate::world::WorldError::Io {
            path: world.to_path_buf(),
            source,
        })
    })?;
    let id = app::run_id(&bytes, seed, origin, &options);
    let toml = sampled
        .to_toml()
        .map_err(|e| input(&format!("cannot write the sampled world: {e}")))?;
    let summary = app::fleet::run_to_set(&dir, toml.as_bytes(), &id, &sampled, &options)?;
    let figures = if show.plot {
        crate::report::plot::plot_dir(&dir)?
    } else {
        Vec::new()
    };
    let holds = summary.certified();
    if show.json {
        let code = json::claim_code(holds);
        let mut fields = json::run_fields(&summary, &dir, &figures);
        fields["episode"] = serde_json::json!({
            "campaign_seed": seed,
            "episode": i,
            "run_seed": point.run_seed,
            "params": point.params.iter().zip(&point.values)
                .map(|(p, &v)| (p.name.clone(), v.into()))
                .collect::<serde_json::Map<String, serde_json::Value>>(),
            "inadmissible": sample::inadmissible(&sampled),
        });
        return Ok((holds, format!("{}\n", json::object("run", code, fields))));
    }
    let episode = (seed, i, &point, &sampled);
    Ok((holds, text_report(episode, &summary, &dir, &figures)))
}

/// The terminal report of a replayed fleet episode: figures, the drawn values, any broken
/// premise, the summary and what was written.
fn text_report(
    (seed, i, point, sampled): (u64, u64, &sample::FleetPoint, &crate::world::bodies::Fleet),
    summary: &crate::Summary,
    dir: &Path,
    figures: &[PathBuf],
) -> String {
    let mut report = String::new();
    for f in figures {
        let _ = writeln!(report, "  wrote {}", f.display());
    }
    let _ = writeln!(
        report,
        "episode {i} of campaign seed {seed} (run seed {})",
        point.run_seed
    );
    for (p, v) in point.params.iter().zip(&point.values) {
        let _ = writeln!(report, "  {:<28} {v}", p.name);
    }
    for v in sample::inadmissible(sampled) {
        let _ = writeln!(report, "  inadmissible: {v}");
    }
    report.push_str(&summary.to_text());
    let _ = writeln!(
        report,
        "  wrote {}/trace.csv, summary.json, world.toml and manifest.json",
        dir.display()
    );
    report
}
