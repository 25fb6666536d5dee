//! The binary's command-line layer: the campaign subcommands, exit codes and Ctrl-C. The
//! library returns values and errors; only this layer (and `main.rs`) prints or exits.

pub mod stress;

/// The exit codes `run`, `compare`, `stress`, `falsify` and `certify` share (README,
/// Commands): a CI job reads the job's claim from the code alone.
pub mod exit {
    /// The job's claim holds (certified; a campaign or search without a failure).
    pub const HOLDS: u8 = 0;
    /// It does not (not certified, violated, a campaign with a failure, a counterexample).
    pub const FAILS: u8 = 1;
    /// Bad input or usage: nothing was judged.
    pub const BAD_INPUT: u8 = 2;
    /// Stopped by Ctrl-C before the job finished.
    pub const INTERRUPTED: u8 = 130;
}

/// `0` when the claim holds, else `1`.
pub fn claim(holds: bool) -> std::process::ExitCode {
    std::process::ExitCode::from(if holds { exit::HOLDS } else { exit::FAILS })
}
