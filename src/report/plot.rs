//! Figures of a finished run, drawn with `plotters` from the run folder alone.
//!
//! [`plot_dir`] reads `DIR/trace.csv`, `DIR/world.toml` and `DIR/summary.json` and writes, next
//! to them, each figure as PNG and SVG, for a run of any number of bodies ([`run`] loads one
//! of N, every figure loops over them, each body in its [`style::look`]):
//!
//! - `trajectory`: the plane, with each body's path, the obstacles' true shapes at marked
//!   times (time written beside each marker, as the paper's Fig. 2a), the zones at those
//!   times, the targets and (one body) the shrinking reach ball;
//! - `states`: each coordinate over time inside the band `c ± r_c` (the paper's Fig. 2b);
//! - `clearance`: the judge's signed distance per obstacle, with its swept lower bound;
//! - `barriers`: `xi1` (and `xi2`) with the limit 1;
//! - `effort`: `|u|` (or `|F|`) and the applied force, with the force limit if any.
//!
//! Plotting runs only on request, after a run, from the files it wrote: the run loop never
//! calls it. Output is deterministic: the font is embedded, nothing iterates a hash map, and
//! numbers are formatted the same way each time, so rendering one run twice gives the same
//! bytes.
//!
//! A new figure (for example a campaign's histogram or scatter) is a type implementing
//! [`Figure`], drawn once for both backends by [`render`]; `figure!` declares one in a line.

/// Declares a figure type wrapping its data, with its file stem, size and drawing:
/// `draw f` calls `f(root, data)`; `panels f` stacks the time-series panels `f(data)`.
macro_rules! figure {
    ($(#[$doc:meta])* $ty:ident($data:ty), $name:literal, $size:expr, draw $f:path) => {
        figure!(@impl $(#[$doc])* $ty($data), $name, $size, |root, d| $f(root, d));
    };
    ($(#[$doc:meta])* $ty:ident($data:ty), $name:literal, $size:expr, panels $f:path) => {
        figure!(@impl $(#[$doc])* $ty($data), $name, $size, |root, d| {
            $crate::report::plot::panel::stacked(root, d, &$f(d))
        });
    };
    (@impl $(#[$doc:meta])* $ty:ident($data:ty), $name:literal, $size:expr,
        |$root:ident, $d:ident| $body:expr) => {
        $(#[$doc])*
        pub struct $ty<'a>(pub &'a $data);

        impl $crate::report::plot::Figure for $ty<'_> {
            fn name(&self) -> &str {
                $name
            }
            fn size(&self) -> (u32, u32) {
                $size
            }
            fn draw<DB: $crate::report::plot::Backend>(
                &self,
                $root: &plotters::drawing::DrawingArea<DB, plotters::coord::Shift>,
            ) -> $crate::report::plot::DrawResult {
                let $d = self.0;
                $body
            }
        }
    };
}

pub mod campaign;
pub mod clip;
pub mod data;
mod draw;
pub mod geom;
mod panel;
mod plane;
pub mod run;
mod series;
pub mod style;

use super::{ReportError, write_atomic};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

pub use campaign::plot_campaign;
pub use run::RunData;

/// What drawing returns: plotters' errors, boxed.
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// A plotters backend whose errors can be boxed into a [`DrawResult`] (both backends
/// [`render`] draws on): one bound in place of `DB: DrawingBackend` plus its `where` clause.
pub trait Backend: DrawingBackend<ErrorType: 'static> {}
impl<B: DrawingBackend<ErrorType: 'static>> Backend for B {}

/// The chart of a figure with numbers on both axes.
pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One figure, drawn the same way on any plotters backend.
pub trait Figure {
    /// File stem (`trajectory` gives `trajectory.png` and `trajectory.svg`).
    fn name(&self) -> &str;
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws the whole figure on `root`.
    fn draw<DB: Backend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

fn draw_error(path: &Path, e: impl std::fmt::Display) -> ReportError {
    ReportError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(format!("cannot draw the figure: {e}")),
    }
}

/// Renders `fig` into `dir/<name>.svg` and `dir/<name>.png` (each written atomically) and
/// returns both paths.
pub fn render(dir: &Path, fig: &impl Figure) -> Result<Vec<PathBuf>, ReportError> {
    let (w, h) = fig.size();
    let svg_path = dir.join(format!("{}.svg", fig.name()));
    let png_path = dir.join(format!("{}.png", fig.name()));
    if !style::ensure_font() {
        return Err(draw_error(
            &svg_path,
            "the embedded font could not be loaded",
        ));
    }

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        fig.draw(&root).map_err(|e| draw_error(&svg_path, e))?;
        root.present().map_err(|e| draw_error(&svg_path, e))?;
    }
    write_atomic(&svg_path, svg.as_bytes())?;

    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        fig.draw(&root).map_err(|e| draw_error(&png_path, e))?;
        root.present().map_err(|e| draw_error(&png_path, e))?;
    }
    let png = encode_png(&rgb, w, h).map_err(|e| draw_error(&png_path, e))?;
    write_atomic(&png_path, &png)?;
    Ok(vec![png_path, svg_path])
}

/// Encodes an RGB8 buffer as PNG.
fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut writer = enc.write_header()?;
        writer.write_image_data(rgb)?;
    }
    Ok(out)
}

/// Draws every figure of the run in `dir` (any number of bodies) and returns the files
/// written.
pub fn plot_dir(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let run = RunData::load(dir)?;
    let mut out = Vec::new();
    out.extend(render(dir, &plane::Trajectory(&run))?);
    out.extend(render(dir, &series::States(&run))?);
    out.extend(render(dir, &series::Clearance(&run))?);
    out.extend(render(dir, &series::Barriers(&run))?);
    out.extend(render(dir, &series::Effort(&run))?);
    Ok(out)
}
