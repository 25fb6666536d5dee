//! # vcz: a testbed for Virtual Confinement Zone control barrier functions
//!
//! The pipeline, one way (DESIGN §3):
//!
//! ```text
//! world (TOML) ──► control (math only)   ──┐
//!              └─► plant (ODE or rapier) ──┴─► sim (the loop) ──► certify (parry judge)
//!                                                             └─► report (trace, summary)
//! ```
//!
//! - [`world`]: the scenario file, its validation and the paper's assumptions.
//! - [`control`]: the CBF-QP on the zone center `c` (paper eq. 9) and the confinement laws
//!   (eq. 10, and the force-level cascade). It sees an [`control::Observation`], never the engine.
//! - [`plant`]: the unknown system.
//! - [`certify`]: the judge. It reads true shapes and engine poses, never the controller.
//! - [`sim`]: the loop that joins them.
//! - [`report`]: `trace.csv` and `summary.json`.
//! - [`testbed`]: [`Testbed`], your own controller run, certified, compared, stressed and
//!   falsified like the built-in ones.

#![warn(missing_docs)]

pub mod app;
pub mod certify;
pub mod control;
pub mod plant;
pub mod report;
pub mod sim;
pub mod stats;
pub mod stress;
pub mod testbed;
pub mod world;

pub use certify::{Certificate, Verdict};
pub use report::summary::Summary;
pub use sim::ControllerFactory;
pub use testbed::Testbed;
pub use world::World;

/// Runs the world file at `path` with its VCZ-CBF controller (after checking the method's
/// assumptions) and returns the summary: `verdict` is the judge's, `guarantee` the method's.
///
/// ```no_run
/// let summary = vcz::certify_world("worlds/paper.toml").unwrap();
/// assert_eq!(summary.verdict, vcz::Verdict::Certified);
/// ```
pub fn certify_world(path: impl AsRef<std::path::Path>) -> Result<Summary, app::AppError> {
    let world = app::load_checked(path.as_ref(), false)?;
    Ok(app::run_world(&world, &sim::RunOptions::default())?.summary)
}

/// `Ok` when both facts hold: the judge certified the geometry (`verdict`), and the method's
/// own promise held (`guarantee` intact: no saturation, slack, QP fallback, lost confinement
/// or broken assumption). Otherwise every reason, in words.
pub fn check_certified(summary: &Summary) -> Result<(), String> {
    let mut why = Vec::new();
    if summary.verdict != Verdict::Certified {
        why.push(format!("verdict is {}", summary.verdict));
    }
    if !summary.guarantee.is_intact() {
        why.push(format!("the guarantee is {}", summary.guarantee.describe()));
    }
    if let Some(e) = &summary.plant_error {
        why.push(format!(
            "the plant failed at step {} (t = {:.4}): {}",
            e.step, e.time, e.message
        ));
    }
    if why.is_empty() {
        return Ok(());
    }
    why.extend(summary.notes.iter().cloned());
    Err(format!(
        "world {} is not certified:\n  - {}",
        summary.world,
        why.join("\n  - ")
    ))
}

/// Asserts in one line that a world file runs certified: `vcz::assert_certified!("worlds/x.toml");`
#[macro_export]
macro_rules! assert_certified {
    ($path:expr) => {
        match $crate::certify_world($path) {
            Ok(summary) => {
                if let Err(why) = $crate::check_certified(&summary) {
                    panic!("{why}");
                }
            }
            Err(e) => panic!("{}", e),
        }
    };
}
