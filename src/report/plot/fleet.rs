//! Figures of a multi-body run (`[[bodies]]` worlds): every body, zone and target in its own
//! colour ([`super::style::body_color`]).

pub mod data;
mod plane;

pub use data::{BodyTrack, FleetData, is_fleet_dir};
pub use plane::FleetTrajectory;
