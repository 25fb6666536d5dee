//! `sim::Stepper`: an episode one sample at a time gives `vcz run`'s trace and summary bit for
//! bit, and its facts between samples are the judge's (a touch shows up where it happens).

use nalgebra::Vector2;
use vcz::app;
use vcz::control::{Action, Controller, Observation};
use vcz::report::trace::Trace;
use vcz::sim::{self, RunOptions, Stepper};
use vcz::world::bodies::Fleet;

fn options() -> RunOptions {
    RunOptions {
        record_trace: true,
        ..RunOptions::default()
    }
}

/// The world's VCZ-CBF controllers, one per body (sized for the others' zones).
fn vcz_of(fleet: &Fleet) -> Vec<Box<dyn Controller>> {
    let peers = fleet.bodies.len() - 1;
    fleet
        .bodies
        .iter()
        .map(|w| {
            let c = sim::vcz_controller(w).expect("builds");
            let c = if peers > 0 {
                c.with_peers(peers).expect("peers")
            } else {
                c
            };
            Box::new(c) as Box<dyn Controller>
        })
        .collect()
}

/// Steps `fleet` to its end with `controllers`, checking the facts on the way; the trace and
/// summary, and the facts seen at every sample.
fn stepped(
    fleet: &Fleet,
    controllers: &mut [Box<dyn Controller>],
    options: &RunOptions,
) -> (Trace, vcz::Summary, Vec<sim::StepFacts>) {
    let mut trace = Trace::new(0, 0, 0);
    let refs = controllers
        .iter_mut()
        .map(|c| (c.as_mut() as &mut dyn Controller, "vcz"))
        .collect();
    let mut s = Stepper::new(fleet, refs, options, Some(&mut trace)).expect("starts");
    let mut facts = Vec::new();
    while !s.step().expect("steps") {
        facts.push(s.facts(0).expect("body 0"));
        assert!(s.observation(0).is_some());
    }
    assert!(s.done() && s.step().expect("ended") && s.facts(9).is_none());
    let summary = s.finish();
    (trace, summary, facts)
}

fn check_bit_for_bit(path: &str, seed: Option<u64>) {
    let fleet = app::load(path.as_ref(), false).expect("loads");
    let options = RunOptions { seed, ..options() };
    let mut want = Trace::new(0, 0, 0);
    let summary = app::run(&fleet, &options, Some(&mut want)).expect("runs");
    let (got, stepped_summary, facts) = stepped(&fleet, &mut vcz_of(&fleet), &options);
    assert_eq!(got.to_csv(), want.to_csv(), "{path}: the trace");
    assert_eq!(
        serde_json::to_string(&stepped_summary).expect("json"),
        serde_json::to_string(&summary).expect("json"),
        "{path}: the summary"
    );
    assert_eq!(facts.len() + 1, want.len(), "{path}: a fact per step");
}

#[test]
fn a_stepped_run_is_vcz_runs_bit_for_bit() {
    check_bit_for_bit("worlds/paper_rigid.toml", None);
    check_bit_for_bit("worlds/paper.toml", Some(7));
}

#[test]
fn a_stepped_fleet_is_vcz_runs_bit_for_bit() {
    check_bit_for_bit("worlds/swap4.toml", None);
}

#[test]
fn the_facts_are_the_judges_proof_so_far() {
    let fleet = app::load("worlds/paper_rigid.toml".as_ref(), false).expect("loads");
    let (_, summary, facts) = stepped(&fleet, &mut vcz_of(&fleet), &options());
    assert!(summary.certified());
    let last = facts.last().expect("facts");
    assert!(
        facts
            .iter()
            .all(|f| !f.judge.violated && f.judge.proven_clearance > 0.0)
    );
    assert!(last.judge.last_swept.is_finite() && last.judge.proven_swept > 0.0);
    assert_eq!(
        last.guarantee,
        vcz::report::summary::GuaranteeStatus::Intact
    );
    // The clearance proven so far only shrinks.
    assert!(
        facts
            .windows(2)
            .all(|w| w[1].judge.proven_clearance <= w[0].judge.proven_clearance)
    );
    assert!(facts.iter().any(|f| f.xi1 > 0.0));
}

/// Pushes straight at the first obstacle, as hard as the body allows.
struct Ram;

impl Controller for Ram {
    fn act(&mut self, obs: &Observation) -> Action {
        let to = obs.obstacles[0].center - obs.position;
        Action {
            input: to.normalize() * 20.0,
            zone_center: obs.position,
            ..Action::default()
        }
    }
}

#[test]
fn a_touch_shows_in_the_facts_when_it_happens() {
    let fleet = app::load("worlds/paper_rigid.toml".as_ref(), false).expect("loads");
    let mut ram: Vec<Box<dyn Controller>> = vec![Box::new(Ram)];
    let (_, summary, facts) = stepped(&fleet, &mut ram, &options());
    assert!(!summary.certified());
    let first = facts
        .iter()
        .position(|f| f.judge.violated)
        .expect("a touch");
    assert!(first > 0 && facts[first].judge.proven_clearance <= 0.0);
    assert!(
        facts
            .iter()
            .all(|f| f.guarantee == vcz::report::summary::GuaranteeStatus::None)
    );
}

#[test]
fn a_steered_zone_is_still_filtered() {
    // The policy asks the zone to drive through the first obstacle; the CBF-QP refuses.
    let fleet = app::load("worlds/paper.toml".as_ref(), false).expect("loads");
    let w = &fleet.bodies[0];
    let mut c = sim::vcz_controller(w).expect("builds");
    let at = Vector2::new(1.5, 2.0);
    let mut trace = Trace::new(0, 0, 0);
    struct Steered<'a>(&'a mut vcz::control::vcz::VczController, Vector2<f64>);
    impl Controller for Steered<'_> {
        fn act(&mut self, obs: &Observation) -> Action {
            self.0.steer(Some((self.1 - obs.position) * 10.0));
            self.0.act(obs)
        }
        fn carries_guarantee(&self) -> bool {
            self.0.carries_guarantee()
        }
    }
    let mut steered = Steered(&mut c, at);
    let mut s = Stepper::new(
        &fleet,
        vec![(&mut steered, "vcz")],
        &options(),
        Some(&mut trace),
    )
    .expect("starts");
    while !s.step().expect("steps") {}
    let summary = s.finish();
    // Never touched: the avoid rows are never relaxed, whatever the nominal says (the reach
    // row took slack, and says so). The policy did move the zone.
    assert!(summary.min_clearance > 0.0 && summary.certificate.first_violation.is_none());
    assert!(summary.slack_steps > 0 && !summary.guarantee.is_intact());
    let mut plain = Trace::new(0, 0, 0);
    app::run(&fleet, &options(), Some(&mut plain)).expect("runs");
    assert_ne!(trace.to_csv(), plain.to_csv());
}

/// Steps `fleet` to its end; the pair facts seen after every sample, and the summary.
fn pair_facts_of(
    fleet: &Fleet,
    controllers: &mut [Box<dyn Controller>],
) -> (Vec<sim::PairFacts>, vcz::Summary) {
    let refs = controllers
        .iter_mut()
        .map(|c| (c.as_mut() as &mut dyn Controller, "vcz"))
        .collect();
    let mut s = Stepper::new(fleet, refs, &options(), None).expect("starts");
    let mut facts = Vec::new();
    while !s.step().expect("steps") {
        facts.push(s.pair_facts().expect("a fleet has pair facts"));
    }
    (facts, s.finish())
}

#[test]
fn a_stepped_fleet_tells_the_pair_judges_proof_so_far() {
    let fleet = app::load("worlds/swap4.toml".as_ref(), false).expect("loads");
    let (facts, summary) = pair_facts_of(&fleet, &mut vcz_of(&fleet));
    let pairs = summary.pairs.as_ref().expect("a fleet's pair certificate");
    assert!(summary.certified() && facts.iter().all(|f| f.touched.is_none()));
    assert!(facts.iter().all(|f| f.proven_clearance > 0.0));
    assert!(
        facts
            .windows(2)
            .all(|w| w[1].proven_clearance <= w[0].proven_clearance)
    );
    let last = facts.last().expect("facts");
    assert_eq!(last.proven_clearance, pairs.min_proven_clearance);
    assert_eq!(last.proven_swept, pairs.min_proven_swept_bound);
    // A one-body world has no pair judge.
    let one = app::load("worlds/paper.toml".as_ref(), false).expect("loads");
    let mut c = vcz_of(&one);
    let s = Stepper::new(&one, vec![(c[0].as_mut(), "vcz")], &options(), None).expect("starts");
    assert!(s.pair_facts().is_none());
}

/// Pushes straight at a point, blind to the others.
struct Straight(Vector2<f64>);

impl Controller for Straight {
    fn act(&mut self, obs: &Observation) -> Action {
        let to = self.0 - obs.position;
        Action {
            input: to.normalize() * 3.0 - obs.velocity,
            zone_center: obs.position,
            ..Action::default()
        }
    }
}

#[test]
fn bodies_that_collide_show_the_pair_in_the_facts_when_it_happens() {
    let fleet = app::load("worlds/swap4.toml".as_ref(), false).expect("loads");
    // Every body at the square's middle: they meet there.
    let mut straight: Vec<Box<dyn Controller>> = fleet
        .bodies
        .iter()
        .map(|_| Box::new(Straight(Vector2::zeros())) as Box<dyn Controller>)
        .collect();
    let (facts, summary) = pair_facts_of(&fleet, &mut straight);
    let first = facts
        .iter()
        .position(|f| f.touched.is_some())
        .expect("a touch");
    assert!(first > 0 && facts[first - 1].touched.is_none());
    assert!(facts[first].proven_clearance <= 0.0);
    let pairs = summary.pairs.expect("a fleet's pair certificate");
    let v = pairs.first_violation.expect("the pair judge saw it");
    assert_eq!(facts[first].touched, Some(v.pair));
}
