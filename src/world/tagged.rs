//! Tables tagged by their first key (`kind = ...`, `type = ...`), read without buffering.
//!
//! Serde's internally tagged enums copy the whole table into a buffer before choosing the
//! variant, and every position inside it is lost: a bad value deep in a multi-line table would
//! be reported at the table's header. Reading the tag first (the crate keeps TOML key order)
//! and handing the rest of the table straight to the variant's fields keeps each value's line.

use serde::de::value::MapAccessDeserializer;
use serde::de::{Error, MapAccess};

/// Reads the tag, which must be the table's first key, and returns it with the rest of the table.
pub fn read_tag<'de, A: MapAccess<'de>>(
    mut map: A,
    tag: &str,
    table: &str,
    variants: &'static [&'static str],
) -> Result<(String, MapAccessDeserializer<A>), A::Error> {
    match map.next_key::<String>()?.as_deref() {
        Some(k) if k == tag => {}
        Some(other) => {
            return Err(A::Error::custom(format!(
                "`{tag}` must be the first key of {table} (found `{other}` first); it is one of {}",
                variants.join(", ")
            )));
        }
        None => return Err(A::Error::missing_field("tag")),
    }
    let value: String = map.next_value()?;
    if !variants.contains(&value.as_str()) {
        return Err(A::Error::unknown_variant(&value, variants));
    }
    Ok((value, MapAccessDeserializer::new(map)))
}

/// Implements `Deserialize` for a tagged enum by naming, per tag value, a function from the
/// rest of the table to the enum.
macro_rules! tagged_deserialize {
    ($ty:ty, $tag:literal, $table:literal, { $($name:literal => $build:expr),+ $(,)? }) => {
        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct V;
                impl<'de> serde::de::Visitor<'de> for V {
                    type Value = $ty;
                    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                        write!(f, "a table whose first key is `{}`", $tag)
                    }
                    fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<$ty, A::Error> {
                        const VARIANTS: &[&str] = &[$($name),+];
                        let (value, rest) = $crate::world::tagged::read_tag(map, $tag, $table, VARIANTS)?;
                        match value.as_str() {
                            $($name => ($build)(rest),)+
                            _ => unreachable!("read_tag checked the variant"),
                        }
                    }
                }
                d.deserialize_map(V)
            }
        }
    };
}
pub(crate) use tagged_deserialize;
