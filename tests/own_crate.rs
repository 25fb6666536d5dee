//! A user's own controller needs `vcz` alone: the linear algebra of the `Controller` trait's
//! `Observation` and `Action` is re-exported as `vcz::na`, and the `own_controller` example
//! (with its sampler) names no crate but `vcz` and `std`.
//!
//! Two checks in the default suite (a source scan, and the re-export's types compiled against
//! the trait's), and one under `#[ignore]`: a fresh Cargo project that depends on `vcz` by
//! path alone, with the example as its `main`, built with `cargo build --offline` in this
//! build's target folder (`cargo test --release --test own_crate -- --ignored`).

use std::path::Path;
use std::process::Command;

use crate::support::cli;

/// The example's sources: the program and the controller it includes.
const SOURCES: [&str; 2] = ["examples/own_controller.rs", "examples/support/sampler.rs"];

/// The crates this package depends on (normal and dev), as Rust names them.
fn dependencies() -> Vec<String> {
    let manifest: toml::Table = std::fs::read_to_string(cli::root().join("Cargo.toml"))
        .expect("Cargo.toml")
        .parse()
        .expect("a manifest");
    ["dependencies", "dev-dependencies"]
        .iter()
        .filter_map(|t| manifest.get(*t)?.as_table())
        .flat_map(|t| t.keys().map(|k| k.replace('-', "_")))
        .collect()
}

/// The paths `name::` that `text` uses as a crate (not as `vcz::name::` or `x.name::`).
fn uses_crate(text: &str, name: &str) -> bool {
    let needle = format!("{name}::");
    text.match_indices(&needle).any(|(i, _)| {
        let before = text[..i].chars().next_back();
        !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':' || c == '.')
    })
}

#[test]
fn the_example_names_no_crate_but_vcz_and_std() {
    let deps = dependencies();
    assert!(deps.iter().any(|d| d == "nalgebra"), "{deps:?}");
    for file in SOURCES {
        let text = std::fs::read_to_string(cli::root().join(file)).expect("source");
        for d in &deps {
            assert!(
                !uses_crate(&text, d),
                "{file} names the crate `{d}`: use vcz's re-export"
            );
        }
        assert!(text.contains("vcz::"), "{file}");
    }
    // The scan sees a crate named outright, and not a path through vcz.
    assert!(uses_crate("use nalgebra::Vector2;", "nalgebra"));
    assert!(!uses_crate("use vcz::na::Vector2;", "na"));
}

/// The trait's types are the re-export's: this compiles only if they are one crate.
#[test]
fn the_reexport_is_the_trait_s_linear_algebra() {
    fn position(o: &vcz::control::Observation) -> vcz::na::Vector2<f64> {
        o.position
    }
    fn input(a: &vcz::control::Action) -> vcz::na::Vector2<f64> {
        a.input
    }
    let _ = (position, input);
    let v = vcz::na::Vector2::new(3.0, 4.0);
    assert_eq!(v.norm(), 5.0);
}

/// A crate of its own: `[dependencies] vcz = { path = ... }` only, the example as `main.rs`
/// and its sampler beside it, built offline in this build's target folder.
#[test]
#[ignore = "builds vcz as another crate's dependency: minutes"]
fn the_example_builds_in_a_crate_that_depends_on_vcz_alone() {
    let dir = cli::tmp("own-crate");
    let src = dir.join("src");
    std::fs::create_dir_all(src.join("support")).expect("src");
    let root = cli::root();
    // The test's own profile (its binary's folder), with vcz's definition of it when it is
    // the custom `mutants`, so the dependencies already built are reused.
    let profile = Path::new(env!("CARGO_BIN_EXE_vcz"))
        .parent()
        .and_then(|d| d.file_name())
        .and_then(|d| d.to_str())
        .map_or("release".to_string(), |d| {
            if d == "debug" {
                "dev".into()
            } else {
                d.to_string()
            }
        });
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).expect("manifest");
    let profiles = manifest
        .find("[profile.mutants]")
        .map_or("", |i| &manifest[i..]);
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"mine\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n\
             [dependencies]\nvcz = {{ path = {:?} }}\n\n[workspace]\n\n{profiles}",
            root.display().to_string()
        ),
    )
    .expect("manifest");
    for (from, to) in [(SOURCES[0], "main.rs"), (SOURCES[1], "support/sampler.rs")] {
        std::fs::copy(root.join(from), src.join(to)).expect("copied");
    }
    // The lock file of vcz itself, so the offline build picks the versions already built.
    std::fs::copy(root.join("Cargo.lock"), dir.join("Cargo.lock")).expect("lock");
    let target = std::env::var("CARGO_TARGET_DIR")
        .map_or_else(|_| root.join("target"), std::path::PathBuf::from);
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["build", "--offline", "--quiet", "--profile", &profile])
        .env("CARGO_TARGET_DIR", &target)
        .current_dir(&dir)
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "the own crate does not build:\n{}",
        cli::stderr(&out)
    );
    let folder = if profile == "dev" {
        "debug"
    } else {
        profile.as_str()
    };
    assert!(Path::new(&target).join(folder).join("mine").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// An example's errors reach the terminal in words: no `fn main` returns a `Result` (whose
/// `Err` Rust prints with `Debug`), and no `main` unwraps one (an `expect` panics with the
/// error's `Debug`); `episode` and `own_controller` did both.
#[test]
fn no_example_prints_an_error_in_debug_form() {
    let mut bad = Vec::new();
    for entry in std::fs::read_dir(cli::root().join("examples")).expect("examples") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|x| x != "rs") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("source");
        let body = text.split("#[cfg(test)]").next().unwrap_or("");
        if body.contains("fn main() -> Result") {
            bad.push(format!("{}: main returns a Result", path.display()));
        }
        // `main` itself (up to its closing brace at the line's start).
        let main = body.find("fn main").map_or("", |i| {
            &body[i..body[i..].find("\n}\n").map_or(body.len(), |j| i + j)]
        });
        if main.contains(".expect(") || main.contains(".unwrap()") {
            bad.push(format!("{}: main unwraps an error", path.display()));
        }
    }
    assert!(bad.is_empty(), "{bad:?}");
    assert!("fn main() -> Result<(), E>".contains("fn main() -> Result"));
}
