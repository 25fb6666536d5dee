//! World names: a name becomes the folder `out/<name>/`, so it must be one safe path part.

use serde::Deserialize;

/// The longest world name (it becomes a folder name).
pub const MAX_NAME_LEN: usize = 100;

/// Why `name` cannot be a folder name under `out/`, if it cannot: names are refused, never
/// rewritten, so two worlds never map to one folder and the name on screen is the folder's.
pub fn name_problem(name: &str) -> Option<String> {
    let ok = |c: char| c.is_ascii_alphanumeric() || "._-".contains(c);
    if name.is_empty() || name == "." || name == ".." {
        Some(format!(
            "`{name}` is not a usable world name: it names the output folder out/<name>/"
        ))
    } else if name.len() > MAX_NAME_LEN {
        Some(format!(
            "a world name has at most {MAX_NAME_LEN} characters, found {}",
            name.len()
        ))
    } else {
        name.chars().find(|&c| !ok(c)).map(|c| {
            format!(
                "a world name may hold only letters, digits, `.`, `_` and `-` (it names the \
                 output folder out/<name>/); found {c:?} in `{name}`"
            )
        })
    }
}

/// Deserializes a world name that is safe as one path component (see [`name_problem`]).
pub(crate) fn safe_name<'de, D: serde::Deserializer<'de>>(d: D) -> Result<String, D::Error> {
    let name = String::deserialize(d)?;
    match name_problem(&name) {
        Some(m) => Err(serde::de::Error::custom(m)),
        None => Ok(name),
    }
}
