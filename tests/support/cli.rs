//! The one harness of the binary-level tests: scratch folders under `CARGO_TARGET_TMPDIR`, running
//! `vcz` (from the crate root or a folder), reading its code, output and JSON results.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A scratch path for one test, under `CARGO_TARGET_TMPDIR`, named after the calling test file
/// (one binary holds many, whose `name`s may repeat), the process and `name`; anything left
/// there by an earlier run is removed, and nothing is created (a command that refuses an
/// existing folder can write it).
#[track_caller]
pub fn tmp_path(name: &str) -> PathBuf {
    let file = Path::new(std::panic::Location::caller().file());
    let stem = file
        .file_stem()
        .map_or_else(|| "test".into(), |s| s.to_string_lossy());
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("{stem}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A fresh, empty scratch folder for one test (see [`tmp_path`]).
#[track_caller]
pub fn tmp(name: &str) -> PathBuf {
    let d = tmp_path(name);
    std::fs::create_dir_all(&d).expect("scratch");
    d
}

pub fn vcz_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vcz"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("vcz runs")
}

pub fn vcz(args: &[&str]) -> Output {
    vcz_in(root(), args)
}

/// Runs `vcz` from the crate root, asserting it exited 0; returns its stdout.
pub fn vcz_ok(args: &[&str]) -> String {
    let out = vcz(args);
    assert!(
        out.status.success(),
        "vcz {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        stderr(&out)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Runs `vcz` from the crate root, asserting it finished its job: 0 (the claim holds) or 1 (it
/// does not, e.g. a campaign with a failure).
pub fn vcz_done(args: &[&str]) -> Output {
    let out = vcz(args);
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "vcz {args:?} failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        stderr(&out)
    );
    out
}

pub fn code(o: &Output) -> i32 {
    o.status.code().expect("exited")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

pub fn json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).expect("readable")).expect("json")
}

/// A campaign's `episodes.jsonl` (or `evaluations.jsonl`) lines, sorted by episode index.
pub fn episode_lines(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("readable");
    let mut v: Vec<String> = text.lines().map(str::to_string).collect();
    v.sort_by_key(|l| serde_json::from_str::<Value>(l).expect("whole line")["episode"].as_u64());
    v
}

/// Every world file under `worlds/`, sorted.
pub fn worlds() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("worlds"))
        .expect("worlds/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// XXH3-64 as 16 hex digits (what a manifest lists), from the crate, not the library's wrapper.
pub fn xxh3(bytes: &[u8]) -> String {
    format!("{:016x}", xxhash_rust::xxh3::xxh3_64(bytes))
}

/// FNV-1a 64 as 16 hex digits, written out here so that tests owe nothing to the library's.
pub fn fnv(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The text of `worlds/misaligned.toml` with its actuator rotated by `deg` degrees (equal
/// gains): at 80 degrees and 240 Hz the world's own gains overshoot the velocity funnel.
pub fn rotated_misaligned(deg: f64) -> String {
    let text = std::fs::read_to_string(root().join("worlds/misaligned.toml")).expect("world");
    let start = text.find("actuator = {").expect("actuator line");
    let end = start + text[start..].find('\n').expect("line end");
    let a = deg.to_radians();
    let gain = format!(
        "actuator = {{ gain = [[{}, {}], [{}, {}]] }}",
        a.cos(),
        -a.sin(),
        a.sin(),
        a.cos()
    );
    format!("{}{gain}{}", &text[..start], &text[end..])
}
