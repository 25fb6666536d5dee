//! The two walls (DESIGN §3), as source scans:
//! - nothing under `src/certify/` may name the controller's module (or the loop that joins
//!   both sides). If this fails, a certificate could be trusting the controller's own geometry;
//! - nothing under `src/control/` may name the engine (rapier, parry, glam), the plant, the
//!   judge, the loop or the world (whose true shapes it must not see). If this fails, the
//!   controller could be reading what the paper says it cannot know.

use std::path::{Path, PathBuf};

/// What the judge must not name: the controller's module, and `sim` (which sees it).
const JUDGE_FORBIDS: &[&str] = &["control", "sim"];

/// What the controller must not name: the engine crates, the plant, the judge, the loop, and
/// the world (its true shapes live there; the controller gets an `Observation`).
const CONTROL_FORBIDS: &[&str] = &[
    "rapier2d_f64",
    "parry2d_f64",
    "rapier",
    "parry",
    "glam",
    "plant",
    "certify",
    "sim",
    "world",
];

/// Lines of `text` that use one of `words` as a module path (`word::`, `word;`, `{.., word}`).
fn forbidden_references(text: &str, words: &[&str]) -> Vec<String> {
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
        .unwrap_or_else(|e| panic!("{} unreadable: {e}", dir.display()))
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

/// Every line under `src/<folder>` that names one of `words`.
fn scan(folder: &str, words: &[&str]) -> Vec<String> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("src")
        .join(folder);
    let files = rust_files(&dir);
    assert!(files.len() >= 2, "expected sources under {}", dir.display());
    let mut bad = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("readable");
        for r in forbidden_references(&text, words) {
            bad.push(format!("{}: {r}", f.display()));
        }
    }
    bad
}

#[test]
fn certify_never_names_the_controller() {
    let bad = scan("certify", JUDGE_FORBIDS);
    assert!(
        bad.is_empty(),
        "the judge names the controller:\n{}",
        bad.join("\n")
    );
}

#[test]
fn control_never_names_the_engine_plant_judge_or_world() {
    let bad = scan("control", CONTROL_FORBIDS);
    assert!(
        bad.is_empty(),
        "the controller names what it must not see:\n{}",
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
        assert!(
            !forbidden_references(src, JUDGE_FORBIDS).is_empty(),
            "missed: {src}"
        );
    }
    for ok in [
        "//! It never reads the controller.",
        "/// the controller's bounding balls are not used",
        "let controlled = 1;",
        "fn simulate() {}",
    ] {
        assert!(
            forbidden_references(ok, JUDGE_FORBIDS).is_empty(),
            "false alarm: {ok}"
        );
    }
}

/// The controller's scanner catches the engine, the plant, the judge and the world.
#[test]
fn scanner_catches_engine_imports() {
    for src in [
        "use rapier2d_f64::prelude::*;",
        "use parry2d_f64::shape::Ball;",
        "let p = glam::DVec2::ZERO;",
        "use crate::plant::Plant;",
        "use crate::{certify, control};",
        "use crate::world::shape::ShapeSpec;",
        "    let s = super::super::world::World::load(p);",
        "use crate::sim::run;",
    ] {
        assert!(
            !forbidden_references(src, CONTROL_FORBIDS).is_empty(),
            "missed: {src}"
        );
    }
    for ok in [
        "//! never reads the engine (rapier, parry) or the world's true shapes",
        "let planted = 1;",
        "let worldly = Vector2::zeros();",
        "fn similar() {}",
    ] {
        assert!(
            forbidden_references(ok, CONTROL_FORBIDS).is_empty(),
            "false alarm: {ok}"
        );
    }
}

/// What only the command line may do: print, exit, or catch Ctrl-C.
const CLI_ONLY: &[&str] = &[
    "println!",
    "print!(",
    "eprint!(",
    "eprintln!",
    "dbg!(",
    "process::exit",
    "ctrlc::",
];

/// Lines of `text` (comments aside) that print, exit or install a signal handler.
fn cli_only_uses(text: &str) -> Vec<String> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| {
            let code = l.split("//").next().unwrap_or("");
            CLI_ONLY.iter().any(|w| code.contains(w))
        })
        .map(|(i, l)| format!("line {}: {}", i + 1, l.trim()))
        .collect()
}

/// The library never prints nor exits (it returns values and errors): everything under
/// `src/` but the binary's `main.rs` and `cli/`.
#[test]
fn the_library_neither_prints_nor_exits() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let files: Vec<PathBuf> = rust_files(&src)
        .into_iter()
        .filter(|f| {
            let rel = f.strip_prefix(&src).expect("under src");
            rel != Path::new("main.rs") && !rel.starts_with("cli")
        })
        .collect();
    assert!(files.len() > 20, "expected the library's sources");
    let mut bad = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("readable");
        for r in cli_only_uses(&text) {
            bad.push(format!("{}: {r}", f.display()));
        }
    }
    assert!(
        bad.is_empty(),
        "the library prints or exits:\n{}",
        bad.join("\n")
    );
}

/// The scanner catches each form, and not `writeln!` into a string or a comment.
#[test]
fn scanner_catches_printing() {
    for src in [
        "    println!(\"{x}\");",
        "eprintln!(\"error\");",
        "print!(\"{}\", t);",
        "std::process::exit(2);",
        "let _ = ctrlc::set_handler(|| {});",
    ] {
        assert!(!cli_only_uses(src).is_empty(), "missed: {src}");
    }
    for ok in [
        "let _ = writeln!(report, \"x\");",
        "/// the binary does println!",
        "let printed = 1;",
    ] {
        assert!(cli_only_uses(ok).is_empty(), "false alarm: {ok}");
    }
}
