//! Where a key sits in the world file, from the TOML parser's own spans (`toml::de::DeTable`),
//! never from a text search: a search for `gain` could land on the word "gains" in a
//! description.

use toml::de::{DeTable, DeValue};

/// Byte offset of the key at `path` (tables by key, arrays of tables by index, e.g.
/// `["obstacles", "2", "motion"]`); where the path stops existing, the deepest key that does;
/// 0 when not even the first key is there.
pub fn offset(text: &str, path: &[&str]) -> usize {
    let Ok(root) = DeTable::parse(text) else {
        return 0;
    };
    let mut best = 0;
    let mut value: Option<&DeValue> = None;
    let mut table: &DeTable = root.get_ref();
    for seg in path {
        if let Some(DeValue::Array(items)) = value {
            let Some(item) = seg.parse::<usize>().ok().and_then(|i| items.get(i)) else {
                break;
            };
            best = item.span().start;
            value = Some(item.get_ref());
            match item.get_ref() {
                DeValue::Table(t) => table = t,
                _ => break,
            }
            continue;
        }
        let Some((k, v)) = table.iter().find(|(k, _)| k.get_ref() == seg) else {
            break;
        };
        best = k.span().start;
        value = Some(v.get_ref());
        match v.get_ref() {
            DeValue::Table(t) => table = t,
            DeValue::Array(_) => {}
            _ => break,
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::offset;

    #[test]
    fn finds_the_key_not_a_word_in_a_description() {
        let text =
            "description = \"gains and costs\"\n[controller]\nzone_radius = 0.5\ngain = 0.0\n";
        assert_eq!(
            offset(text, &["controller", "gain"]),
            text.find("gain =").unwrap()
        );
        assert_eq!(
            offset(text, &["controller"]),
            text.find("controller]").unwrap()
        );
        assert_eq!(
            offset(text, &["controller", "cost"]),
            text.find("controller]").unwrap(),
            "an absent key points at its table"
        );
    }

    #[test]
    fn indexes_arrays_of_tables() {
        let text = "[[obstacles]]\nmotion = 1\n[[obstacles]]\nshape = 2\nmotion = 3\n";
        assert_eq!(
            offset(text, &["obstacles", "1", "motion"]),
            text.find("motion = 3").unwrap()
        );
        assert_eq!(offset(text, &["stress", "runs"]), 0);
    }
}
