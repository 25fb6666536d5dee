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

pub mod app;
pub mod certify;
pub mod control;
pub mod plant;
pub mod report;
pub mod sim;
pub mod world;

pub use certify::{Certificate, Verdict};
pub use report::summary::Summary;
pub use world::World;
