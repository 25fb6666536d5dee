//! The two walls (DESIGN §3). Nothing under `src/certify/` may name the controller's module
//! (or the loop that joins both sides): else a certificate could be trusting the controller's
//! own geometry. Nothing under `src/control/` may name the engine (rapier, parry), the plant,
//! the judge, the loop or the world's true shapes: else the controller could be reading the
//! truth it is judged against.

use std::path::{Path, PathBuf};

/// Lines of `text` that refer to the `control` module or to `sim` (which sees it).
fn forbidden_references(text: &str) -> Vec<String> {
    references(text, &["control", "sim"])
}

/// Lines of `text` that name the engine crates, or refer to the plant, the judge, the loop
/// or the world as a module path.
fn engine_references(text: &str) -> Vec<String> {
    let mut out = references(text, &["plant", "certify", "sim", "world"]);
    for (i, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        if ["parry", "rapier"].iter().any(|w| code.contains(w)) {
            out.push(format!("line {}: {}", i + 1, line.trim()));
        }
    }
    out
}

/// Lines of `text` where one of `words` is used as a module path (`word::`, `word;`, ...).
fn references(text: &str, words: &[&str]) -> Vec<String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        for &word in words {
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
        .expect("the source folder exists")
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
    scan(
        files,
        &dir,
        forbidden_references,
        "the judge names the controller",
    );
}

#[test]
fn control_never_names_the_engine_or_the_truth() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/control");
    scan(
        rust_files(&dir),
        &dir,
        engine_references,
        "the controller names the engine",
    );
}

fn scan(files: Vec<PathBuf>, dir: &Path, find: fn(&str) -> Vec<String>, what: &str) {
    assert!(
        files.len() >= 2,
        "expected the judge's sources under {}",
        dir.display()
    );
    let mut bad = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("readable");
        for r in find(&text) {
            bad.push(format!("{}: {r}", f.display()));
        }
    }
    assert!(bad.is_empty(), "{what}:\n{}", bad.join("\n"));
}

/// The engine scanner catches what it exists to catch, and not the words in prose.
#[test]
fn scanner_catches_engine_imports() {
    for src in [
        "use parry2d_f64::query;",
        "let b = rapier2d_f64::prelude::Ball::new(1.0);",
        "use crate::plant::Plant;",
        "use crate::world::shape::ShapeSpec;",
        "use crate::{certify, control};",
        "use crate::sim::shapes;",
    ] {
        assert!(!engine_references(src).is_empty(), "missed: {src}");
    }
    for ok in [
        "//! They never call parry, which stays the judge's.",
        "let planted = 1; // not the plant",
        "fn world_frame() {}",
    ] {
        assert!(engine_references(ok).is_empty(), "false alarm: {ok}");
    }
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
