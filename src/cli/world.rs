//! The world commands: `vcz check`, `vcz tune` and `vcz calibrate`, their printing and exit
//! codes.

use super::stress::LimitArgs;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use vcz::app::{self, AppError};

/// `vcz check`: each world's violations and warnings in words; non-zero exit on a
/// violation (or, with `--strict`, a warning).
pub fn check(worlds: &[PathBuf], strict: bool, limits: &LimitArgs) -> ExitCode {
    let mut bad = false;
    for (path, res) in app::check(worlds, limits.limits()) {
        match res {
            Ok(r) => {
                let n = r.violations.len();
                let w = r.warnings.len();
                bad |= n > 0 || (strict && w > 0);
                match (n, w) {
                    (0, 0) => println!("{}: ok", path.display()),
                    (0, w) => println!("{}: ok, {w} warning(s)", path.display()),
                    (n, 0) => println!("{}: {n} violation(s)", path.display()),
                    (n, w) => {
                        println!("{}: {n} violation(s), {w} warning(s)", path.display())
                    }
                }
                for x in r.violations {
                    println!("  - {x}");
                }
                for x in r.warnings {
                    println!("  - {x}");
                }
            }
            Err(e) => {
                bad = true;
                println!("{e}");
            }
        }
    }
    if bad {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// `vcz tune`'s arguments.
pub struct TuneArgs {
    pub world: PathBuf,
    pub out: Option<PathBuf>,
    pub opts: vcz::stress::tune::Options,
    pub unchecked: bool,
}

/// `vcz tune`: the search, the tuned world written beside the original, and the rates.
pub fn tune(a: TuneArgs) -> Result<ExitCode, AppError> {
    use std::sync::atomic::{AtomicBool, Ordering};
    static STOP: AtomicBool = AtomicBool::new(false);
    let w = vcz::stress::Subject::of(app::load(&a.world, a.unchecked)?);
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| a.world.with_extension("tuned.toml"));
    let input = |message: String| AppError::Input {
        path: out.clone(),
        message,
    };
    writable(&out).map_err(input)?;
    let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst));
    let r =
        vcz::stress::tune::tune_subject(&w, &a.opts, &STOP).map_err(|e| input(e.to_string()))?;
    write_tuned(&a.world, &out, &r).map_err(input)?;
    print_tuned(&a, &r);
    println!("  wrote {}", out.display());
    Ok(if r.interrupted {
        ExitCode::from(super::exit::INTERRUPTED)
    } else {
        ExitCode::SUCCESS
    })
}

/// Whether the tuned file can be written at `out`: checked before the search, not found out
/// after it (tune never writes over a file).
fn writable(out: &Path) -> Result<(), String> {
    if out.exists() {
        return Err("exists; tune never writes over a file (choose another --out)".into());
    }
    let folder = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !folder.is_dir() {
        return Err(format!(
            "cannot be written: the folder {} does not exist (create it, or choose another --out)",
            folder.display()
        ));
    }
    Ok(())
}

/// Writes the source file with the tuned numbers replaced in place (comments and layout
/// kept), checked to load as the very world the search tuned. Nothing but the tuned numbers
/// changes (issue #26): how the file was tuned is printed, not written.
fn write_tuned(world: &Path, out: &Path, r: &vcz::stress::tune::Report) -> Result<(), String> {
    let source = std::fs::read_to_string(world).map_err(|e| e.to_string())?;
    let gains = vcz::stress::tune::subject_gains(&r.world).map_err(|e| e.to_string())?;
    let text = vcz::stress::tune::with_gains_text(&source, &gains)?;
    let reread = vcz::world::bodies::Fleet::parse(&text, out).map_err(|e| e.to_string())?;
    let reread = vcz::stress::Subject::of(reread);
    if vcz::stress::tune::subject_gains(&reread).ok().as_ref() != Some(&gains) {
        return Err("the edited file does not hold the tuned gains".into());
    }
    std::fs::write(out, &text).map_err(|e| e.to_string())
}

/// The gains before and after, and the certified rates on both seeds.
fn print_tuned(a: &TuneArgs, r: &vcz::stress::tune::Report) {
    let show = |g: &vcz::stress::tune::Gains| {
        g.names
            .iter()
            .zip(&g.values)
            .map(|(n, v)| format!("{n} = {v:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let rate = |r: &vcz::stress::stats::Rate| match (r.rate, r.wilson95) {
        (Some(p), Some([lo, hi])) => format!(
            "{} of {} admissible ({:.1} %, Wilson 95 % [{:.1}, {:.1}])",
            r.count,
            r.of,
            100.0 * p,
            100.0 * lo,
            100.0 * hi
        ),
        _ => "no admissible episode".into(),
    };
    println!("original  {}", show(&r.original));
    println!("tuned     {}", show(&r.tuned));
    println!(
        "tuning seed {}:   before {}",
        a.opts.seed,
        rate(&r.original_tuning.rate)
    );
    println!("                  after  {}", rate(&r.tuned_tuning.rate));
    println!("{}", ties(r));
    println!(
        "evaluation seed {}: before {}",
        a.opts.eval_seed,
        rate(&r.before)
    );
    println!("                  after  {}", rate(&r.after));
    println!(
        "{} candidates, {} episodes in all{}",
        r.candidates,
        r.episodes,
        if r.interrupted { " (interrupted)" } else { "" }
    );
}

/// The line on ties: how many candidates certified the winner's fraction, and the margins
/// that chose among them.
fn ties(r: &vcz::stress::tune::Report) -> String {
    let s = &r.tuned_tuning;
    let pc = s
        .rate
        .rate
        .map_or("no".into(), |p| format!("{:.1} %", 100.0 * p));
    let margin = match (s.xi_margin, s.clearance) {
        (Some(x), Some(c)) => {
            format!("worst 1 - max(xi1, xi2) {x:.4}, then smallest clearance {c:.4} m")
        }
        _ => "no certified episode to measure".into(),
    };
    format!(
        "tied              {} of {} candidates certified {pc}; the winner has the larger \
         margin ({margin})",
        r.tied, r.candidates
    )
}

/// `vcz calibrate`: how often each pre-flight warning foretold a failure, as a Markdown table.
pub fn calibrate(
    worlds: &[PathBuf],
    campaign: &[PathBuf],
    runs: u64,
    seed: u64,
    gaps: bool,
    limits: LimitArgs,
) -> Result<ExitCode, AppError> {
    use vcz::stress::calibrate;
    let limits = limits.limits();
    let mut cases = Vec::new();
    let mut skipped = 0;
    // Why each left-out world predicts nothing, said when no case at all is left.
    let mut why = Vec::new();
    for p in worlds {
        // A file that does not load, violates an assumption or passes a limit predicts nothing.
        let w = match vcz::world::bodies::Fleet::load(p) {
            Ok(f) => vcz::stress::Subject::of(f),
            Err(e) => {
                skipped += 1;
                why.push(e.to_string());
                continue;
            }
        };
        if let Err(e) = w.preflight(limits) {
            skipped += 1;
            why.push(e.to_string());
            continue;
        }
        match calibrate::world_case_of(&w, limits) {
            Some(c) => cases.push(c),
            None => {
                skipped += 1;
                why.push(format!(
                    "{}: violates an assumption or cannot run",
                    p.display()
                ));
            }
        }
    }
    for p in campaign {
        let w = vcz::stress::Subject::of(vcz::world::bodies::Fleet::load(p)?);
        w.preflight(limits)?;
        cases.extend(calibrate::campaign_cases_of(&w, seed, runs, limits));
    }
    if cases.is_empty() {
        return Err(vcz::stress::StressError::Usage(format!(
            "calibrate ran no case, so it has nothing to tabulate{}",
            why.iter().map(|w| format!("\n  - {w}")).collect::<String>()
        ))
        .into());
    }
    let rows = calibrate::tabulate(&cases);
    print!("{}", calibrate::markdown(&rows, cases.len()));
    if skipped > 0 {
        println!(
            "  ({skipped} world file(s) left out: they do not load, violate an assumption or cannot run)"
        );
    }
    if gaps {
        for c in cases.iter().filter(|c| !c.success && c.warned.is_empty()) {
            println!("  failed without a warning: {}", c.label);
        }
    }
    Ok(ExitCode::SUCCESS)
}
