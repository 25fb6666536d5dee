//! `vcz run --trace-obstacles` (issue #28): the paper world with far static discs, its trace
//! keeping only the paper's two obstacles' columns, is the paper world's own trace column by
//! column, bit for bit (`qp_rows` too: the controller leaves the far discs' rows out,
//! `src/control/far.rs`), with the certificate and summary of the full trace; the readers draw and replay it.

use vcz::app;
use vcz::report::trace::{CsvTrace, Distances, Pick};
use vcz::sim::{self, RunOptions};
use vcz::world::World;

use crate::support::cli::root;
use crate::support::script::{circle, obstacle, still};

fn paper() -> World {
    World::load(root().join("worlds/paper_rigid.toml")).expect("paper world")
}

/// The paper's rigid world with `n` static discs 30 m and more away.
fn crowded(n: usize) -> World {
    let mut w = paper();
    for k in 0..n {
        let (x, y) = (-30.0 - 3.0 * (k % 6) as f64, -30.0 - 3.0 * (k / 6) as f64);
        w.obstacles
            .push(obstacle(circle(0.2), still(x, y), 0.0, 0.0));
    }
    w
}

/// The streamed CSV and the summary (as JSON, its `run_id` unset) of one run.
fn run(w: &World, pick: Option<&[usize]>, distances: Distances) -> (String, String) {
    let options = RunOptions {
        trace_distances: distances,
        trace_obstacles: pick.map(Pick::new),
        ..RunOptions::default()
    };
    let mut csv = CsvTrace::new(Vec::new(), "trace.csv").with_pick(pick.map(Pick::new));
    let s = sim::run_into(w, &options, &mut csv).expect("runs");
    let text = String::from_utf8(csv.finish().expect("flushes")).expect("utf-8");
    (text, serde_json::to_string(&s).expect("serializes"))
}

/// Column name -> its cells, in header order.
fn columns(csv: &str) -> Vec<(String, Vec<String>)> {
    let mut lines = csv.lines();
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let mut cols: Vec<(String, Vec<String>)> =
        header.into_iter().map(|h| (h, Vec::new())).collect();
    for line in lines {
        for (c, cell) in line.split(',').enumerate() {
            cols[c].1.push(cell.to_string());
        }
    }
    cols
}

/// With the paper's obstacles picked, 24 far discs leave the paper world's default trace as it
/// is: the same header, every column the same text (so the same bits), `qp_rows` too; and
/// the summary is the one of the crowded world's full trace.
#[test]
fn picked_far_discs_leave_the_papers_columns() {
    let ((alone, _), w) = (run(&paper(), None, Distances::All), crowded(24));
    let (full, full_summary) = run(&w, None, Distances::All);
    for distances in [Distances::All, Distances::Near] {
        let (picked, summary) = run(&w, Some(&[0, 1]), distances);
        assert_eq!(summary, full_summary, "{distances:?}");
        let (a, p) = (columns(&alone), columns(&picked));
        let names = |c: &[(String, Vec<String>)]| c.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
        assert_eq!(names(&p), names(&a));
        for ((name, x), (_, y)) in a.iter().zip(&p) {
            let distance = name.starts_with('d') || name.starts_with('s');
            if distances == Distances::Near && distance {
                continue;
            }
            assert!(x == y, "{distances:?}: column {name} differs");
        }
    }
    // The full trace of the crowded world has the discs' columns, the picked one not.
    assert!(full.lines().next().is_some_and(|h| h.contains(",d25,")));
}

/// The negative twin: a pick of one obstacle has that one's columns only, and a name that is
/// not the world's is refused naming the ones it has.
#[test]
fn a_pick_drops_the_others_and_a_wrong_name_is_refused() {
    let w = crowded(3);
    let (picked, _) = run(&w, Some(&[1]), Distances::All);
    let header = picked.lines().next().expect("header");
    assert!(
        header.contains(",o1_x,") && header.ends_with(",d1,s1"),
        "{header}"
    );
    assert!(
        !header.contains("o0_x") && !header.contains(",d2"),
        "{header}"
    );
    let fleet = vcz::world::bodies::Fleet::of_one(w);
    let p = app::trace_pick(&fleet, "moving, #3").expect("a name and an index");
    assert_eq!(p.obstacles(), &[1, 3]);
    let e = app::trace_pick(&fleet, "moving,nowhere").expect_err("no such obstacle");
    assert!(e.to_string().contains("no obstacle `nowhere`"), "{e}");
    assert!(e.to_string().contains("static, moving"), "{e}");
}

/// The figures and the replay page read a picked trace (a missing pose from the motion law).
#[test]
fn readers_draw_a_picked_trace() {
    let w = crowded(4);
    let dir = std::env::temp_dir().join(format!("vcz-trace-pick-{}", std::process::id()));
    let options = RunOptions {
        trace_obstacles: Some(Pick::new(&[0])),
        ..RunOptions::default()
    };
    let fleet = vcz::world::bodies::Fleet::of_one(w.clone());
    let bytes = app::world_bytes(&w).expect("world text");
    let id = app::run_id(&bytes, 0, app::Origin::Run, &options);
    app::run_world_to_set(&dir, &bytes, &id, &fleet, &options).expect("runs");
    let page = vcz::report::replay::write_replay(&dir).expect("replay page");
    assert!(page.is_file());
    let figures = vcz::report::plot::plot_dir(&dir).expect("figures");
    assert!(!figures.is_empty());
    std::fs::remove_dir_all(&dir).ok();
}
