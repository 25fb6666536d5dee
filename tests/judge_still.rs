//! The plant's word on which obstacles it may move (`Plant::moving_obstacles`, issue #28): the
//! rigid plant's fixed obstacles are the copies it read at build (the first-order plant's still
//! ones computed once), so the judge's far index
//! compares only the others' poses, and the episode refreshes only theirs. Told or not, every
//! result is the same bits; and a plant that says nothing has every pose compared, so a far
//! disc it moves onto the body is caught.

use nalgebra::Vector2;
use vcz::Verdict;
use vcz::plant::{Applied, Plant, PlantError};
use vcz::report::trace::Pick;
use vcz::sim::{self, RunOptions};
use vcz::world::{Kinematics, World};

use crate::support::cli::root;
use crate::support::script::{circle, obstacle, still};

/// The rigid plant with nothing said of its obstacles (the trait's defaults), and, from step
/// `teleport.0` on, obstacle `teleport.1` moved to the body's position.
struct Unsaid {
    inner: Box<dyn Plant>,
    teleport: Option<(usize, usize)>,
    k: usize,
}

impl Plant for Unsaid {
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn body_count(&self) -> usize {
        self.inner.body_count()
    }
    fn body_at(&self, i: usize) -> Kinematics {
        self.inner.body_at(i)
    }
    fn obstacles(&self, out: &mut [Kinematics]) {
        self.inner.obstacles(out);
        if let Some((at, j)) = self.teleport.filter(|&(at, _)| self.k >= at) {
            let _ = at;
            out[j].position = self.inner.body_at(0).position;
        }
    }
    fn debris_count(&self) -> usize {
        self.inner.debris_count()
    }
    fn debris(&self, out: &mut [Kinematics]) {
        self.inner.debris(out)
    }
    fn engine_contacts(&self, i: usize, out: &mut [bool]) {
        self.inner.engine_contacts(i, out)
    }
    fn engine_pairs(&self, out: &mut Vec<(usize, usize)>) {
        self.inner.engine_pairs(out)
    }
    fn step_all(
        &mut self,
        inputs: &[(Vector2<f64>, f64)],
        applied: &mut [Applied],
    ) -> Result<(), PlantError> {
        self.k += 1;
        self.inner.step_all(inputs, applied)
    }
}

/// The paper's rigid world with 24 static discs 30 m and more away.
fn crowded() -> World {
    crowded_from("worlds/paper_rigid.toml")
}

/// World `path` with 24 static discs 30 m and more away.
fn crowded_from(path: &str) -> World {
    let mut w = World::load(root().join(path)).expect("paper world");
    for k in 0..24 {
        let (x, y) = (-30.0 - 3.0 * (k % 6) as f64, -30.0 - 3.0 * (k / 6) as f64);
        w.obstacles
            .push(obstacle(circle(0.2), still(x, y), 0.0, 0.0));
    }
    w
}

/// Summary (JSON) and trace (its `Debug`, NaN cells and all) of a run on `plant`, tracing the
/// first two obstacles only (so that the far index may skip the others).
fn run(w: &World, plant: Box<dyn Plant>) -> (String, String) {
    let mut c = sim::vcz_controller(w).expect("controller");
    let options = RunOptions {
        record_trace: true,
        trace_obstacles: Some(Pick::new(&[0, 1])),
        ..RunOptions::default()
    };
    let r = sim::run_with_plant(w, plant, &mut c, "vcz", &options).expect("runs");
    let summary = serde_json::to_string(&r.summary).expect("json");
    (summary, format!("{:?}", r.trace))
}

/// Told which obstacles may move or not, the run is the same bits, in worlds whose far index
/// skips discs (the crowded paper worlds, rigid and first-order) and whose obstacles move
/// (orbits, heavy).
#[test]
fn the_plants_word_changes_no_result() {
    let worlds = [
        crowded(),
        crowded_from("worlds/paper.toml"),
        World::load(root().join("worlds/orbits.toml")).expect("orbits"),
        World::load(root().join("worlds/heavy.toml")).expect("heavy"),
    ];
    for w in &worlds {
        let told = sim::plant(w, w.seed).expect("plant");
        assert!(
            told.moving_obstacles().is_some(),
            "{}: the rigid plant says",
            w.name
        );
        let unsaid = Box::new(Unsaid {
            inner: sim::plant(w, w.seed).expect("plant"),
            teleport: None,
            k: 0,
        });
        assert_eq!(run(w, told), run(w, unsaid), "{}", w.name);
    }
}

/// The negative twin: a plant that says nothing and moves a far disc onto the body at step 600
/// has that disc's pose compared, and the judge finds the touch; left alone, the same world is
/// certified.
#[test]
fn a_far_disc_moved_by_a_plant_that_says_nothing_is_caught() {
    let w = crowded();
    let far = w.obstacles.len() - 1;
    let verdict = |teleport| {
        let plant = Box::new(Unsaid {
            inner: sim::plant(&w, w.seed).expect("plant"),
            teleport,
            k: 0,
        });
        let mut c = sim::vcz_controller(&w).expect("controller");
        let s = sim::run_with_plant(&w, plant, &mut c, "vcz", &RunOptions::default())
            .expect("runs")
            .summary;
        (
            s.verdict,
            s.certificate.first_violation.map(|v| (v.obstacle, v.time)),
        )
    };
    assert_eq!(verdict(None).0, Verdict::Certified);
    let (v, first) = verdict(Some((600, far)));
    assert_eq!(v, Verdict::Violated);
    let (j, t) = first.expect("a violation");
    assert_eq!(j, far);
    assert!((2.4..2.6).contains(&t), "first touch at {t}");
}
