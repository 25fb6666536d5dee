//! `vcz run --trace-obstacles NAMES`: the obstacles whose columns `trace.csv` keeps.

use super::AppError;
use crate::report::trace::Pick;
use crate::world::bodies::Fleet;

/// The obstacles `names` names in `fleet` (comma-separated names, `#j` for the j-th, or
/// `none`), refused in words when one is not the world's.
pub fn trace_pick(fleet: &Fleet, names: &str) -> Result<Pick, AppError> {
    let obstacles = &fleet.bodies[0].obstacles;
    let labels: Vec<String> = obstacles
        .iter()
        .enumerate()
        .map(|(j, o)| o.label(j))
        .collect();
    let mut picked = Vec::new();
    for name in names.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if name == "none" {
            continue;
        }
        let by_index = name
            .strip_prefix('#')
            .and_then(|j| j.parse::<usize>().ok())
            .filter(|&j| j < obstacles.len());
        let by_name = labels.iter().position(|l| l == name);
        match by_name.or(by_index) {
            Some(j) => picked.push(j),
            None => {
                let shown: Vec<&str> = labels.iter().take(8).map(String::as_str).collect();
                let more = if labels.len() > 8 { ", ..." } else { "" };
                return Err(AppError::Input {
                    path: fleet.source.clone(),
                    message: format!(
                        "--trace-obstacles: no obstacle `{name}` (the world's {} are named {}{more}; `#j` is the j-th, `none` keeps no obstacle's columns)",
                        labels.len(),
                        shown.join(", ")
                    ),
                });
            }
        }
    }
    Ok(Pick::new(&picked))
}
