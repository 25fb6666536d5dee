//! The figures of a run: `vcz run --plot`, `vcz plot DIR`, and the library's `plot_dir`.
//!
//! Runs the paper's world into fresh temporary folders and checks that every figure is written
//! as a real PNG and SVG, that drawing the same run twice gives the same SVG bytes, and that a
//! run without `--plot` writes no figure at all.

use std::path::{Path, PathBuf};

use crate::support::cli;
use crate::support::cli::{tmp, vcz_ok as vcz};

const FIGURES: [&str; 5] = ["trajectory", "states", "clearance", "barriers", "effort"];

fn run_paper(dir: &Path, plot: bool) {
    let d = dir.to_str().expect("utf-8 path");
    let mut args = vec!["run", "worlds/paper.toml", "--out", d];
    if plot {
        args.push("--plot");
    }
    vcz(&args);
}

fn figure_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("read dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "png" || x == "svg"))
        .collect();
    v.sort();
    v
}

/// Decodes a PNG and returns its size and number of distinct colors.
fn png_stats(path: &Path) -> (u32, u32, usize) {
    let file = std::fs::File::open(path).expect("open png");
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap_or_else(|e| panic!("{}: not a PNG: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("decode png");
    let bpp = info.color_type.samples();
    let colors: std::collections::BTreeSet<&[u8]> = buf[..info.buffer_size()].chunks(bpp).collect();
    (info.width, info.height, colors.len())
}

fn check_figures(dir: &Path) {
    for name in FIGURES {
        let png = dir.join(format!("{name}.png"));
        let (w, h, colors) = png_stats(&png);
        assert!(w >= 800 && h >= 400, "{name}.png is {w}x{h}");
        assert!(colors > 50, "{name}.png has only {colors} colors: blank?");
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).expect("svg");
        assert!(
            svg.trim_start().starts_with("<svg"),
            "{name}.svg does not start with <svg"
        );
        assert!(svg.trim_end().ends_with("</svg>"), "{name}.svg is cut");
        assert!(svg.len() > 10_000, "{name}.svg is only {} bytes", svg.len());
        for needed in ["<text", "<polyline", "t [s]"] {
            let needed = if name == "trajectory" && needed == "t [s]" {
                "x1 [m]"
            } else {
                needed
            };
            assert!(svg.contains(needed), "{name}.svg has no `{needed}`");
        }
        assert!(svg.contains("legend"), "{name}.svg has no legend");
    }
}

fn svg_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    FIGURES
        .iter()
        .map(|n| {
            let p = dir.join(format!("{n}.svg"));
            (n.to_string(), std::fs::read(&p).expect("svg bytes"))
        })
        .collect()
}

#[test]
fn a_run_without_plot_writes_no_figures() {
    let dir = tmp("noplot");
    run_paper(&dir, false);
    assert!(dir.join("trace.csv").is_file());
    assert_eq!(
        figure_files(&dir),
        Vec::<PathBuf>::new(),
        "figures without --plot"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn figures_are_written_and_deterministic() {
    // `vcz run --plot` in one folder.
    let a = tmp("plot-a");
    run_paper(&a, true);
    check_figures(&a);
    assert_eq!(
        figure_files(&a).len(),
        2 * FIGURES.len(),
        "{:?}",
        figure_files(&a)
    );
    let first = svg_bytes(&a);

    // `vcz plot DIR` again on the same run: the same bytes.
    let out = vcz(&["plot", a.to_str().expect("utf-8")]);
    assert!(out.contains("trajectory.svg"), "vcz plot printed: {out}");
    for ((n, x), (_, y)) in first.iter().zip(svg_bytes(&a)) {
        assert!(
            *x == y,
            "{n}.svg differs when drawn twice from the same run"
        );
    }

    // A second, independent run and plot in another process: the same bytes again.
    let b = tmp("plot-b");
    run_paper(&b, false);
    let written = vcz(&["plot", b.to_str().expect("utf-8")]);
    assert_eq!(written.lines().count(), 2 * FIGURES.len(), "{written}");
    for ((n, x), (_, y)) in first.iter().zip(svg_bytes(&b)) {
        assert!(
            *x == y,
            "{n}.svg differs between two renders of the same world"
        );
    }
    for n in FIGURES {
        let pa = std::fs::read(a.join(format!("{n}.png"))).expect("png");
        let pb = std::fs::read(b.join(format!("{n}.png"))).expect("png");
        assert!(pa == pb, "{n}.png differs between two renders");
    }
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn plot_dir_reports_a_missing_run() {
    let dir = tmp("missing");
    // `World::load` needs a large stack on some paths (see tests/world_errors.rs).
    let res = std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(move || {
            let r = vcz::report::plot::plot_dir(&dir)
                .map(|_| ())
                .map_err(|e| e.to_string());
            let _ = std::fs::remove_dir_all(&dir);
            r
        })
        .expect("spawn")
        .join()
        .expect("no panic");
    let err = res.expect_err("an empty folder has nothing to plot");
    assert!(err.contains("trace.csv"), "{err}");
}

/// `worlds/doorway.toml` moved 20 m east, its walls still at the static position (0, 0): the
/// walls' names are drawn on the walls, not at their reference point (the origin, here out
/// of view, where the label used to go and so was left out).
#[test]
fn wall_names_are_drawn_on_the_walls() {
    let text = std::fs::read_to_string(cli::root().join("worlds/doorway.toml")).expect("world");
    let moved = text
        .replace("start = [0.0, -3.0]", "start = [20.0, -3.0]")
        .replace(
            "[[3.0, -6.0], [3.0, -0.5625]]",
            "[[23.0, -6.0], [23.0, -0.5625]]",
        )
        .replace(
            "[[3.0, 0.5625], [3.0, 6.0]]",
            "[[23.0, 0.5625], [23.0, 6.0]]",
        )
        .replace("start = [5.0, -6.0]", "start = [25.0, -6.0]")
        .replace("center = [7.0, 0.5]", "center = [27.0, 0.5]");
    assert_eq!(moved.matches("23.0").count(), 4, "{moved}");
    let dir = cli::tmp("wall-labels");
    let world = dir.join("far.toml");
    std::fs::write(&world, moved).expect("written");
    let out = dir.join("out");
    let run = cli::vcz(&["run", cli::s(&world), "--plot", "--out", cli::s(&out)]);
    assert_eq!(cli::code(&run), 0, "{}", cli::stderr(&run));
    let svg = std::fs::read_to_string(out.join("trajectory.svg")).expect("svg");
    // plotters writes each text on a line of its own between its tags.
    for name in ["wall_south", "wall_north"] {
        assert!(
            svg.contains(&format!(">\n{name}\n</text>")),
            "no label {name}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
