//! `vcz::Testbed`: a user's controller sees what the built-in ones see and is judged, seeded
//! and written exactly as the CLI does. The "user's controller" here is VCZ-CBF itself behind a
//! factory, so every number must match the built-in path bit for bit.

use vcz::control::{Action, Controller, Observation};
use vcz::sim::{self, RunOptions};
use vcz::testbed::{Testbed, check_judged};
use vcz::{ControllerFactory, World};

use crate::support::cli::tmp_path;

/// A user's wrapper: forwards to VCZ-CBF and counts what it was shown.
struct Wrapped {
    inner: Box<dyn Controller>,
}

impl Controller for Wrapped {
    fn act(&mut self, obs: &Observation) -> Action {
        self.inner.act(obs)
    }
    fn carries_guarantee(&self) -> bool {
        self.inner.carries_guarantee()
    }
}

fn wrapped_vcz() -> ControllerFactory {
    ControllerFactory::new("wrapped", |w: &World| {
        let inner = sim::controller(w, sim::ControllerKind::Vcz).map_err(|e| e.to_string())?;
        Ok(Box::new(Wrapped { inner }))
    })
}

#[test]
fn a_factory_controller_gives_the_built_in_trace_bit_for_bit() {
    let bed = Testbed::load("worlds/paper_rigid.toml", wrapped_vcz()).expect("loads");
    let mine = bed.run(None).expect("runs");
    let world = World::load("worlds/paper_rigid.toml").expect("loads");
    let options = RunOptions {
        record_trace: true,
        ..RunOptions::default()
    };
    let builtin = sim::run(&world, &options).expect("runs");
    let (a, b) = (mine.trace.expect("trace"), builtin.trace.expect("trace"));
    assert_eq!(
        a.to_csv(),
        b.to_csv(),
        "the factory's run differs from the built-in"
    );
    assert_eq!(mine.summary.controller, "wrapped");
    let mut s = serde_json::to_value(&mine.summary).expect("json");
    s["controller"] = "vcz".into();
    assert_eq!(s, serde_json::to_value(&builtin.summary).expect("json"));
    assert!(check_judged(&mine.summary).is_ok());
}

#[test]
fn a_factory_campaign_draws_the_built_in_episodes() {
    let path = "tests/fixtures/stress/rigid_crossing.toml";
    let bed = Testbed::load(path, wrapped_vcz()).expect("loads");
    let root = tmp_path("testbed");
    let mut opts = bed.campaign(6, 3, root.join("mine"));
    opts.jobs = Some(2);
    let mine = bed.stress(&opts).expect("campaign");
    assert_eq!(mine.campaign.controller.as_deref(), Some("wrapped"));
    let mut builtin_opts = opts.clone();
    builtin_opts.controller = None;
    builtin_opts.out = root.join("builtin");
    let world = World::load(path).expect("loads");
    let never = std::sync::atomic::AtomicBool::new(false);
    let builtin = vcz::stress::campaign::run(&world, &builtin_opts, &never).expect("campaign");
    assert_eq!(mine.finished, 6);
    let lines = |dir: &str| {
        let text = std::fs::read_to_string(root.join(dir).join("episodes.jsonl")).expect("lines");
        let mut v: Vec<String> = text
            .lines()
            .map(|l| l.replace("\"controller\":\"wrapped\"", "\"controller\":\"vcz\""))
            .collect();
        v.sort();
        v
    };
    assert_eq!(lines("mine"), lines("builtin"));
    // The numbers agree; only the replay commands differ (a user's replays in code).
    let numbers = |r: &vcz::stress::campaign::Report| {
        let text = serde_json::to_string(&r.stats).expect("json");
        let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
        strip(&mut v, "command");
        v
    };
    assert_eq!(numbers(&mine), numbers(&builtin));
    assert!(
        serde_json::to_string(&mine.stats)
            .expect("json")
            .contains("Testbed::episode(3, ")
    );
    assert_eq!(mine.stats.success.count, builtin.stats.success.count);
    let e = bed.episode(3, 4).expect("episode");
    assert_eq!(e.result.expect("runs").summary.controller, "wrapped");
    let _ = std::fs::remove_dir_all(root);
}

#[test]
fn compare_puts_the_users_row_first_then_the_built_ins() {
    let bed = Testbed::load("worlds/corridor.toml", wrapped_vcz()).expect("loads");
    let rows = bed.compare().expect("compare");
    let names: Vec<&str> = rows.iter().map(|r| r.controller.as_str()).collect();
    assert_eq!(names, ["wrapped", "vcz", "cbf-model", "nominal"]);
    assert_eq!(rows[0].summary.min_clearance, rows[1].summary.min_clearance);
}

#[test]
fn a_factory_that_fails_is_an_error_not_a_panic() {
    let f = ControllerFactory::new("broken", |_: &World| Err("no gains for this world".into()));
    let bed = Testbed::load("worlds/paper.toml", f).expect("loads");
    let e = bed.certify().expect_err("refused");
    assert!(
        e.to_string().contains("broken") && e.to_string().contains("no gains"),
        "{e}"
    );
}

#[test]
fn check_judged_names_the_first_violation() {
    // Nominal goal seeking drives straight through the corridor's blocks.
    let f = ControllerFactory::new("nominal-user", |w: &World| {
        sim::controller(w, sim::ControllerKind::Nominal).map_err(|e| e.to_string())
    });
    let bed = Testbed::load("worlds/corridor.toml", f).expect("loads");
    let s = bed.certify().expect("runs");
    let why = check_judged(&s).expect_err("not certified");
    assert!(why.contains("first violation: obstacle #"), "{why}");
}

/// Removes every `key` from a JSON value, at any depth.
fn strip(v: &mut serde_json::Value, key: &str) {
    match v {
        serde_json::Value::Object(o) => {
            o.remove(key);
            o.values_mut().for_each(|x| strip(x, key));
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(|x| strip(x, key)),
        _ => {}
    }
}

#[test]
fn a_factory_falsify_searches_with_the_users_controller() {
    let bed =
        Testbed::load("tests/fixtures/stress/rigid_crossing.toml", wrapped_vcz()).expect("loads");
    let dir = tmp_path("testbed-falsify");
    let mut opts = bed.search(6, 2, &dir);
    opts.jobs = Some(2);
    let report = bed.falsify(&opts).expect("search");
    assert_eq!(report.campaign.controller.as_deref(), Some("wrapped"));
    assert_eq!(report.random.evaluations, 6);
    let lines = std::fs::read_to_string(dir.join("evaluations.jsonl")).expect("lines");
    assert!(lines.contains("\"controller\":\"wrapped\""), "{lines}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_users_run_folder_is_what_vcz_plot_reads() {
    let bed = Testbed::load("worlds/paper.toml", wrapped_vcz()).expect("loads");
    let mut run = bed.run(None).expect("runs");
    let dir = tmp_path("testbed-write");
    bed.write(&dir, &mut run).expect("written");
    let summary = std::fs::read_to_string(dir.join("summary.json")).expect("summary");
    assert!(summary.contains("\"controller\": \"wrapped\""), "{summary}");
    let figures = vcz::report::plot::plot_dir(&dir).expect("the folder is one whole set");
    assert!(!figures.is_empty());
    let _ = std::fs::remove_dir_all(dir);
}
