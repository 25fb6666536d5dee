//! A collision-certified test of your own controller over every world in a folder: each
//! `*.toml` is run with the sampling CBF filter of `examples/support/sampler.rs` and judged on
//! the geometry (`vcz::testbed::check_judged`); the exit code is 0 only if every world passes.
//!
//! `cargo run --release --example certify_folder [-- DIR]` (default `worlds/`).

#[path = "support/sampler.rs"]
mod sampler;

use std::process::ExitCode;
use vcz::Testbed;
use vcz::testbed::{check_judged, worlds_in};

fn main() -> ExitCode {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "worlds".into());
    match certify(&dir) {
        Ok((text, all)) => {
            print!("{text}");
            if all {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// One line per world, and whether every world was collision-certified.
fn certify(dir: &str) -> Result<(String, bool), Box<dyn std::error::Error>> {
    let mut text = String::new();
    let worlds = worlds_in(dir)?;
    let mut passed = 0;
    for path in &worlds {
        // One body or several: a `Testbed` builds one sampler per body.
        let bed = Testbed::load(path, sampler::factory(sampler::TUNING))?;
        let summary = bed.certify()?;
        let why = match check_judged(&summary) {
            Ok(()) => {
                passed += 1;
                "collision-certified".to_string()
            }
            // The reasons, on one line.
            Err(why) => why
                .lines()
                .skip(1)
                .take(2)
                .map(str::trim)
                .collect::<Vec<_>>()
                .join(" "),
        };
        text.push_str(&format!(
            "{:<34} {:<13} reached {:<5} clearance {:>8.4}  {why}\n",
            path.display(),
            summary.verdict,
            summary.reached,
            summary.min_clearance,
        ));
    }
    let judged = worlds.len();
    text.push_str(&format!(
        "{passed} of {judged} worlds collision-certified\n"
    ));
    Ok((text, passed == judged))
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    /// A fresh folder holding copies of the named repository worlds.
    fn folder(tag: &str, worlds: &[&str]) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("vcz-certify-folder-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp folder");
        for w in worlds {
            std::fs::copy(format!("worlds/{w}.toml"), dir.join(format!("{w}.toml"))).expect("copy");
        }
        dir
    }

    #[test]
    fn a_folder_of_worlds_the_sampler_handles_is_certified() {
        let dir = folder("ok", &["paper", "orbits", "gusts"]);
        let (text, all) = super::certify(dir.to_str().expect("utf-8")).expect("the folder runs");
        assert!(all, "{text}");
        assert!(text.contains("3 of 3 worlds collision-certified"), "{text}");
        let _ = std::fs::remove_dir_all(dir);
    }

    /// A fleet file in the folder is run like any other, one sampler per body (it used to
    /// be skipped, and before that to end the example with an error).
    #[test]
    fn a_multi_body_world_is_run_body_by_body() {
        let dir = folder("fleet", &["paper", "swap4"]);
        let (text, _) = super::certify(dir.to_str().expect("utf-8")).expect("the folder runs");
        let line = text
            .lines()
            .find(|l| l.contains("swap4.toml"))
            .unwrap_or_else(|| panic!("no swap4 line: {text}"));
        assert!(!line.contains("skipped"), "{line}");
        assert!(text.contains("of 2 worlds collision-certified"), "{text}");
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn one_world_it_fails_fails_the_folder() {
        // A misaligned actuator defeats the sampler's velocity loop (VCZ-CBF needs no model).
        let dir = folder("bad", &["paper", "misaligned"]);
        let (text, all) = super::certify(dir.to_str().expect("utf-8")).expect("the folder runs");
        assert!(!all, "{text}");
        assert!(text.contains("1 of 2 worlds collision-certified"), "{text}");
        assert!(text.contains("first violation: obstacle #0"), "{text}");
        let _ = std::fs::remove_dir_all(dir);
    }
}
