//! Parallel bodies (issue #28 item 5): `--threads N` runs the bodies' act stage on a pool,
//! and the run is the run on one thread, bit for bit; a controller that may not leave its
//! thread keeps the stage on one, with the same answer.

use std::path::Path;
use vcz::control::{Action, Controller, Observation};
use vcz::sim::{self, RunOptions};
use vcz::world::bodies::Fleet;
use vcz::{ControllerFactory, World};

use crate::support::cli::{code, s, stderr, tmp, vcz};
use crate::support::grid::{RIGHT_HAND, swap_grid_text};

/// The certified swap grid of `n` bodies, 4 s (`tests/deadlock.rs`, `benches/swarm.rs`).
fn grid(n: usize) -> String {
    swap_grid_text(n, 4.0, Some(RIGHT_HAND))
}

#[test]
fn a_64_body_grid_on_two_threads_is_the_run_on_one_bit_for_bit() {
    let base = tmp("grid64");
    let world = base.join("grid64.toml");
    std::fs::write(&world, grid(64)).expect("write the grid");
    let mut files = Vec::new();
    for threads in ["1", "2"] {
        let out = base.join(format!("t{threads}"));
        let o = vcz(&["run", s(&world), "--out", s(&out), "--threads", threads]);
        assert_eq!(code(&o), 0, "not certified on {threads}: {}", stderr(&o));
        let read = |f: &str| std::fs::read(out.join(f)).expect("a result file");
        files.push((
            read("trace.csv"),
            read("summary.json"),
            read("manifest.json"),
        ));
    }
    let (one, two) = (&files[0], &files[1]);
    assert!(one.0.len() > 1_000_000, "a trace of 64 bodies");
    assert!(one.0 == two.0, "trace.csv differs on two threads");
    assert!(one.1 == two.1, "summary.json differs on two threads");
    // The threads are not part of the run: same run id, same manifest.
    assert!(one.2 == two.2, "manifest.json differs on two threads");
    let o = vcz(&["certify", s(&world), "--threads", "2"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn zero_threads_is_refused_in_words() {
    for cmd in ["run", "certify"] {
        let o = vcz(&[cmd, "worlds/paper.toml", "--threads", "0"]);
        assert_eq!(code(&o), 2, "{cmd}");
        assert!(stderr(&o).contains("--threads"), "{}", stderr(&o));
    }
}

/// A user's controller that does not say it may leave its thread (the trait's default).
struct Local {
    inner: Box<dyn Controller>,
}

impl Controller for Local {
    fn act(&mut self, obs: &Observation) -> Action {
        self.inner.act(obs)
    }
    fn carries_guarantee(&self) -> bool {
        self.inner.carries_guarantee()
    }
    fn peer_reach(&self) -> Option<vcz::control::broad::PeerReach> {
        self.inner.peer_reach()
    }
}

#[test]
fn controllers_that_stay_on_their_thread_run_on_one_with_the_same_answer() {
    let fleet = Fleet::parse(&grid(16), Path::new("grid16.toml")).expect("parses");
    let summary = |options: &RunOptions| {
        let s = sim::run_fleet(&fleet, options, None).expect("runs");
        serde_json::to_string(&s).expect("json")
    };
    let one = summary(&RunOptions::default());
    let two = summary(&RunOptions {
        threads: 2,
        ..RunOptions::default()
    });
    assert_eq!(one, two, "the built-in controller on two threads");
    let local = ControllerFactory::new("vcz", |w: &World| {
        let inner = sim::controller(w, sim::ControllerKind::Vcz).map_err(|e| e.to_string())?;
        Ok(Box::new(Local { inner }))
    });
    let user = |threads| RunOptions {
        threads,
        factory: Some(local.clone()),
        ..RunOptions::default()
    };
    let (user_one, user_two) = (summary(&user(1)), summary(&user(2)));
    assert_eq!(user_one, user_two, "a user's controller on two threads");
}
