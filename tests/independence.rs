//! The judge's wall (DESIGN §3): nothing under `src/certify/` may name the controller's module
//! (or the loop that joins both sides). If this fails, a certificate could be trusting the
//! controller's own geometry.

use std::path::{Path, PathBuf};

/// Lines of `text` that refer to the `control` module or to `sim` (which sees it).
fn forbidden_references(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        for word in ["control", "sim"] {
            let mut rest = code;
            while let Some(p) = rest.find(word) {
                let before = rest[..p].chars().last();
                let after = &rest[p + word.len()..];
                let ident_before = before.is_some_and(|c| c.is_alphanumeric() || c == '_');
                let is_path = after.starts_with("::")
                    || after.starts_with(';')
                    || after.starts_with(" as ")
                    || after.starts_with('}')
                    || after.starts_with(',');
                if !ident_before && is_path {
                    out.push(format!("line {}: {}", i + 1, line.trim()));
                }
                rest = &rest[p + word.len()..];
            }
        }
    }
    out
}

fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir)
        .expect("src/certify exists")
        .flatten()
    {
        let p = e.path();
        if p.is_dir() {
            v.extend(rust_files(&p));
        } else if p.extension().is_some_and(|x| x == "rs") {
            v.push(p);
        }
    }
    v
}

#[test]
fn certify_never_names_the_controller() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/certify");
    let files = rust_files(&dir);
    assert!(
        files.len() >= 2,
        "expected the judge's sources under {}",
        dir.display()
    );
    let mut bad = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("readable");
        for r in forbidden_references(&text) {
            bad.push(format!("{}: {r}", f.display()));
        }
    }
    assert!(
        bad.is_empty(),
        "the judge names the controller:\n{}",
        bad.join("\n")
    );
}

/// The scanner itself must catch the imports it exists to catch.
#[test]
fn scanner_catches_controller_imports() {
    for src in [
        "use crate::control::qp::CbfQp;",
        "use crate::{control, world};",
        "    let b = crate::control::barrier::avoid(c, b, v, r, rc);",
        "use super::super::control;",
        "use crate::sim::run;",
    ] {
        assert!(!forbidden_references(src).is_empty(), "missed: {src}");
    }
    for ok in [
        "//! It never reads the controller.",
        "/// the controller's bounding balls are not used",
        "let controlled = 1;",
        "fn simulate() {}",
    ] {
        assert!(forbidden_references(ok).is_empty(), "false alarm: {ok}");
    }
}
