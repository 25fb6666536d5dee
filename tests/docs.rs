//! Docs that cannot drift: the README's command table against clap's `--help` of every
//! subcommand, its world-file key reference against the schema serde enforces, and the
//! world files' citations against the repository's files.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::support::cli::root;

fn readme() -> String {
    std::fs::read_to_string(root().join("README.md")).expect("README.md")
}

/// The lines of the README section whose heading is `heading`, up to the next `## `.
fn section(text: &str, heading: &str) -> String {
    let start = text
        .find(&format!("\n{heading}\n"))
        .unwrap_or_else(|| panic!("README has no `{heading}` section"));
    let rest = &text[start + heading.len() + 2..];
    let end = rest.find("\n## ").unwrap_or(rest.len());
    rest[..end].to_string()
}

fn help(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_vcz"))
        .args(args)
        .arg("--help")
        .output()
        .expect("vcz runs");
    assert!(out.status.success());
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Every `--long` flag in `text`.
fn flags(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (i, _) in text.match_indices("--") {
        let name: String = text[i + 2..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
            .collect();
        if name.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) {
            out.insert(name);
        }
    }
    out
}

/// The subcommands `vcz --help` lists (without `help`), a group's as `group sub`
/// (`suite run`).
fn subcommands() -> Vec<String> {
    let mut out = Vec::new();
    for cmd in subcommands_of(&[]) {
        let nested = help(&[cmd.as_str()]);
        if nested.contains("Commands:") {
            out.extend(
                subcommands_of(&[cmd.as_str()])
                    .into_iter()
                    .map(|sub| format!("{cmd} {sub}")),
            );
        } else {
            out.push(cmd);
        }
    }
    out
}

/// The subcommands `vcz ARGS --help` lists (without `help`).
fn subcommands_of(args: &[&str]) -> Vec<String> {
    let text = help(args);
    let list =
        &text[text.find("Commands:").expect("commands")..text.find("Options:").expect("options")];
    list.lines()
        .skip(1)
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(String::from)
        .collect()
}

/// The options `vcz CMD --help` lists (without `--help` and `--version`).
fn options(cmd: &str) -> BTreeSet<String> {
    let words: Vec<&str> = cmd.split(' ').collect();
    let text = help(&words);
    let opts = &text[text.find("Options:").expect("options")..];
    // A flag is defined at the start of its line; the descriptions may name others.
    let defined: String = opts
        .lines()
        .map(|l| l.trim_start())
        .filter(|l| l.starts_with('-'))
        .map(|l| l.split("  ").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join(" ");
    let mut f = flags(&defined);
    f.remove("help");
    f.remove("version");
    f
}

#[test]
fn the_readme_command_table_lists_every_subcommand_and_exactly_its_options() {
    let commands = section(&readme(), "## Commands");
    let rows: Vec<&str> = commands
        .lines()
        .filter(|l| l.starts_with("| `vcz "))
        .collect();
    let subs = subcommands();
    assert!(subs.len() >= 9, "{subs:?}");
    for cmd in &subs {
        let row = rows
            .iter()
            .find(|r| r.contains(&format!("`vcz {cmd} ")))
            .unwrap_or_else(|| panic!("the README's command table has no row for `vcz {cmd}`"));
        // The command's own cell: the first cell, or the part naming it when a row holds two.
        let cell = row.split(" | ").next().unwrap_or("");
        let own = cell
            .split("`, `")
            .find(|c| c.contains(&format!("vcz {cmd} ")))
            .unwrap_or(cell);
        let documented = flags(own);
        let actual = options(cmd);
        let missing: Vec<_> = actual.difference(&documented).collect();
        let stale: Vec<_> = documented.difference(&actual).collect();
        assert!(
            missing.is_empty() && stale.is_empty(),
            "README row for `vcz {cmd}`: missing {missing:?}, not in --help {stale:?}"
        );
    }
}

#[test]
fn the_flag_reader_sees_a_missing_flag() {
    // The test above can fail: a row without one of the options is caught.
    let actual = options("stress");
    let documented = flags("`vcz stress WORLD --runs N --seed S`");
    assert!(actual.difference(&documented).any(|f| f == "shard"));
}

// ---- world-file keys ----

/// Every table of `v`, with its dotted path (array indices dropped), e.g. `obstacles.motion`.
fn tables(v: &toml::Value, path: &str, out: &mut Vec<(String, Vec<PathStep>)>, at: Vec<PathStep>) {
    match v {
        toml::Value::Table(t) => {
            out.push((path.to_string(), at.clone()));
            for (k, x) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                let mut next = at.clone();
                next.push(PathStep::Key(k.clone()));
                tables(x, &p, out, next);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let mut next = at.clone();
                next.push(PathStep::Index(i));
                tables(x, path, out, next);
            }
        }
        _ => {}
    }
}

#[derive(Clone, Debug)]
enum PathStep {
    Key(String),
    Index(usize),
}

fn walk<'a>(v: &'a mut toml::Value, at: &[PathStep]) -> &'a mut toml::Value {
    at.iter().fold(v, |v, s| match s {
        PathStep::Key(k) => &mut v[k.as_str()],
        PathStep::Index(i) => &mut v[*i],
    })
}

/// What decides which keys a table accepts: its keys, and the words that pick a variant
/// (`type`, `kind`, ...); numbers do not.
fn shape(base: &toml::Value, at: &[PathStep]) -> String {
    let v = at.iter().try_fold(base, |v, s| match s {
        PathStep::Key(k) => v.get(k.as_str()),
        PathStep::Index(i) => v.get(*i),
    });
    let Some(t) = v.and_then(|v| v.as_table()) else {
        return String::new();
    };
    t.iter()
        .map(|(k, x)| match x {
            toml::Value::String(w) => format!("{k}={w}"),
            x => format!("{k}:{}", x.type_str()),
        })
        .collect::<Vec<_>>()
        .join(",")
}

/// The keys serde accepts in the table at `at`: an unknown key is refused with the list of
/// the expected ones, which is the schema's own word.
fn accepted(base: &toml::Value, at: &[PathStep]) -> Option<BTreeSet<String>> {
    let mut v = base.clone();
    let t = walk(&mut v, at).as_table_mut()?;
    t.insert("zz_probe".into(), toml::Value::Integer(1));
    let text = toml::to_string(&v).expect("toml");
    // A multi-body file is its own schema; its bodies' tables are the single-body ones.
    let e = vcz::world::bodies::Fleet::parse(&text, Path::new("probe.toml"))
        .map(|_| ())
        .expect_err("an unknown key is refused")
        .to_string();
    let list = &e[e.find("expected")?..];
    Some(
        list.split('`')
            .skip(1)
            .step_by(2)
            .map(String::from)
            .collect(),
    )
}

fn world_files() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for dir in ["worlds", "tests/fixtures/stress"] {
        for e in std::fs::read_dir(root().join(dir)).expect("dir") {
            let p = e.expect("entry").path();
            if p.extension().is_some_and(|x| x == "toml") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Table path -> the keys the schema accepts there (the union over variants and files).
fn schema() -> BTreeMap<String, BTreeSet<String>> {
    let mut keys: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in world_files() {
        let text = std::fs::read_to_string(&file).expect("world");
        let mut base: toml::Value = toml::from_str(&text).expect("toml");
        // No repository world states its imperfections; a replayed episode's world does.
        // A multi-body world has no `[imperfections]`.
        if let Some(t) = base.as_table_mut()
            && !t.contains_key("imperfections")
            && !t.contains_key("bodies")
        {
            let imp = "position_noise = 0.0\nvelocity_noise = 0.0\ncontrol_delay = 0\n";
            t.insert("imperfections".into(), toml::from_str(imp).expect("toml"));
        }
        let mut all = Vec::new();
        tables(&base, "", &mut all, Vec::new());
        // A fleet's bodies repeat the same tables (256 in `swap256`): probe each shape once.
        let mut probed = BTreeSet::new();
        for (path, at) in all {
            if !probed.insert(format!("{path} {}", shape(&base, &at))) {
                continue;
            }
            if let Some(k) = accepted(&base, &at) {
                keys.entry(path).or_default().extend(k);
            }
        }
    }
    keys
}

/// The documented label of a table path.
fn labels(path: &str) -> Vec<String> {
    // A `[[bodies]]` table's `plant`, `target` and `controller` are documented by the
    // single-body rows (`[bodies.plant.actuator]` by `[plant.actuator]`).
    if let Some(rest) = path.strip_prefix("bodies.") {
        return labels(rest);
    }
    match path {
        "" => vec!["(top level)".into()],
        p if p == "shape" || p.ends_with(".shape") => vec!["shape".into()],
        p => vec![format!("[{p}]"), format!("[[{p}]]")],
    }
}

/// The reference rows: first cell (the table) -> the backticked words of the second.
fn reference() -> Vec<(String, BTreeSet<String>)> {
    let text = readme();
    let start = text
        .find("### World-file key reference")
        .expect("README has a world-file key reference");
    let rest = &text[start..];
    let end = rest[4..].find("\n#").map_or(rest.len(), |e| e + 4);
    rest[..end]
        .lines()
        .filter(|l| l.starts_with("| `"))
        .filter_map(|l| {
            let mut cells = l.split(" | ");
            let table = cells
                .next()?
                .trim_start_matches("| ")
                .trim_matches('`')
                .to_string();
            let keys = cells
                .next()?
                .split('`')
                .skip(1)
                .step_by(2)
                .map(String::from)
                .collect();
            Some((table, keys))
        })
        .collect()
}

#[test]
fn every_key_the_schema_accepts_is_in_the_readme_reference() {
    let schema = schema();
    // Every table the repository's worlds use, and [imperfections] (added to the probes).
    for t in [
        "",
        "plant",
        "controller.cascade.angular",
        "stress",
        "imperfections",
        "obstacles.motion",
    ] {
        assert!(
            schema.contains_key(t),
            "the probe never reached [{t}]: {:?}",
            schema.keys()
        );
    }
    let rows = reference();
    let mut missing = Vec::new();
    for (path, keys) in &schema {
        let names = labels(path);
        let Some((_, documented)) = rows.iter().find(|(t, _)| names.contains(t)) else {
            missing.push(format!("no row for {}", names[0]));
            continue;
        };
        for k in keys.iter().filter(|k| !documented.contains(*k)) {
            missing.push(format!("`{k}` in {}", names[0]));
        }
    }
    // The tags that pick a variant are keys too (serde does not list them as fields).
    for (table, tag) in [
        ("[plant]", "kind"),
        ("shape", "type"),
        ("[obstacles.motion]", "type"),
    ] {
        if !rows.iter().any(|(t, k)| t == table && k.contains(tag)) {
            missing.push(format!("`{tag}` in {table}"));
        }
    }
    assert!(
        missing.is_empty(),
        "README's world-file key reference misses: {missing:?}"
    );
}

#[test]
fn the_probe_reads_the_schemas_own_key_list() {
    // A key the schema accepts but a made-up doc row leaves out is caught.
    let schema = schema();
    let target = &schema["target"];
    assert!(target.contains("center") && target.contains("radius") && target.contains("reach"));
    assert!(!target.contains("zz_probe"));
}

// ---- citations ----

/// The repository paths `text` cites: words with a `/` or ending in `.md` whose last part has
/// a file extension (`notes/theory.md`, `src/control/confine.rs`), or a bare `DESIGN`.
fn citations(text: &str) -> Vec<String> {
    let exts = [
        "md", "rs", "toml", "tex", "txt", "json", "csv", "xsd", "yaml", "sbatch",
    ];
    text.split(|c: char| c.is_whitespace() || "()[]{}\"',;`".contains(c))
        .map(|w| w.trim_end_matches(['.', ':']))
        .filter(|w| {
            let ext = w.rsplit_once('.').map(|(_, e)| e);
            *w == "DESIGN"
                || ((w.contains('/') || w.ends_with(".md"))
                    && ext.is_some_and(|e| exts.contains(&e)))
        })
        .map(String::from)
        .collect()
}

#[test]
fn world_files_cite_only_files_in_the_repository() {
    let mut files = world_files();
    for dir in ["tests/fixtures/worlds", "tests/fixtures/assumptions"] {
        if let Ok(entries) = std::fs::read_dir(root().join(dir)) {
            files.extend(entries.filter_map(|e| e.ok().map(|e| e.path())));
        }
    }
    let mut bad = Vec::new();
    for f in files
        .iter()
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
    {
        let text = std::fs::read_to_string(f).expect("world");
        for c in citations(&text) {
            if c == "DESIGN" || !root().join(&c).exists() {
                bad.push(format!("{} cites {c}", f.display()));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "citations of files not in the repository: {bad:?}"
    );
}

#[test]
fn the_citation_reader_finds_a_cited_path() {
    let old = "Gains from notes/theory.md §4 (k = 5). Stresses the cascade (DESIGN §2.3), see worlds/paper.toml.";
    assert_eq!(
        citations(old),
        ["notes/theory.md", "DESIGN", "worlds/paper.toml"]
    );
    assert!(!root().join("notes/theory.md").exists());
}
