//! The figures of a run: `vcz run --plot`, `vcz plot DIR`, and the library's `plot_dir`.
//!
//! Runs the paper's world into fresh temporary folders and checks that every figure is written
//! as a real PNG and SVG, that drawing the same run twice gives the same SVG bytes, and that a
//! run without `--plot` writes no figure at all. The same figures of a run of several bodies
//! draw every body in its own colour.

use std::path::{Path, PathBuf};

use crate::support::cli;
use crate::support::cli::{tmp, vcz_ok as vcz};
use vcz::report::plot::style;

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

/// The most points of any one stroke (`<polyline>`) drawn in `color` (`#RRGGBB`) in an SVG
/// of plotters': a body's path is one long stroke, its dashes and marks are short ones.
fn longest_stroke(svg: &str, color: &str) -> usize {
    let needle = format!("stroke=\"{}\"", color.to_uppercase());
    svg.split("<polyline")
        .skip(1)
        .filter(|e| e[..e.find("/>").unwrap_or(e.len())].contains(&needle))
        .filter_map(|e| {
            let start = e.find("points=\"")? + 8;
            Some(
                e[start..start + e[start..].find('"')?]
                    .split_whitespace()
                    .count(),
            )
        })
        .max()
        .unwrap_or(0)
}

/// The bodies of `n` whose colour has no long stroke (a path or a time series) in `svg`:
/// longer than any ring drawn in it (a target is 129 points, a zone is dashed).
fn missing_bodies(svg: &str, n: usize) -> Vec<usize> {
    (0..n)
        .filter(|&i| longest_stroke(svg, &style::hex(style::body_color(i))) < 200)
        .collect()
}

/// `worlds/NAME.toml` run and plotted in a scratch folder.
fn plotted(name: &str) -> PathBuf {
    let dir = tmp(name);
    let d = dir.to_str().expect("utf-8");
    vcz(&["run", &format!("worlds/{name}.toml"), "--out", d]);
    vcz(&["plot", d]);
    dir
}

/// `worlds/swap4.toml`'s figures: all five, each drawing every body's path or curves as a
/// long stroke in the body's own colour; the trajectory a real 1200 x 900 PNG with the same
/// bytes when drawn again. The negative twin: a fifth body, absent, is found missing.
#[test]
fn four_bodies_are_each_drawn_in_every_figure() {
    let dir = plotted("swap4");
    let (w, h, colors) = png_stats(&dir.join("trajectory.png"));
    assert_eq!((w, h), (1200, 900));
    assert!(colors > 50, "trajectory.png has only {colors} colors");
    for name in FIGURES {
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).expect("svg");
        // swap4 has no obstacle: its clearance panel has no curve of any body.
        let expected = if name == "clearance" {
            vec![0, 1, 2, 3]
        } else {
            vec![]
        };
        assert_eq!(missing_bodies(&svg, 4), expected, "{name}.svg");
        assert_eq!(
            missing_bodies(&svg, 5).last(),
            Some(&4),
            "{name}.svg: body 4 is absent"
        );
    }
    let svg = std::fs::read_to_string(dir.join("trajectory.svg")).expect("svg");
    vcz(&["plot", dir.to_str().expect("utf-8")]);
    let again = std::fs::read_to_string(dir.join("trajectory.svg")).expect("svg");
    assert!(
        svg == again,
        "drawing the same run twice must give the same bytes"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `worlds/aisle.toml` (two bodies, two walls): each body's clearance to the walls is drawn.
#[test]
fn each_body_has_its_clearance_curves() {
    let dir = plotted("aisle");
    for name in FIGURES {
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).expect("svg");
        assert_eq!(missing_bodies(&svg, 2), Vec::<usize>::new(), "{name}.svg");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Body colours: the first eight fixed, all of the first 256 distinct from one another's
/// neighbours and from every obstacle colour; one body keeps the figures' classic colours.
#[test]
fn body_colours_are_distinct() {
    let c: Vec<_> = (0..256).map(style::body_color).collect();
    for i in 1..c.len() {
        assert_ne!(c[i], c[i - 1], "bodies {} and {i}", i - 1);
    }
    for (i, b) in c.iter().enumerate() {
        assert!(
            !style::OBSTACLES.contains(b),
            "body {i} looks like an obstacle"
        );
    }
    assert_eq!(c[0], style::BODIES[0]);
    let alone = style::look(1, 0);
    assert_eq!(
        (alone.body, alone.zone, alone.target),
        (style::BODY, style::ZONE, style::TARGET)
    );
    assert_eq!(style::look(2, 1).zone, style::body_color(1));
}
