//! `vcz stress --plot`: a small campaign writes its three figures as real PNG and SVG, the
//! scatter names one of the campaign's sampled parameters, and re-plotting the same folder with
//! the library's `plot_campaign`, or `vcz plot DIR` after the figures are deleted, gives the
//! same SVG bytes.

use std::path::Path;
use std::process::Command;

const FIGURES: [&str; 3] = ["clearance_histogram", "success_rate", "clearance_scatter"];

use crate::support::cli::{s, tmp_path as temp_dir, vcz_ok};

fn png_size(path: &Path) -> (u32, u32) {
    let file = std::fs::File::open(path).expect("open png");
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("a PNG frame");
    let distinct: std::collections::BTreeSet<&[u8]> = buf[..info.buffer_size()]
        .chunks(info.color_type.samples())
        .collect();
    assert!(distinct.len() > 8, "{}: nearly blank", path.display());
    (info.width, info.height)
}

/// The text of every `<text>` element of an SVG, in order.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| Some(t[t.find('>')? + 1..t.find("</text>")?].to_string()))
        .collect()
}

#[test]
fn stress_plot_writes_campaign_figures_deterministically() {
    let dir = temp_dir("run");
    let out = Command::new(env!("CARGO_BIN_EXE_vcz"))
        .args(["stress", "tests/fixtures/stress/crossing.toml"])
        .args(["--runs", "12", "--seed", "3", "--quiet", "--plot", "--out"])
        .arg(&dir)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("vcz runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    // Exit 1 is a finished campaign with a failed episode (the README's exit-code table).
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let mut first = Vec::new();
    for name in FIGURES {
        let png = dir.join(format!("{name}.png"));
        let svg = dir.join(format!("{name}.svg"));
        assert!(
            stdout.contains(&format!("wrote {}", png.display())),
            "{stdout}"
        );
        assert!(
            stdout.contains(&format!("wrote {}", svg.display())),
            "{stdout}"
        );
        assert_eq!(png_size(&png), (1100, 560), "{name}");
        let text = std::fs::read_to_string(&svg).expect("read svg");
        assert!(
            text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
            "{name}"
        );
        assert!(text.len() > 5000 && text.contains("<text"), "{name}");
        first.push(text);
    }

    let campaign: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("campaign.json")).expect("campaign.json"),
    )
    .expect("campaign.json parses");
    let params: Vec<&str> = campaign["campaign"]["parameters"]
        .as_array()
        .expect("parameters")
        .iter()
        .filter_map(|p| p.as_str())
        .collect();
    assert!(!params.is_empty());
    let scatter = &first[2];
    assert!(
        scatter.contains("Spearman"),
        "the scatter says how it chose"
    );
    assert!(
        params
            .iter()
            .any(|p| scatter.contains(&format!("min clearance vs {p}:"))),
        "the scatter's title names one of {params:?}"
    );
    assert!(first[1].contains("Wilson 95%"));
    assert!(first[0].contains("certified: "));
    let again = vcz::report::plot::plot_campaign(&dir).expect("re-plot");
    assert_eq!(again.len(), 6);
    for (name, before) in FIGURES.iter().zip(&first) {
        let after = std::fs::read_to_string(dir.join(format!("{name}.svg"))).expect("svg");
        assert!(after == *before, "{name}.svg differs when drawn twice");
    }
    // `vcz plot CAMPAIGN_DIR` redraws a finished campaign's figures, deleted or not.
    for name in FIGURES {
        std::fs::remove_file(dir.join(format!("{name}.svg"))).expect("remove");
        std::fs::remove_file(dir.join(format!("{name}.png"))).expect("remove");
    }
    let stdout = vcz_ok(&["plot", s(&dir)]);
    for (name, before) in FIGURES.iter().zip(&first) {
        let svg = dir.join(format!("{name}.svg"));
        assert!(
            stdout.contains(&format!("wrote {}", svg.display())),
            "{stdout}"
        );
        assert!(dir.join(format!("{name}.png")).is_file(), "{name}.png");
        let after = std::fs::read_to_string(&svg).expect("svg");
        assert!(
            after == *before,
            "{name}.svg differs when redrawn by vcz plot"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A campaign and a world with long names: every figure's legend holds both whole, wrapped
/// onto lines that fit the column (each under 46 characters, about the column's width),
/// never cut at its edge as they were.
#[test]
fn campaign_legends_wrap_long_names_instead_of_cutting_them() {
    let dir = temp_dir("long-names");
    std::fs::create_dir_all(&dir).expect("scratch");
    let world = "crossing_with_a_name_long_enough_to_fill_the_legend_column";
    let campaign = "fast crossers, heavier bodies, gusts, and a name that runs on";
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/stress/crossing.toml"),
    )
    .expect("fixture")
    .replace("name = \"crossing\"", &format!("name = \"{world}\""))
    .replace(
        "name = \"fast crossers\"",
        &format!("name = \"{campaign}\""),
    );
    let file = dir.join("long.toml");
    std::fs::write(&file, text).expect("written");
    let out = dir.join("out");
    let run = Command::new(env!("CARGO_BIN_EXE_vcz"))
        .args([
            "stress",
            s(&file),
            "--runs",
            "2",
            "--seed",
            "3",
            "--quiet",
            "--plot",
        ])
        .args(["--out", s(&out)])
        .output()
        .expect("vcz runs");
    assert!(matches!(run.status.code(), Some(0 | 1)), "{run:?}");
    for name in FIGURES {
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).expect("svg");
        let texts = svg_texts(&svg);
        let joined: String = texts.concat().split_whitespace().collect();
        for whole in [format!("world: {world}"), format!("campaign: {campaign}")] {
            let squeezed: String = whole.split_whitespace().collect();
            assert!(
                joined.contains(&squeezed),
                "{name}: no `{whole}` in {texts:?}"
            );
        }
        // The lines that carry the two names (the chart's own title is not the legend's).
        let pieces = ["crossing", "column", "crossers", "runs on", "heavier"];
        for t in texts
            .iter()
            .filter(|t| pieces.iter().any(|p| t.contains(p)))
        {
            assert!(
                t.trim().chars().count() < 46,
                "{name}: `{}` runs past the legend",
                t.trim()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
