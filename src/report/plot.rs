//! Figures of a run (owned by the figures work; see issue "Figures and a replay page").

use super::ReportError;
use std::path::{Path, PathBuf};

/// Draws every figure of the run in `dir` and returns the files written.
pub fn plot_dir(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    Err(ReportError::Read {
        path: dir.to_path_buf(),
        message: "plotting is not implemented yet".into(),
    })
}
