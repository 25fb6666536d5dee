//! The replay page without a browser (issue #17): it embeds every frame of the run (thinned
//! evenly to at most `MAX_FRAMES`, the last row kept) and references nothing outside itself.

use serde_json::Value;
use vcz::report::replay::MAX_FRAMES;

use crate::support::cli::{tmp_path as scratch, vcz_ok};

fn vcz(args: &[&str]) {
    vcz_ok(args);
}

/// The page's embedded JSON (the `vcz-data` script element).
fn embedded(page: &str) -> Value {
    let open = r#"<script type="application/json" id="vcz-data">"#;
    let start = page.find(open).expect("the data element") + open.len();
    let len = page[start..].find("</script>").expect("its end");
    serde_json::from_str(&page[start..start + len].replace("<\\/", "</")).expect("valid JSON")
}

/// Every reference the page makes to anything outside itself.
fn external_references(page: &str) -> Vec<String> {
    let lower = page.to_ascii_lowercase();
    let mut found = Vec::new();
    for attr in ["src=", "href=", "action=", "poster="] {
        for (i, _) in lower.match_indices(attr) {
            let value = lower[i + attr.len()..].trim_start_matches(['"', '\'']);
            if !(value.starts_with("data:") || value.starts_with('#')) {
                found.push(page[i..(i + 60).min(page.len())].to_string());
            }
        }
    }
    for call in [
        "http://",
        "https://",
        "//cdn",
        "@import",
        "url(",
        "fetch(",
        "xmlhttprequest",
        "websocket",
        "eventsource",
        "import(",
        "sendbeacon",
        "navigator.serviceworker",
    ] {
        // A whole word only: `syncUrl()` in the script is not CSS's `url(`.
        let word = |i: usize| {
            i == 0 || {
                let c = lower.as_bytes()[i - 1];
                !(c.is_ascii_alphanumeric() || c == b'_' || c == b'$')
            }
        };
        if let Some((i, _)) = lower.match_indices(call).find(|(i, _)| word(*i)) {
            found.push(page[i..(i + 60).min(page.len())].to_string());
        }
    }
    found
}

#[test]
fn the_page_embeds_every_frame_and_nothing_external() {
    let run = scratch("paper");
    let dir = run.to_str().expect("utf-8");
    vcz(&["run", "worlds/paper.toml", "--out", dir]);
    vcz(&["replay", dir]);
    let page = std::fs::read_to_string(run.join("replay.html")).expect("replay.html");
    let trace = std::fs::read_to_string(run.join("trace.csv")).expect("trace.csv");
    let rows = trace.lines().count() - 1;
    let data = embedded(&page);
    let t: Vec<f64> = data["frames"]["t"]
        .as_array()
        .expect("frame times")
        .iter()
        .map(|v| v.as_f64().expect("a time"))
        .collect();
    // The frames are the trace's rows 0, s, 2s, ... and the last, with the smallest whole
    // stride s that keeps them within MAX_FRAMES: every row of a short run.
    let trace_t: Vec<f64> = trace
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().and_then(|x| x.parse().ok()).expect("t"))
        .collect();
    let stride = rows.div_ceil(MAX_FRAMES).max(1);
    let mut expected: Vec<f64> = trace_t.iter().copied().step_by(stride).collect();
    if !(rows - 1).is_multiple_of(stride) {
        expected.push(trace_t[rows - 1]);
    }
    assert!(expected.len() <= MAX_FRAMES);
    assert_eq!(
        t.len(),
        expected.len(),
        "{rows} trace rows, stride {stride}"
    );
    for (a, b) in t.iter().zip(&expected) {
        assert!((a - b).abs() <= 1e-5, "frame at {a} is not the row at {b}");
    }
    assert_eq!(t[0], 0.0);
    assert!((t[t.len() - 1] - 10.0).abs() < 1e-9, "the last row is kept");
    for key in ["x", "y", "cx", "cy"] {
        let n = data["frames"][key].as_array().map_or(0, Vec::len);
        assert_eq!(n, t.len(), "frames.{key}");
    }
    assert_eq!(data["obstacles"].as_array().map(Vec::len), Some(2));
    assert_eq!(data["verdict"], "certified");
    assert_eq!(data["guarantee"], "intact");
    let external = external_references(&page);
    assert!(external.is_empty(), "the page references: {external:?}");
    let _ = std::fs::remove_dir_all(&run);
}

/// The checker's negative twin: each kind of outside reference is caught.
#[test]
fn the_external_reference_check_catches_what_it_claims() {
    let clean = r##"<link rel="icon" href="data:,"><a href="#t=3">x</a>"##;
    assert!(external_references(clean).is_empty());
    for bad in [
        r#"<img src="http://127.0.0.1/x.png">"#,
        r#"<script src='lib.js'></script>"#,
        r#"<link rel="stylesheet" href="style.css">"#,
        "<style>@import 'x.css';</style>",
        "<style>body { background: url(x.png) }</style>",
        "<script>fetch('/data')</script>",
        "<script>new WebSocket('ws://127.0.0.1')</script>",
    ] {
        assert!(!external_references(bad).is_empty(), "missed: {bad}");
    }
}
