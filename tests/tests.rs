//! The integration tests as one binary (ripgrep's layout): one module per former test file,
//! named as before, and one shared helper tree in `support/`. One binary links the crate once,
//! where 48 binaries each linked it. `TESTING.md` maps each module to what it covers.
//!
//! Not here, as binaries of their own (`Cargo.toml`'s `[[test]]`): `worlds.rs` and `tools.rs`
//! (`harness = false`: a test per world file; tests that need an external tool and report
//! `ignored` without it), and the three that install a global allocator, which would count
//! every other test's heap too (`qp_alloc.rs`, `trace_stream.rs`, `fuzz_worlds.rs`).

mod support;

// The judge (`src/certify/`).
mod judge;
mod judge_broad;
mod judge_clock;
mod judge_exact;
mod judge_oracle;
mod judge_pairs;
mod judge_records;
mod judge_still;
mod judge_terms;
mod judge_turning;

// The control math (`src/control/`).
mod control_barriers;
mod control_broad;
mod control_far;
mod control_qp;
mod control_shapes;
mod qp_referee;

// Worlds, their checks and the plants.
mod assumptions;
mod check_scale;
mod laws;
mod limits;
mod outcomes;
mod paper;
mod perception;
mod plant_faults;
mod plants;
mod preflight;
mod requirement;
mod requirement_runs;
mod rigid;
mod shapes_worlds;
mod work_limits;
mod world_errors;

// Several bodies.
mod body_stress;
mod deadlock;
mod fleet;
mod many_tools;
mod threads;

// The library's API and the pins on its results.
mod api;
mod golden;
mod independence;
mod own_crate;
mod stepper;
mod testbed;
mod trace_near;
mod trace_pick;

// Through the binary: results, exit codes, campaigns, reports.
mod campaign_figures;
mod campaign_outcomes;
mod docs;
mod exit_codes;
mod falsify_signals;
mod falsify_trials;
mod figures;
mod json_output;
mod junit;
mod noise_level;
mod readme_outputs;
mod replay_page;
mod replay_scale;
mod results;
mod resume;
mod run_kill;
mod stress;
mod stress_spec;
mod suite;
mod tune;
mod writers;

/// With `autotests = false` a file in `tests/` that no binary declares is never compiled, so
/// its tests would vanish without a word: every `tests/*.rs` must be a module of this file or
/// of `tools.rs`, or a `[[test]]` root in `Cargo.toml`.
#[test]
fn every_test_file_is_compiled() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let read = |p: &str| std::fs::read_to_string(root.join(p)).expect("readable");
    let harness = read("tests/tests.rs") + &read("tests/tools.rs");
    let manifest = read("Cargo.toml");
    let mut stray = Vec::new();
    for entry in std::fs::read_dir(root.join("tests")).expect("tests/") {
        let name = entry
            .expect("entry")
            .file_name()
            .to_string_lossy()
            .into_owned();
        let Some(stem) = name.strip_suffix(".rs") else {
            continue;
        };
        let declared = harness.lines().any(|l| l == format!("mod {stem};"));
        let rooted = manifest.contains(&format!("path = \"tests/{name}\""));
        if !declared && !rooted {
            stray.push(name);
        }
    }
    assert!(
        stray.is_empty(),
        "not compiled by any test binary: {stray:?}"
    );
}
