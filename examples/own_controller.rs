//! Your own controller on the testbed: a sampling CBF filter (`examples/support/sampler.rs`),
//! certified on a world, compared with the built-in controllers, then stressed over the
//! world's `[stress]` ranges, all through `vcz::Testbed`.
//!
//! `cargo run --release --example own_controller [-- WORLD RUNS]` (default `worlds/gusts.toml`,
//! 20 episodes; the campaign lands in `out/<world>/stress-sampler/`). A world of several
//! bodies works alike: `-- worlds/swap4.toml 4` drives each body with its own sampler, which
//! reads the other bodies' published zones. `-- suite` scores the sampler on the benchmark
//! suite's quick subset (`out/suite-sampler/card.json`).

#[path = "support/sampler.rs"]
mod sampler;

use std::path::Path;
use std::process::ExitCode;
use vcz::Testbed;
use vcz::testbed::check_judged;

fn main() -> ExitCode {
    match main_text() {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            // In words (`Display`), as the `vcz` binary prints its errors, not `Debug`.
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The command line's world and runs, then [`run`].
fn main_text() -> Result<String, Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let world = args.next().unwrap_or_else(|| "worlds/gusts.toml".into());
    if world == "suite" {
        return card(Path::new("out/suite-sampler"));
    }
    let runs = args.next().map_or(Ok(20), |r| r.parse())?;
    let bed = Testbed::load(&world, sampler::factory(sampler::TUNING))?;
    let dir = vcz::app::default_out(bed.world())?.join("stress-sampler");
    run(&world, runs, &dir)
}

/// The sampler's score card on the benchmark suite's quick subset (`-- suite`), written into
/// `dir`: a user's controller scored exactly as `vcz suite run` scores the built-in ones.
fn card(dir: &Path) -> Result<String, Box<dyn std::error::Error>> {
    let suite = vcz::suite::Suite::load("suite/2027.1")?;
    let bed = Testbed::load("worlds/gusts.toml", sampler::factory(sampler::TUNING))?;
    Ok(bed.suite(&suite, dir, true)?.markdown())
}

/// Everything the example prints (the test calls this too).
fn run(world: &str, runs: u64, dir: &Path) -> Result<String, Box<dyn std::error::Error>> {
    let bed = Testbed::load(world, sampler::factory(sampler::TUNING))?;
    let mut out = String::new();
    let summary = bed.certify()?;
    out.push_str(&format!(
        "certify {world}: verdict {}, reached {}, min clearance {:.4}\n",
        summary.verdict, summary.reached, summary.min_clearance
    ));
    out.push_str(&match check_judged(&summary) {
        Ok(()) => "  collision-certified by the judge\n".to_string(),
        Err(why) => format!("  {why}\n"),
    });
    out.push_str(&vcz::app::compare_table(bed.world(), &bed.compare()?));
    let report = bed.stress(&bed.campaign(runs, 1, dir))?;
    out.push_str(&report.to_table());
    out.push_str(&format!(
        "  wrote {}/episodes.jsonl and campaign.json\n",
        dir.display()
    ));
    Ok(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_example_runs_and_prints_its_campaign() {
        let dir = std::env::temp_dir().join(format!("vcz-own-controller-{}", std::process::id()));
        let text = super::run("worlds/gusts.toml", 4, &dir).expect("the example runs");
        let _ = std::fs::remove_dir_all(&dir);
        assert!(text.contains("certify worlds/gusts.toml"), "{text}");
        assert!(text.contains("sampler"), "{text}");
        assert!(text.contains("episodes"), "{text}");
    }

    /// Issue #30: a user's controller gets a score card, as the built-in ones do.
    #[test]
    fn the_sampler_gets_a_score_card() {
        let dir = std::env::temp_dir().join(format!("vcz-own-card-{}", std::process::id()));
        let text = super::card(&dir).expect("the suite runs the sampler");
        let card = vcz::suite::Card::load(&dir.join("card.json")).expect("card.json");
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(card.controller, "sampler");
        assert!(card.quick && card.ids.len() >= 3, "{text}");
        assert!(text.contains("controller sampler"), "{text}");
    }

    /// Issue #23: the same example drives a world of several bodies, one sampler per body,
    /// each reading the others' published zones; judged, compared and stressed alike.
    #[test]
    fn the_example_drives_a_fleet() {
        let dir = std::env::temp_dir().join(format!("vcz-own-fleet-{}", std::process::id()));
        let text = super::run("worlds/swap4.toml", 2, &dir).expect("the example runs a fleet");
        let _ = std::fs::remove_dir_all(&dir);
        assert!(text.contains("certify worlds/swap4.toml"), "{text}");
        let row = |name: &str| text.lines().any(|l| l.starts_with(&format!("{name} ")));
        for name in ["sampler", "vcz", "cbf-model", "nominal"] {
            assert!(row(name), "no {name} row: {text}");
        }
        assert!(
            text.contains("2 episodes") || text.contains("of 2"),
            "{text}"
        );
    }
}
