//! JUnit XML for CI systems: `vcz certify --junit FILE` (one testcase per world) and `vcz stress
//! --junit FILE` (one testcase per failing episode, with its replay command).
//!
//! The files follow the common Ant/Jenkins JUnit schema (`tests/fixtures/junit.xsd`, checked
//! in the tests): `testsuites > testsuite > testcase`, a `failure` when the claim does not
//! hold, an `error` when nothing could be judged. Pure functions returning the text: the CLI
//! writes it. No wall-clock times are written, so the same run gives the same file.

use crate::app::{CertifyOutcome, CertifyRow};
use crate::report::episode::{Outcome, Row};
use std::fmt::Write;

/// Escapes text for an XML attribute or element (and drops characters XML 1.0 forbids).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' | '\t' | '\r' => out.push(c),
            c if (c as u32) < 0x20 => {}
            c => out.push(c),
        }
    }
    out
}

/// One testcase: passing when `problem` is `None`, else a `failure` or `error` element.
struct Case {
    name: String,
    classname: String,
    problem: Option<Problem>,
    out: String,
}

struct Problem {
    /// `failure` (the claim does not hold) or `error` (nothing was judged).
    element: &'static str,
    kind: String,
    message: String,
    body: String,
}

fn document(suite: &str, cases: &[Case]) -> String {
    let count = |e: &str| {
        cases
            .iter()
            .filter(|c| c.problem.as_ref().is_some_and(|p| p.element == e))
            .count()
    };
    let (failures, errors) = (count("failure"), count("error"));
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let head = format!(
        "tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\"",
        cases.len()
    );
    let name = escape(suite);
    let _ = writeln!(s, "<testsuites name=\"{name}\" {head}>");
    let _ = writeln!(s, "  <testsuite name=\"{name}\" {head} skipped=\"0\">");
    for c in cases {
        let _ = writeln!(
            s,
            "    <testcase name=\"{}\" classname=\"{}\">",
            escape(&c.name),
            escape(&c.classname)
        );
        if let Some(p) = &c.problem {
            let _ = writeln!(
                s,
                "      <{e} type=\"{}\" message=\"{}\">{}</{e}>",
                escape(&p.kind),
                escape(&p.message),
                escape(&p.body),
                e = p.element
            );
        }
        if !c.out.is_empty() {
            let _ = writeln!(s, "      <system-out>{}</system-out>", escape(&c.out));
        }
        s.push_str("    </testcase>\n");
    }
    s.push_str("  </testsuite>\n</testsuites>\n");
    s
}

/// `vcz certify --junit`: one testcase per world, named by its file. A world that is not
/// certified fails with its first violation (time, obstacle, depth) as the message and every
/// reason and note in the body; a world that could not run is an `error`.
pub fn certify(rows: &[CertifyRow]) -> String {
    let cases: Vec<Case> = rows.iter().map(certify_case).collect();
    document("vcz certify", &cases)
}

fn certify_case(r: &CertifyRow) -> Case {
    let name = r.path.display().to_string();
    match &r.outcome {
        CertifyOutcome::Summary(x) => {
            let out = format!(
                "verdict {}, guarantee {}, reached {}, min clearance {}, min swept bound {}",
                x.verdict,
                x.guarantee.describe(),
                x.reached,
                x.min_clearance,
                x.min_swept_bound()
            );
            let problem = crate::check_certified(x).err().map(|why| {
                let message = match &x.certificate.first_violation {
                    Some(v) => format!(
                        "first violation at t = {} with obstacle #{}, depth {}",
                        v.time, v.obstacle, v.depth
                    ),
                    None => why
                        .lines()
                        .nth(1)
                        .unwrap_or("")
                        .trim()
                        .trim_start_matches("- ")
                        .to_string(),
                };
                Problem {
                    element: "failure",
                    kind: x.verdict.to_string(),
                    message,
                    body: why,
                }
            });
            Case {
                name,
                classname: format!("vcz.certify.{}", x.world),
                problem,
                out,
            }
        }
        CertifyOutcome::Error(e) => Case {
            name,
            classname: "vcz.certify".into(),
            problem: Some(Problem {
                element: "error",
                kind: "error".into(),
                // The file and the first reason (a violated assumption, a bad key).
                message: e
                    .lines()
                    .take(2)
                    .map(str::trim)
                    .collect::<Vec<_>>()
                    .join(" "),
                body: e.clone(),
            }),
            out: String::new(),
        },
    }
}

/// What the stress suite needs of a campaign: plain numbers and the replay command, so
/// `report/` reads nothing of `stress/`.
pub struct StressSuite<'a> {
    /// The world's name.
    pub name: &'a str,
    /// The campaign seed.
    pub seed: u64,
    /// Episodes in the campaign.
    pub runs: u64,
    /// Admissible episodes certified.
    pub certified: u64,
    /// Admissible episodes.
    pub admissible: u64,
    /// The command that replays episode `i`.
    pub replay: &'a dyn Fn(u64) -> String,
}

/// `vcz stress --junit`: one failing testcase per admissible episode that was not certified
/// (the campaign's failures), named `episode I`, its replay command in the message; when
/// none failed, one passing testcase for the campaign, so a CI system sees a test.
/// `lines` is the campaign's `episodes.jsonl`; lines that do not parse are skipped.
pub fn stress(c: &StressSuite, lines: &str) -> String {
    let classname = format!("vcz.stress.{}", c.name);
    let mut failing: Vec<(Row, serde_json::Value)> = lines
        .lines()
        .filter_map(|l| Some((Row::parse(l).ok()?, serde_json::from_str(l).ok()?)))
        .filter(|(r, _)| !r.inadmissible && !r.success())
        .collect();
    failing.sort_by_key(|(r, _)| r.episode);
    let mut cases: Vec<Case> = failing
        .iter()
        .map(|(r, v)| episode_case(c, &classname, r, v))
        .collect();
    if cases.is_empty() {
        cases.push(Case {
            name: format!("campaign {} (seed {}, {} runs)", c.name, c.seed, c.runs),
            classname,
            problem: None,
            out: format!(
                "{} of {} admissible episodes certified",
                c.certified, c.admissible
            ),
        });
    }
    document(&format!("vcz stress {}", c.name), &cases)
}

fn episode_case(c: &StressSuite, classname: &str, r: &Row, v: &serde_json::Value) -> Case {
    let command = (c.replay)(r.episode);
    let outcome = r.outcome();
    let first = &v["summary"]["certificate"]["first_violation"];
    let mut message = match (first.is_object(), outcome) {
        (true, _) => format!(
            "{}: first violation at t = {} with obstacle #{}, depth {}",
            outcome.as_str(),
            first["time"],
            first["obstacle"],
            first["depth"]
        ),
        (false, Outcome::Error) => format!("error: {}", v["error"].as_str().unwrap_or("")),
        (false, _) => match v["summary"]["notes"].as_array().and_then(|n| n.first()) {
            Some(note) => format!("{}: {}", outcome.as_str(), note.as_str().unwrap_or("")),
            None => outcome.as_str().to_string(),
        },
    };
    let _ = write!(message, "; replay: {command}");
    let mut body = format!("replay: {command}\nparams: {}\n", v["params"]);
    for n in v["summary"]["notes"].as_array().into_iter().flatten() {
        let _ = writeln!(body, "- {}", n.as_str().unwrap_or(""));
    }
    let (element, kind) = match outcome {
        Outcome::Error => ("error", "error"),
        o => ("failure", o.as_str()),
    };
    Case {
        name: format!("episode {}", r.episode),
        classname: classname.to_string(),
        problem: Some(Problem {
            element,
            kind: kind.to_string(),
            message,
            body,
        }),
        out: format!(
            "run seed {}, verdict {}, min clearance {}",
            r.seed,
            r.verdict_name(),
            r.clearance.map_or("none".into(), |c| c.to_string())
        ),
    }
}
