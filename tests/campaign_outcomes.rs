//! Honest campaign outcomes (issue #10): an episode whose guarantee was void, or whose
//! sampled world broke an assumption, is never a success, and the worst-episodes list always
//! holds the episode of the smallest clearance.

use vcz::stress::stats::{Outcome, Row, WORST, summarize};

/// One `episodes.jsonl` line as a campaign writes it (only the fields the summary reads).
fn line(
    episode: u64,
    verdict: &str,
    guarantee: &str,
    inadmissible: bool,
    clearance: f64,
) -> String {
    let reasons = if guarantee == "void" {
        r#"["saturation"]"#
    } else {
        "[]"
    };
    let broken = if inadmissible {
        r#"["r_c < r_R: the zone radius 2.0 is not smaller than the target radius 1.0"]"#
    } else {
        "[]"
    };
    let violation = if verdict == "violated" {
        r#"{"kind": "touch", "time": 1.0, "obstacle": 0, "gap": -0.1, "depth": 0.1, "witness": "sample", "witness_time": 1.0}"#
    } else {
        "null"
    };
    format!(
        r#"{{"episode": {episode}, "seed": {}, "inadmissible": {broken}, "summary": {{
            "verdict": "{verdict}", "reached": true, "min_clearance": {clearance},
            "max_zone_error": 0.5, "max_velocity_error": 0.5, "confinement_lost": false,
            "qp_failures": 0, "slack_steps": 0, "saturated_steps": {},
            "guarantee": {{"status": "{guarantee}", "reasons": {reasons}}},
            "certificate": {{"first_violation": {violation}}}}}}}"#,
        1000 + episode,
        if guarantee == "void" { 7 } else { 0 }
    )
    .replace('\n', " ")
}

fn row(l: &str) -> Row {
    Row::parse(l).expect("line parses")
}

#[test]
fn saturated_and_inadmissible_episodes_are_not_successes() {
    let rows = vec![
        row(&line(0, "certified", "intact", false, 0.5)),
        row(&line(1, "certified", "void", false, 0.4)),
        row(&line(2, "certified", "intact", true, 0.3)),
        row(&line(3, "violated", "intact", false, -0.1)),
        row(&line(4, "inconclusive", "void", false, 0.2)),
        row(&line(5, "certified", "intact", false, 0.6)),
    ];
    let outcomes: Vec<Outcome> = rows.iter().map(Row::outcome).collect();
    assert_eq!(
        outcomes,
        [
            Outcome::Certified,
            Outcome::CertifiedVoid,
            Outcome::Inadmissible,
            Outcome::Violated,
            Outcome::Inconclusive,
            Outcome::Certified
        ]
    );
    let s = summarize(rows, |i| format!("replay {i}"));
    assert_eq!(
        s.success.count, 2,
        "only the intact, admissible certified runs"
    );
    assert_eq!(s.success.of, 6);
    assert_eq!(
        (s.admissible_success.count, s.admissible_success.of),
        (2, 5)
    );
    let o = &s.outcomes;
    assert_eq!(
        [
            o.certified,
            o.certified_void,
            o.inadmissible,
            o.violated,
            o.inconclusive,
            o.error
        ],
        [2, 1, 1, 1, 1, 0]
    );
    assert_eq!(s.counts.verdict_certified, 4, "the geometry alone");
    assert_eq!(s.counts.guarantee_void, 2);
    let table = s.to_table();
    assert!(table.contains("certified-void 1"), "{table}");
    assert!(table.contains("2/5 = 40.0%"), "{table}");
}

/// A line written before the guarantee existed is not taken for a success.
#[test]
fn a_line_without_a_guarantee_is_not_a_success() {
    let l = line(0, "certified", "intact", false, 0.5)
        .replace(r#""guarantee": {"status": "intact", "reasons": []},"#, "");
    assert!(!l.contains("guarantee"), "{l}");
    assert_eq!(row(&l).outcome(), Outcome::CertifiedVoid);
}

/// Six episodes more severe than a certified one with the smallest clearance: the worst list
/// still names it (before: severity ranked it out of the list).
#[test]
fn the_smallest_clearance_is_always_among_the_worst() {
    let mut rows: Vec<Row> = (0..WORST as u64 + 1)
        .map(|i| row(&line(i, "inconclusive", "void", false, 0.5 + i as f64)))
        .collect();
    rows.push(row(&line(99, "certified", "intact", false, 0.01)));
    let s = summarize(rows, |i| format!("replay {i}"));
    assert_eq!(s.worst.len(), WORST);
    assert!(s.worst.iter().any(|w| w.episode == 99), "{:?}", s.worst);
    assert_eq!(s.min_clearance.min, Some(0.01));
    // The rest are still the most severe, worst first.
    assert_eq!(s.worst[0].episode, 0);
}
