//! Colors, the embedded font, and the legend column every figure carries on its right.
//!
//! Obstacle `j` always has [`obstacle_color`]`(j)`, in every figure and in the replay page,
//! so a reader can match a clearance curve to a shape in the plane.

use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::sync::OnceLock;

/// The font every figure uses (DejaVu Sans, embedded so that output does not depend on the
/// machine's fonts; license in `assets/fonts/DejaVuSans-LICENSE.txt`).
const FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
/// The family name the font is registered under.
pub const FAMILY: &str = "sans-serif";

/// Registers the embedded font once; `false` if it could not be parsed.
pub fn ensure_font() -> bool {
    static DONE: OnceLock<bool> = OnceLock::new();
    *DONE.get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok())
}

/// The figure font, about `size` pixels tall (plotters draws glyphs at `1 / 1.24` of the
/// nominal size, which this undoes).
pub fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size * 1.24).into_font())
}

/// A darker shade of `c` (for a second line in an obstacle's color).
pub fn darker(c: RGBColor) -> RGBColor {
    let f = |v: u8| (v as f64 * 0.55) as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// The body and its path.
pub const BODY: RGBColor = RGBColor(31, 80, 220);
/// The zone `B(c, r_c)` and its center `c(t)`.
pub const ZONE: RGBColor = RGBColor(130, 60, 200);
/// The target ball.
pub const TARGET: RGBColor = RGBColor(30, 150, 60);
/// The shrinking reach ball.
pub const REACH: RGBColor = RGBColor(20, 100, 50);
/// Limits (xi = 1, the force limit, contact).
pub const LIMIT: RGBColor = RGBColor(210, 20, 20);
/// Secondary series (xi2, the applied force).
pub const SECOND: RGBColor = RGBColor(0, 150, 170);
/// Debris.
pub const DEBRIS: RGBColor = RGBColor(120, 110, 100);
/// Light grid lines.
pub const GRID: RGBColor = RGBColor(225, 225, 225);

/// Obstacle colors, by world index (wrapping).
pub const OBSTACLES: [RGBColor; 8] = [
    RGBColor(230, 120, 20),
    RGBColor(200, 40, 60),
    RGBColor(190, 60, 170),
    RGBColor(140, 90, 40),
    RGBColor(150, 150, 0),
    RGBColor(0, 140, 140),
    RGBColor(240, 110, 150),
    RGBColor(90, 90, 90),
];

/// Obstacle `j`'s color.
pub fn obstacle_color(j: usize) -> RGBColor {
    OBSTACLES[j % OBSTACLES.len()]
}

/// Body colours of a multi-body run, by world index: blues, greens and violets, apart from
/// the obstacles' oranges and reds.
pub const BODIES: [RGBColor; 8] = [
    RGBColor(31, 80, 220),
    RGBColor(40, 150, 40),
    RGBColor(130, 60, 200),
    RGBColor(0, 160, 180),
    RGBColor(20, 30, 110),
    RGBColor(140, 170, 0),
    RGBColor(190, 110, 230),
    RGBColor(0, 100, 90),
];

/// Body `i`'s colour: the first eight from [`BODIES`], then hues a golden angle apart (so
/// neighbours in a large swarm differ), kept out of the obstacles' orange-red band.
pub fn body_color(i: usize) -> RGBColor {
    if let Some(&c) = BODIES.get(i) {
        return c;
    }
    // Hues from 90 to 330 degrees (green through blue to magenta).
    let hue = 90.0 + (i as f64 * 137.507_764).rem_euclid(240.0);
    hsv(hue, 0.75, 0.75)
}

/// Runs with at most this many bodies show the reach balls (figures and replay page): with
/// more, their large early circles (at least each start's distance to its target) hide the
/// plane.
pub const REACH_BALLS: usize = 1;

/// The colours of one body and what is its own (zone, target, reach ball), the same in the
/// figures and the replay page.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    /// The body, its path and its marks.
    pub body: RGBColor,
    /// Its zone and the zone centre's path.
    pub zone: RGBColor,
    /// Its target ball.
    pub target: RGBColor,
    /// Its shrinking reach ball.
    pub reach: RGBColor,
}

/// Body `i` of `n`: alone, each part in its own colour ([`BODY`], [`ZONE`], [`TARGET`],
/// [`REACH`]); among several, every part in the body's colour ([`body_color`]), so that a
/// zone and a target can be told whose they are.
pub fn look(n: usize, i: usize) -> Look {
    if n == 1 {
        return Look {
            body: BODY,
            zone: ZONE,
            target: TARGET,
            reach: REACH,
        };
    }
    let c = body_color(i);
    Look {
        body: c,
        zone: c,
        target: c,
        reach: c,
    }
}

/// An RGB colour from hue (degrees), saturation and value in `[0, 1]`.
fn hsv(h: f64, s: f64, v: f64) -> RGBColor {
    let c = v * s;
    let x = c * (1.0 - ((h / 60.0).rem_euclid(2.0) - 1.0).abs());
    let (r, g, b) = match (h / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    let byte = |u: f64| ((u + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    RGBColor(byte(r), byte(g), byte(b))
}

/// `#rrggbb`, for the replay page.
pub fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// How a legend entry is drawn.
#[derive(Clone, Copy, Debug)]
pub enum Key {
    /// A line, solid or dashed.
    Line {
        /// Color.
        color: RGBColor,
        /// Width in pixels.
        width: u32,
        /// Dashed.
        dashed: bool,
    },
    /// A filled patch with an outline.
    Fill(RGBColor),
    /// A square marker.
    Marker(RGBColor),
    /// Plain text (a note, not a series).
    Note,
}

/// One legend row.
#[derive(Clone, Debug)]
pub struct Entry {
    /// Its key.
    pub key: Key,
    /// Its text.
    pub label: String,
}

impl Entry {
    /// A legend row.
    pub fn new(key: Key, label: impl Into<String>) -> Entry {
        Entry {
            key,
            label: label.into(),
        }
    }
}

/// The house grid and label fonts on a chart's mesh (`light`: how strong the minor lines are).
pub fn grid<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
    light: f64,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB> {
    mesh.label_style(font(13.0))
        .axis_desc_style(font(14.0))
        .light_line_style(GRID.mix(light))
        .bold_line_style(GRID)
}

/// A chart on `area` with the house caption, margin and label areas.
pub fn chart<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    y_labels: u32,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.caption(caption, font(17.0))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(y_labels);
    b
}

/// Draws the legend column: a framed box titled "legend", one row per entry; a label too
/// long for the column is wrapped onto further lines (at spaces, or inside a word longer than
/// a line) rather than cut at the column's edge.
pub fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, _) = area.dim_in_pixel();
    let w = w as i32;
    let (row, more, top) = (24, 17, 40);
    let text = font(13.0).pos(Pos::new(HPos::Left, VPos::Center));
    let x = 14;
    let indent = |e: &Entry| {
        if matches!(e.key, Key::Note) {
            x
        } else {
            x + 38
        }
    };
    let measure = |s: &str| {
        area.estimate_text_size(s, &text)
            .map_or(8 * s.chars().count() as i32, |(tw, _)| tw as i32)
    };
    let lines: Vec<Vec<String>> = entries
        .iter()
        .map(|e| wrap(&e.label, w - 12 - indent(e), &measure))
        .collect();
    let tall: i32 = lines
        .iter()
        .map(|l| row + more * (l.len() as i32 - 1))
        .sum();
    let h = top + tall + 8;
    area.draw(&Rectangle::new([(4, 16), (w - 8, h)], WHITE.filled()))?;
    area.draw(&Rectangle::new(
        [(4, 16), (w - 8, h)],
        BLACK.mix(0.5).stroke_width(1),
    ))?;
    area.draw(&Text::new("legend", (12, 22), font(14.0)))?;
    let mut y = top + 12;
    for (e, label) in entries.iter().zip(&lines) {
        key(area, e.key, x, y)?;
        for (k, l) in label.iter().enumerate() {
            area.draw(&Text::new(
                l.clone(),
                (indent(e), y + more * k as i32),
                text.clone(),
            ))?;
        }
        y += row + more * (label.len() as i32 - 1);
    }
    Ok(())
}

/// An entry's key (line, swatch or marker) at the row centred on `y`.
fn key<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    key: Key,
    x: i32,
    y: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    match key {
        Key::Line {
            color,
            width,
            dashed,
        } => {
            let style = color.stroke_width(width);
            if dashed {
                for k in 0..3 {
                    let a = x + k * 11;
                    area.draw(&PathElement::new(vec![(a, y), (a + 6, y)], style))?;
                }
            } else {
                area.draw(&PathElement::new(vec![(x, y), (x + 28, y)], style))?;
            }
        }
        Key::Fill(color) => {
            area.draw(&Rectangle::new(
                [(x, y - 6), (x + 28, y + 6)],
                color.mix(0.3).filled(),
            ))?;
            area.draw(&Rectangle::new(
                [(x, y - 6), (x + 28, y + 6)],
                color.stroke_width(1),
            ))?;
        }
        Key::Marker(color) => {
            area.draw(&Rectangle::new(
                [(x + 9, y - 5), (x + 19, y + 5)],
                color.filled(),
            ))?;
        }
        Key::Note => {}
    }
    Ok(())
}

/// `label` in lines of at most `width` pixels as `measure` counts them: broken at spaces,
/// and a word wider than a line broken inside it. Never an empty list.
pub fn wrap(label: &str, width: i32, measure: &dyn Fn(&str) -> i32) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in label.split(' ') {
        let joined = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if measure(&joined) <= width {
            line = joined;
            continue;
        }
        if !line.is_empty() {
            out.push(std::mem::take(&mut line));
        }
        // The word alone: cut it where it no longer fits.
        for c in word.chars() {
            line.push(c);
            if measure(&line) > width && line.chars().count() > 1 {
                line.pop();
                out.push(std::mem::take(&mut line));
                line.push(c);
            }
        }
    }
    out.push(line);
    out
}

#[cfg(test)]
mod tests {
    use super::wrap;

    #[test]
    fn a_long_label_wraps_at_spaces_and_inside_a_long_word() {
        let px = |s: &str| 10 * s.chars().count() as i32;
        assert_eq!(wrap("world: a, seed 1", 200, &px), vec!["world: a, seed 1"]);
        assert_eq!(
            wrap("world: tests/fixtures/x.toml, seed 1", 160, &px),
            vec!["world:", "tests/fixtures/x", ".toml, seed 1"]
        );
        for l in wrap(
            "campaign: heavier bodies, gusts up to 20 N, shifted",
            120,
            &px,
        ) {
            assert!(px(&l) <= 120, "{l}");
        }
        assert_eq!(wrap("", 100, &px), vec![""]);
    }
}
