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
//!
//! ## The shape barrier
//!
//! Under `controller.obstacles = "shape"` each convex part `O_j` of an obstacle (a circle, box,
//! capsule or convex polygon; a wall or compound gives one part per piece) is one avoid row in
//! place of eq. 6:
//!
//! ```text
//! h_j(c, t)   = d(c, O_j(t)) - (r_c + R_a + (|u_c| + |b_j'| + |w_j| rho_j) h / 2)
//! dh_j/dc     = n                          (unit normal at the closest point p*)
//! dh_j/dt     = -n . (b_j' + w_j x (p* - b_j))
//! ```
//!
//! `d` is the signed distance from the zone centre to the part at its pose from the motion law
//! (negative inside), `b_j` the obstacle's reference point, which moves at `b_j'` and turns at
//! `w_j`, and `R_a` the body's bounding radius (the body's shape is not used). The last term of
//! the margin is the sampling inflation of the ball model, `(|u_c| + |b'|) h / 2`, with the
//! speed of the part's farthest point (`rho_j` from `b_j`) in place of the centre's: how far the
//! zone and the part can close in over half a controller period. Outside a convex set `d` is
//! differentiable with gradient `n = (c - p*) / d`; as the part moves rigidly, the surface point
//! under the zone moves at `b_j' + w_j x (p* - b_j)`, and only its normal component changes
//! `d` to first order. `h_j >= 0` keeps the zone, and so the body inside it, `R_a` clear of the
//! true part, which the judge (parry) then measures. The geometry is the controller's own
//! ([`control::shape`]), tested against parry in `tests/control_shapes.rs`.

#![warn(missing_docs)]

pub mod app;
pub mod certify;
pub mod control;
pub mod plant;
pub mod report;
pub mod requirement;
pub mod sim;
mod stamped;
pub mod stats;
pub mod stress;
pub mod suite;
pub mod testbed;
pub mod world;

pub use certify::{Certificate, Verdict};
pub use report::summary::Summary;
pub use sim::ControllerFactory;
pub use testbed::Testbed;
pub use world::World;

/// nalgebra, the linear algebra of [`control::Observation`] and [`control::Action`]: a crate
/// with its own controller can use `vcz::na::Vector2` and need no dependency of its own.
pub use nalgebra as na;

/// Runs the world file at `path` (one body or several) with its VCZ-CBF controller (after
/// checking the method's assumptions) and returns the summary: `verdict` is the judge's,
/// `guarantee` the method's; [`Summary::certified`] joins both, and every body's and the
/// pairs' for several.
///
/// ```no_run
/// let summary = vcz::certify_world("worlds/paper.toml").unwrap();
/// assert_eq!(summary.verdict, vcz::Verdict::Certified);
/// ```
pub fn certify_world(path: impl AsRef<std::path::Path>) -> Result<Summary, app::AppError> {
    let path = path.as_ref();
    let fleet = world::bodies::Fleet::load(path)?;
    let violations = world::assumptions::check_all(&fleet);
    if !violations.is_empty() {
        return Err(app::AppError::Assumptions {
            path: path.to_path_buf(),
            violations,
        });
    }
    sim::run_fleet(&fleet, &sim::RunOptions::default(), None).map_err(|source| app::AppError::Sim {
        path: path.to_path_buf(),
        source,
    })
}

/// [`certify_world`], under the name earlier releases gave it for `[[bodies]]` files: every
/// world file is one type now.
pub fn certify_fleet(path: impl AsRef<std::path::Path>) -> Result<Summary, app::AppError> {
    certify_world(path)
}

/// `Ok` when both facts hold: the judge certified the geometry (`verdict`), and the method's
/// own promise held (`guarantee` intact: no saturation, slack, QP fallback, lost confinement
/// or broken assumption). Otherwise every reason, in words.
pub fn check_certified(summary: &Summary) -> Result<(), String> {
    let why = summary.why_not_certified();
    not_certified(&format!("world {}", summary.world), why, summary)
}

/// `Ok` without a reason; else `RUN is not certified`, every reason and then the notes.
pub(crate) fn not_certified(
    run: &str,
    mut why: Vec<String>,
    summary: &Summary,
) -> Result<(), String> {
    if why.is_empty() {
        return Ok(());
    }
    why.extend(summary.notes.iter().cloned());
    Err(format!(
        "{run} is not certified:\n  - {}",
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
