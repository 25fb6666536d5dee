//! The one module tree of helpers every test binary shares: `cli` runs the `vcz` binary in
//! scratch folders; `script` and `oracle` feed the judge scripted motions and random shapes; `exact`
//! is the graze suite's exact distance oracle (integer arithmetic on f64 inputs);
//! `crowds` builds many-obstacle worlds (also `benches/check.rs`'s), `grid` many-body ones; `fuzz` mutates world text
//! and counts heap for `tests/fuzz_worlds.rs`.

// Each binary uses its own part of the tree.
#![allow(dead_code)]

pub mod cli;
pub mod crowds;
pub mod exact;
pub mod fuzz;
pub mod grid;
pub mod oracle;
pub mod script;
