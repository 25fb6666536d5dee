//! The tuned world file: the source file with only the tuned numbers replaced, so its comments,
//! layout and every other line stay the user's (`toml_edit` keeps each value's decoration).

use super::Gains;
use toml_edit::{DocumentMut, Item, Value};

/// Where each tuned gain lives in a world file.
fn path_of(name: &str) -> [&'static str; 3] {
    match name {
        "k1" => ["controller", "cascade", "k1"],
        "k2" => ["controller", "cascade", "k2"],
        "rho0" => ["controller", "cascade", "rho0"],
        "rho_inf" => ["controller", "cascade", "rho_inf"],
        "decay" => ["controller", "cascade", "decay"],
        _ => ["controller", "gain", ""],
    }
}

/// `text` (a world file) with each of `gains` written in place of the number it holds, in
/// every `[[bodies]]` table of a world of several; an unchanged value keeps its text. `Err`
/// names a gain the file does not hold as a number.
pub fn with_gains_text(text: &str, gains: &Gains) -> Result<String, String> {
    let mut doc: DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| e.to_string())?;
    match doc
        .get("bodies")
        .and_then(Item::as_array_of_tables)
        .map(|a| a.len())
    {
        Some(n) => {
            for i in 0..n {
                let body = doc
                    .as_item_mut()
                    .get_mut("bodies")
                    .and_then(|b| b.get_mut(i))
                    .ok_or_else(|| format!("body {i}: no `[[bodies]]` table"))?;
                set_gains(body, gains).map_err(|e| format!("body {i}: {e}"))?;
            }
        }
        None => set_gains(doc.as_item_mut(), gains)?,
    }
    Ok(doc.to_string())
}

/// Writes `gains` under `root` (a file's top level, or one `[[bodies]]` table).
fn set_gains(root: &mut Item, gains: &Gains) -> Result<(), String> {
    for (name, &value) in gains.names.iter().zip(&gains.values) {
        let [a, b, c] = path_of(name);
        let mut item: &mut Item = root;
        for key in [a, b, c].into_iter().filter(|k| !k.is_empty()) {
            item = item
                .get_mut(key)
                .ok_or_else(|| format!("the world file has no `{a}.{b}` key `{name}`"))?;
        }
        let slot = item
            .as_value_mut()
            .ok_or_else(|| format!("`{name}` in the world file is not a value"))?;
        let old = slot
            .as_float()
            .or_else(|| slot.as_integer().map(|i| i as f64));
        if old == Some(value) {
            continue;
        }
        let decor = slot.decor().clone();
        *slot = Value::from(value);
        *slot.decor_mut() = decor;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_tuned_numbers_change() {
        let text = "# a world\n[controller]\nzone_radius = 0.3 # r_c\n\n[controller.cascade]\n\
                    k1 = 2.0   # outer\nk2 = 20\nrho0 = 1.0\nrho_inf = 0.3\ndecay = 1.0\n";
        let gains = Gains {
            names: vec!["k1", "k2", "rho0", "rho_inf", "decay"],
            values: vec![0.8, 43.5, 1.0, 0.3, 1.5],
        };
        let out = with_gains_text(text, &gains).expect("edits");
        assert_eq!(
            out,
            "# a world\n[controller]\nzone_radius = 0.3 # r_c\n\n[controller.cascade]\n\
             k1 = 0.8   # outer\nk2 = 43.5\nrho0 = 1.0\nrho_inf = 0.3\ndecay = 1.5\n"
        );
        let ode = "[controller]\ngain = -2.0 # k\n";
        let one = Gains {
            names: vec!["gain"],
            values: vec![-3.25],
        };
        assert_eq!(
            with_gains_text(ode, &one).expect("edits"),
            "[controller]\ngain = -3.25 # k\n"
        );
        // An inline cascade table is edited in place too.
        let inline = "[controller]\ncascade = { k1 = 2.0, k2 = 20, rho0 = 1.0, rho_inf = 0.3, \
                      decay = 1.0 } # mine\n";
        assert_eq!(
            with_gains_text(inline, &gains).expect("edits"),
            "[controller]\ncascade = { k1 = 0.8, k2 = 43.5, rho0 = 1.0, rho_inf = 0.3, \
             decay = 1.5 } # mine\n"
        );
        let e = with_gains_text("[controller]\n", &gains).expect_err("no cascade");
        assert!(e.contains("k1"), "{e}");
        // Every body of a world of several, each in place.
        let bodies = "[[bodies]]\n[bodies.controller]\ngain = -2.0\n\n\
                      [[bodies]]\n[bodies.controller]\ngain = 2.0 # b\n";
        assert_eq!(
            with_gains_text(bodies, &one).expect("edits"),
            "[[bodies]]\n[bodies.controller]\ngain = -3.25\n\n\
             [[bodies]]\n[bodies.controller]\ngain = -3.25 # b\n"
        );
    }
}
