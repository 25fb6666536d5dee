//! The self-contained replay page (owned by the figures work).

use super::ReportError;
use std::path::{Path, PathBuf};

/// Writes `dir/replay.html` and returns its path.
pub fn write_replay(dir: &Path) -> Result<PathBuf, ReportError> {
    Err(ReportError::Read {
        path: dir.to_path_buf(),
        message: "the replay page is not implemented yet".into(),
    })
}
