//! `vcz run` and the commands about one run or a list of worlds: plot, replay, certify,
//! compare. Their argument types, and what each prints.

use super::stress::LimitArgs;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use vcz::app::{self, AppError};
use vcz::report::ReportError;
use vcz::report::trace::{Layout, TraceRow, TraceSink};
use vcz::sim::{ControllerKind, RunOptions};

/// Raised by Ctrl-C or SIGTERM during `vcz run`.
static STOP: AtomicBool = AtomicBool::new(false);
/// Set while a run streams its trace through [`Stoppable`], which ends it cleanly;
/// otherwise (a fleet, a replay, a second signal) the handler exits at once, and the next run
/// cleans the temporary folder, as after a kill.
static WATCHED: AtomicBool = AtomicBool::new(false);

/// Ctrl-C and SIGTERM end `vcz run` with exit code 130, its folder whole (README, exit codes).
fn install_stop() {
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) || !WATCHED.load(Ordering::SeqCst) {
            std::process::exit(i32::from(app::exit::INTERRUPTED));
        }
    });
}

/// A trace sink that fails its next row once [`STOP`] is raised: the run then ends with an
/// error, its set writer removes the partial trace, and the folder keeps its older set.
struct Stoppable<'a>(&'a mut dyn TraceSink);

impl TraceSink for Stoppable<'_> {
    fn begin(&mut self, layout: Layout, rows: usize) -> Result<(), ReportError> {
        self.0.begin(layout, rows)
    }

    fn record(&mut self, row: &TraceRow<'_>) -> Result<(), ReportError> {
        if STOP.load(Ordering::SeqCst) {
            return Err(ReportError::Io {
                path: "trace.csv".into(),
                source: std::io::ErrorKind::Interrupted.into(),
            });
        }
        self.0.record(row)
    }
}

/// Exit code 130 and what the folder holds, once stopped (`placed`: the new set made it).
fn stopped(dir: &std::path::Path, placed: bool) -> ExitCode {
    if placed {
        eprintln!(
            "stopped after the run: {} holds its whole new set",
            dir.display()
        );
    } else {
        eprintln!(
            "stopped: the partial trace was removed; {} keeps what it held",
            dir.display()
        );
    }
    ExitCode::from(app::exit::INTERRUPTED)
}

/// `vcz run`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// The world file.
    pub world: PathBuf,
    /// Output folder (default out/<world name>/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary JSON instead of the readable summary.
    #[arg(long)]
    pub json: bool,
    /// Seed override.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run even if the world violates the method's assumptions.
    #[arg(long)]
    pub unchecked: bool,
    /// Also draw the figures (PNG and SVG) next to the trace.
    #[arg(long)]
    pub plot: bool,
    /// Which controller drives the body.
    #[arg(long, value_enum, default_value_t = ControllerArg::Vcz)]
    pub controller: ControllerArg,
    /// Replay episode I of the world's stress campaign (seeded by --seed) with its trace,
    /// into out/<name>/stress-episode-I/.
    #[arg(long, value_name = "I", conflicts_with = "eval")]
    pub episode: Option<u64>,
    /// Replay evaluation K of `vcz falsify` (as its printed command gives it), into
    /// out/<name>/falsify-eval-K/.
    #[arg(long, value_name = "K")]
    pub eval: Option<u64>,
    /// Which obstacles' distances `d<j>`, `s<j>` trace.csv gives: all, or only those within the
    /// judge's broad-phase margin (NaN for the others; the certificate is the same).
    #[arg(long, value_enum, default_value_t = TraceDistancesArg::All)]
    pub trace_distances: TraceDistancesArg,
    /// Threads for the bodies' controllers at each sample, 1..=256; the trace and summary are
    /// the same bit for bit on any number.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = threads_arg())]
    pub threads: usize,
    /// Only these obstacles' columns (pose, `d<j>`, `s<j>`) in trace.csv: their names, or
    /// `#j` for the j-th, comma-separated (`none`: no obstacle's). For big runs with many far
    /// obstacles; the certificate and the summary are the same.
    #[arg(long, value_name = "NAMES", conflicts_with_all = ["episode", "eval"])]
    pub trace_obstacles: Option<String>,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// `--threads`: 1..=256 threads for the bodies' act stage (`RunOptions::threads`).
pub fn threads_arg() -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::new().range(1..=256)
}

/// `--trace-distances` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TraceDistancesArg {
    /// Every obstacle at every row.
    All,
    /// Only obstacles the judge's broad phase did not prune (NaN for far ones).
    Near,
}

impl From<TraceDistancesArg> for vcz::report::trace::Distances {
    fn from(d: TraceDistancesArg) -> Self {
        match d {
            TraceDistancesArg::All => vcz::report::trace::Distances::All,
            TraceDistancesArg::Near => vcz::report::trace::Distances::Near,
        }
    }
}

/// `--obstacles` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ObstaclesArg {
    /// Bounding balls (the paper's Assumption 2.1).
    Ball,
    /// True convex parts.
    Shape,
}

impl From<ObstaclesArg> for vcz::world::ObstacleModel {
    fn from(o: ObstaclesArg) -> Self {
        match o {
            ObstaclesArg::Ball => vcz::world::ObstacleModel::Ball,
            ObstaclesArg::Shape => vcz::world::ObstacleModel::Shape,
        }
    }
}

/// `--controller` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ControllerArg {
    /// VCZ-CBF (the method under test).
    Vcz,
    /// Goal seeking with no barrier.
    Nominal,
    /// CBF-QP on an assumed unit-mass double integrator, no confinement.
    CbfModel,
}

impl From<ControllerArg> for ControllerKind {
    fn from(c: ControllerArg) -> Self {
        match c {
            ControllerArg::Vcz => ControllerKind::Vcz,
            ControllerArg::Nominal => ControllerKind::Nominal,
            ControllerArg::CbfModel => ControllerKind::CbfModel,
        }
    }
}

/// `vcz run`: one world (or one campaign point) into its result set.
pub fn run(a: RunArgs) -> Result<ExitCode, AppError> {
    let RunArgs {
        world,
        out,
        json,
        seed,
        unchecked,
        plot,
        controller,
        episode,
        eval,
        trace_distances,
        threads,
        trace_obstacles,
        limits,
    } = a;
    let trace_distances = trace_distances.into();
    let limits = limits.limits();
    install_stop();
    let origin = match (episode, eval) {
        (Some(i), _) => Some(app::Origin::StressEpisode(i)),
        (None, Some(k)) => Some(app::Origin::FalsifyEval(k)),
        (None, None) => None,
    };
    if let Some(origin) = origin {
        let show = app::replay::ReplayShow { json, plot };
        let (holds, report) =
            app::replay::replay(&world, seed, origin, out, unchecked, show, limits)?;
        print!("{report}");
        return Ok(app::claim(holds));
    }
    let fleet = app::load(&world, unchecked)?;
    let options = RunOptions {
        record_trace: true,
        seed,
        controller: controller.into(),
        limits,
        trace_distances,
        threads,
        trace_obstacles: match &trace_obstacles {
            Some(names) => Some(app::trace_pick(&fleet, names)?),
            None => None,
        },
        ..RunOptions::default()
    };
    let dir = match out {
        Some(d) => d,
        None => app::default_out(&fleet.bodies[0])?,
    };
    let bytes = app::world_bytes(&fleet.bodies[0])?;
    let seed = options.seed.unwrap_or(fleet.seed());
    let id = app::run_id(&bytes, seed, app::Origin::Run, &options);
    app::run_limits(&fleet, &options).map_err(|e| AppError::Sim {
        path: fleet.source.clone(),
        source: e.into(),
    })?;
    let run = |sink: &mut dyn TraceSink| app::run(&fleet, &options, Some(&mut Stoppable(sink)));
    WATCHED.store(true, Ordering::SeqCst);
    let pick = options.trace_obstacles.as_ref();
    let result = app::run_to_set_picked(&dir, (&bytes, &id), pick, run, |_| Vec::new());
    WATCHED.store(false, Ordering::SeqCst);
    if STOP.load(Ordering::SeqCst) {
        return Ok(stopped(&dir, result.is_ok()));
    }
    show(&result?.summary, &dir, plot, json)
}

/// A finished run's figures (with `--plot`), its summary as text or JSON, and its exit code.
fn show(
    summary: &vcz::Summary,
    dir: &std::path::Path,
    plot: bool,
    json: bool,
) -> Result<ExitCode, AppError> {
    let figures = if plot {
        vcz::report::plot::plot_dir(dir)?
    } else {
        Vec::new()
    };
    if json {
        let (code, text) = app::json::run(summary, dir, &figures);
        println!("{text}");
        return Ok(ExitCode::from(code));
    }
    for f in &figures {
        println!("  wrote {}", f.display());
    }
    print!("{}", summary.to_text());
    println!(
        "  wrote {}/trace.csv, summary.json, world.toml and manifest.json",
        dir.display()
    );
    Ok(app::claim(summary.certified()))
}

/// `vcz plot`: a campaign folder (it has campaign.json) or a single run's result set.
pub fn plot(dir: &std::path::Path) -> Result<ExitCode, AppError> {
    let files = if dir.join("campaign.json").is_file() {
        // A folder whose lines are not all its campaign's is no campaign to draw.
        vcz::stress::folder::check_lines(dir)?;
        vcz::report::plot::plot_campaign(dir)?
    } else {
        vcz::report::plot::plot_dir(dir)?
    };
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `vcz replay`: the replay page of a finished run.
pub fn replay(dir: &std::path::Path) -> Result<ExitCode, AppError> {
    if dir.join("campaign.json").is_file() {
        vcz::stress::folder::check_lines(dir)?;
    }
    let f = vcz::report::replay::write_replay(dir)?;
    println!("wrote {}", f.display());
    Ok(ExitCode::SUCCESS)
}

/// `vcz certify`: certify each world, optionally write JUnit, then print the table or JSON.
pub fn certify(
    worlds: &[PathBuf],
    json: bool,
    junit: Option<&std::path::Path>,
    (unchecked, threads): (bool, usize),
    limits: &LimitArgs,
) -> Result<ExitCode, AppError> {
    let rows = app::certify_all_on(worlds, limits.limits(), unchecked, threads);
    if let Some(file) = junit {
        vcz::report::write_atomic(file, vcz::report::junit::certify(&rows).as_bytes())?;
    }
    if json {
        println!("{}", app::certify_json(&rows));
    } else {
        print!("{}", app::certify_table(&rows));
    }
    Ok(app::claim(app::certify_holds(&rows)))
}

/// `vcz compare --obstacles`: the VCZ controller under each obstacle model, judged alike.
pub fn compare_models(
    world: &std::path::Path,
    json: bool,
    obstacles: Vec<ObstaclesArg>,
    limits: &LimitArgs,
) -> Result<ExitCode, AppError> {
    let fleet = app::load(world, true)?;
    let Some(w) = fleet.single() else {
        return Err(AppError::Input {
            path: world.to_path_buf(),
            message: format!(
                "`vcz compare --obstacles` compares obstacle models on one body, and this \
                 world has {} (`vcz compare` runs every controller on every body)",
                fleet.body_count()
            ),
        });
    };
    let models: Vec<_> = obstacles.into_iter().map(Into::into).collect();
    let rows = app::models::compare_models(w, &models, limits.limits())?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&rows).unwrap_or_default()
        );
    } else {
        print!("{}", app::models::models_table(w, &rows));
    }
    // The claim: every model the world's assumptions admit is certified.
    Ok(app::claim(rows.iter().all(|r| {
        r.summary.certified()
            || !r.summary.guarantee.is_intact() && r.summary.assumptions.iter().any(|a| !a.holds)
    })))
}

/// `vcz compare`: vcz, cbf-model and nominal on one world.
pub fn compare(
    world: &std::path::Path,
    json: bool,
    unchecked: bool,
    limits: &LimitArgs,
) -> Result<ExitCode, AppError> {
    let fleet = app::load(world, unchecked)?;
    let rows = app::compare_fleet(&fleet, limits.limits())?;
    let named = (fleet.name, fleet.description);
    if json {
        println!("{}", app::compare_json(&rows));
    } else {
        print!("{}", app::compare_table_of((&named.0, &named.1), &rows));
    }
    Ok(app::claim(app::compare_holds(&rows)))
}
