//! The README's blocks of command output against the commands that make them.
//!
//! Each such block is marked by the command that prints it, in an HTML comment on the line
//! before it (invisible on GitHub): `<!-- output: vcz certify worlds/*.toml -->`, then a
//! fenced block (or a Markdown table). Flags before the colon say how to compare:
//! - `excerpt`: the block's lines appear in the output in order, each inside one line (the
//!   README quotes part of the output); otherwise the whole stdout must equal the block;
//! - `timed`: the last column of each table row is a wall-clock time, replaced by `#` on both
//!   sides (the only thing that varies between runs: worlds, seeds and runs are fixed, and the
//!   commands run in a scratch folder where `worlds` and `tests` are links to the crate's, so
//!   the paths printed are the README's);
//! - `slow`: too long for the default suite (a campaign, a tuning, a calibration, an example
//!   built in release); checked by `cargo test --release --test integration readme_outputs:: -- --ignored`.
//!
//! Several commands joined by ` && ` print one block, their outputs in order. A command is
//! `vcz ARGS` (this build's binary, globs expanded as a shell would, sorted) or `cargo run
//! --release --example NAME [-- ARGS]`. Every ```` ```text ```` block must carry a marker, so
//! a new block of output cannot go unchecked.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::support::cli;

/// One marked block.
#[derive(Debug)]
struct Block {
    line: usize,
    command: String,
    excerpt: bool,
    timed: bool,
    slow: bool,
    text: String,
}

fn readme() -> String {
    std::fs::read_to_string(cli::root().join("README.md")).expect("README.md")
}

/// Every marked block of `text`; panics on a marker with no block after it.
fn blocks(text: &str) -> Vec<Block> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let Some(rest) = l.trim().strip_prefix("<!-- output") else {
            continue;
        };
        let rest = rest
            .strip_suffix("-->")
            .expect("a marker on one line")
            .trim();
        let (flags, command) = rest.split_once(':').expect("`<!-- output FLAGS: CMD -->`");
        let flags: Vec<&str> = flags.split_whitespace().collect();
        let next = lines.get(i + 1).copied().unwrap_or_default();
        let body: Vec<&str> = if next.starts_with("```") {
            lines[i + 2..]
                .iter()
                .take_while(|l| !l.starts_with("```"))
                .copied()
                .collect()
        } else if next.starts_with('|') {
            lines[i + 1..]
                .iter()
                .take_while(|l| l.starts_with('|'))
                .copied()
                .collect()
        } else {
            panic!(
                "README line {}: the marker is not followed by a block",
                i + 1
            )
        };
        out.push(Block {
            line: i + 1,
            command: command.trim().to_string(),
            excerpt: flags.contains(&"excerpt"),
            timed: flags.contains(&"timed"),
            slow: flags.contains(&"slow"),
            text: body.join("\n"),
        });
    }
    out
}

/// A scratch folder where `worlds`, `tests` and `suite` are the crate's, so commands print the
/// README's paths and write their `out/` there.
fn scratch(name: &str) -> PathBuf {
    let dir = cli::tmp(name);
    for name in ["worlds", "tests", "suite"] {
        std::os::unix::fs::symlink(cli::root().join(name), dir.join(name)).expect("link");
    }
    std::fs::create_dir_all(dir.join("out")).expect("out");
    dir
}

/// `arg` expanded as a shell glob (at most one `*` a component, in any component; sorted),
/// or itself when it has none.
fn expand(dir: &Path, arg: &str) -> Vec<String> {
    if !arg.contains('*') {
        return vec![arg.to_string()];
    }
    let mut found = vec![String::new()];
    for part in arg.split('/') {
        let mut next = Vec::new();
        for base in &found {
            let join = |n: &str| {
                if base.is_empty() {
                    n.to_string()
                } else {
                    format!("{base}/{n}")
                }
            };
            let Some((pre, post)) = part.split_once('*') else {
                // A literal component names what exists, as a shell's match does.
                if dir.join(join(part)).exists() {
                    next.push(join(part));
                }
                continue;
            };
            let Ok(entries) = std::fs::read_dir(dir.join(base)) else {
                continue;
            };
            let mut names: Vec<String> = entries
                .filter_map(|e| e.ok()?.file_name().into_string().ok())
                .filter(|n| {
                    n.starts_with(pre) && n.ends_with(post) && n.len() >= pre.len() + post.len()
                })
                .collect();
            names.sort();
            next.extend(names.iter().map(|n| join(n)));
        }
        found = next;
    }
    found
}

/// The stdout of one command.
fn run(dir: &Path, command: &str) -> String {
    let words: Vec<&str> = command.split_whitespace().collect();
    let out = match words.as_slice() {
        ["vcz", args @ ..] => {
            let args: Vec<String> = args.iter().flat_map(|a| expand(dir, a)).collect();
            Command::new(env!("CARGO_BIN_EXE_vcz"))
                .args(&args)
                .current_dir(dir)
                .output()
        }
        ["cargo", "run", "--release", "--example", name, rest @ ..] => {
            // The example built as this test was (`--release`, or another profile: floating
            // point is the same at every opt-level), so no second build of the crate is made.
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let profile = Path::new(env!("CARGO_BIN_EXE_vcz"))
                .parent()
                .and_then(|d| d.file_name())
                .and_then(|d| d.to_str())
                .map_or("release", |d| if d == "debug" { "dev" } else { d });
            Command::new(cargo)
                .args([
                    "run",
                    "--quiet",
                    "--offline",
                    "--profile",
                    profile,
                    "--example",
                    name,
                ])
                .args(rest)
                .current_dir(cli::root())
                .output()
        }
        _ => panic!("`{command}`: not a command this test runs"),
    }
    .expect("the command runs");
    assert!(
        matches!(out.status.code(), Some(0..=2)),
        "`{command}` crashed: {}",
        cli::stderr(&out)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The text as compared: lines without trailing spaces, and under `timed` a table row's last
/// column as `#`.
fn normalise(text: &str, timed: bool) -> Vec<String> {
    text.lines()
        .map(|l| {
            let l = l.trim_end();
            let row = l.split_whitespace().count() >= 3;
            match l.rsplit_once(' ') {
                // The padding before a right-aligned time grows and shrinks with it.
                Some((head, last)) if timed && row && last.parse::<f64>().is_ok() => {
                    format!("{} #", head.trim_end())
                }
                _ => l.to_string(),
            }
        })
        .collect()
}

/// Where the block and the output part, in words; `None` when they agree.
fn differ(block: &Block, output: &str) -> Option<String> {
    let want = normalise(&block.text, block.timed);
    let got = normalise(output, block.timed);
    if block.excerpt {
        let mut at = 0;
        for w in &want {
            match got[at..].iter().position(|g| g.contains(w.trim())) {
                Some(k) => at += k + 1,
                None => return Some(format!("no output line (in order) holds `{w}`")),
            }
        }
        return None;
    }
    if want == got {
        return None;
    }
    let first = want
        .iter()
        .zip(&got)
        .position(|(a, b)| a != b)
        .unwrap_or(want.len().min(got.len()));
    Some(format!(
        "first difference at block line {}: README `{}`, output `{}` ({} lines against {})",
        first + 1,
        want.get(first).map_or("", String::as_str),
        got.get(first).map_or("", String::as_str),
        want.len(),
        got.len()
    ))
}

fn check(slow: bool) {
    // One folder a test: the two may run at once.
    let dir = scratch(if slow { "readme-slow" } else { "readme" });
    let mut stale = Vec::new();
    let marked: Vec<Block> = blocks(&readme())
        .into_iter()
        .filter(|b| b.slow == slow)
        .collect();
    assert!(!marked.is_empty());
    for b in &marked {
        let output: String = b.command.split(" && ").map(|c| run(&dir, c)).collect();
        if let Some(why) = differ(b, &output) {
            stale.push(format!(
                "README line {} (`{}`): {why}\n--- the command printed ---\n{output}",
                b.line, b.command
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        stale.is_empty(),
        "stale README output:\n{}",
        stale.join("\n")
    );
}

#[test]
fn the_readme_output_blocks_match_their_commands() {
    check(false);
}

#[test]
#[ignore = "campaigns, a tuning, a calibration and release examples: minutes"]
fn the_slow_readme_output_blocks_match_their_commands() {
    check(true);
}

/// Every ```text block is marked with its command, and the blocks the issue named are among
/// them.
#[test]
fn every_output_block_is_marked() {
    let text = readme();
    let lines: Vec<&str> = text.lines().collect();
    for (i, l) in lines.iter().enumerate() {
        if *l == "```text" {
            let before = if i > 0 { lines[i - 1] } else { "" };
            assert!(
                before.trim_start().starts_with("<!-- output"),
                "README line {}: a ```text block without an output marker",
                i + 1
            );
        }
    }
    let commands: Vec<String> = blocks(&text).into_iter().map(|b| b.command).collect();
    for needed in [
        "vcz certify worlds/*.toml",
        "vcz run worlds/paper.toml",
        "vcz calibrate",
    ] {
        assert!(
            commands.iter().any(|c| c.starts_with(needed)),
            "no block of `{needed}`: {commands:?}"
        );
    }
}

/// The comparison can fail: a row left out of a table, a number changed, a line of an
/// excerpt out of order, and a time column that differs only under `timed`.
#[test]
fn a_stale_block_is_caught() {
    let output = "world a\nrow one 1.0\nrow two 2.0\n20 of 20 certified\n";
    let block = |text: &str, excerpt: bool, timed: bool| Block {
        line: 1,
        command: String::new(),
        excerpt,
        timed,
        slow: false,
        text: text.into(),
    };
    assert_eq!(
        differ(&block(output.trim_end(), false, false), output),
        None
    );
    let missing = block("world a\nrow one 1.0\n20 of 20 certified", false, false);
    assert!(differ(&missing, output).is_some());
    let changed = block(
        "world a\nrow one 1.0\nrow two 2.5\n20 of 20 certified",
        false,
        false,
    );
    assert!(differ(&changed, output).is_some());
    let timed = block(
        "world a\nrow one   19.0\nrow two 7.0\n20 of 20 certified",
        false,
        true,
    );
    assert_eq!(differ(&timed, output), None);
    assert!(differ(&block("world a\nrow one 9.0", false, false), output).is_some());
    assert_eq!(
        differ(&block("row one\n20 of 20", true, false), output),
        None
    );
    assert!(differ(&block("20 of 20\nrow one", true, false), output).is_some());
    // Globs expand as a shell's would, in a folder component too.
    let both = expand(cli::root(), "tests/fixtures/*/two_doors.toml");
    assert_eq!(both, ["tests/fixtures/worlds/two_doors.toml"]);
    assert!(expand(cli::root(), "worlds/*.toml").contains(&"worlds/two_doors.toml".to_string()));
    // A marker's block is found and its flags read.
    let readme = "x\n<!-- output excerpt slow: vcz run w.toml -->\n```text\na\nb\n```\n";
    let b = blocks(readme);
    assert_eq!(b.len(), 1);
    assert!(b[0].excerpt && b[0].slow && !b[0].timed);
    assert_eq!(
        (b[0].command.as_str(), b[0].text.as_str()),
        ("vcz run w.toml", "a\nb")
    );
}
