//! The binary's command-line layer: the campaign subcommands, exit codes and Ctrl-C. The
//! library returns values and errors; only this layer (and `main.rs`) prints or exits.

pub mod run;
pub mod stress;
pub mod suite;
pub mod world;

pub use vcz::app::{claim, exit};
