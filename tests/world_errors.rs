//! Bad world files give a clear error naming the file, line and column, never a panic.
//!
//! Each file in `tests/fixtures/errors/` is `tests/fixtures/worlds/valid.toml` with one defect.
//! The expected position is found in the fixture's own text (the offending value or key), so
//! the fixtures can be edited without touching the numbers here.
//!
//! Tagged tables (`[plant]` by `kind`, shapes and motions by `type`) are covered both inline
//! and as multi-line tables: serde's derived internally tagged enums read a buffered copy
//! without positions, which once put such errors at the table's header.

use std::path::{Path, PathBuf};
use std::process::Command;
use vcz::world::{World, WorldError, assumptions};

use crate::support::cli::tmp_path;

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(rel)
}

fn load(path: PathBuf) -> Result<World, WorldError> {
    World::load(path)
}

/// 1-based line and column of byte offset `i` in `text`.
fn line_col(text: &str, i: usize) -> (usize, usize) {
    let before = &text[..i];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(i, |nl| i - nl - 1) + 1;
    (line, col)
}

struct Case {
    file: &'static str,
    /// The offending text; must occur exactly once in the fixture.
    needle: &'static str,
    /// Skip this many bytes into the needle (to point at a value after its key).
    skip: usize,
    /// Fragments the message must contain (it must say what is wrong).
    says: &'static [&'static str],
}

const CASES: &[Case] = &[
    Case {
        file: "malformed_toml.toml",
        needle: "= 5.0",
        skip: 0,
        says: &["extra `=`"],
    },
    Case {
        file: "duplicate_key.toml",
        needle: "horizon = 6.0",
        skip: 0,
        says: &["duplicate key"],
    },
    Case {
        file: "unknown_key_top.toml",
        needle: "horizn",
        skip: 0,
        says: &["unknown field `horizn`", "horizon"],
    },
    Case {
        file: "unknown_key_controller.toml",
        needle: "alpha_rech",
        skip: 0,
        says: &["unknown field `alpha_rech`", "alpha_reach"],
    },
    Case {
        file: "unknown_key_shape.toml",
        needle: "radiuss",
        skip: 0,
        says: &["unknown field `radiuss`", "radius"],
    },
    Case {
        file: "wrong_type.toml",
        needle: "\"five\"",
        skip: 0,
        says: &["invalid type", "string", "five"],
    },
    Case {
        file: "wrong_type_array.toml",
        needle: "center = 4.0",
        skip: "center = ".len(),
        says: &["invalid type"],
    },
    Case {
        file: "negative_radius_shape.toml",
        needle: "-0.5",
        skip: 0,
        says: &["above zero", "-0.5"],
    },
    Case {
        file: "negative_radius_target.toml",
        needle: "-1.0",
        skip: 0,
        says: &["above zero", "-1"],
    },
    Case {
        file: "nan_zone_radius.toml",
        needle: "nan",
        skip: 0,
        says: &["finite", "NaN"],
    },
    Case {
        // toml reports an error in an element of a fixed-size array at the array itself.
        file: "nan_position.toml",
        needle: "[2.0, nan]",
        skip: 0,
        says: &["finite", "NaN"],
    },
    Case {
        file: "negative_radius_shape_table.toml",
        needle: "-0.5",
        skip: 0,
        says: &["above zero", "-0.5"],
    },
    Case {
        file: "unknown_key_motion_table.toml",
        needle: "speed",
        skip: 0,
        says: &["unknown field `speed`", "position"],
    },
    Case {
        file: "expression_syntax.toml",
        needle: "\"0.5*sin(x1*x2\"",
        skip: 0,
        says: &[
            "0.5*sin(x1*x2",
            "does not parse",
            "the `(` at column 8 is never closed",
        ],
    },
    Case {
        file: "expression_unknown_x3.toml",
        needle: "\"0.5*sin(x1*x3)\"",
        skip: 0,
        says: &["unknown variable `x3`", "t, x1, x2"],
    },
    Case {
        file: "expression_unknown_y.toml",
        needle: "\"0.5*cos(y)\"",
        skip: 0,
        says: &["unknown variable `y`", "t, x1, x2"],
    },
    Case {
        file: "unknown_key_plant.toml",
        needle: "mass",
        skip: 0,
        says: &["unknown field `mass`", "x0"],
    },
];

/// Loads a case's fixture and returns (text, reported line, column, message), checking what
/// every case shares: a `Parse` error naming the file, whose `Display` is `file:line:col: msg`.
fn parse_error(case: &Case) -> (String, usize, usize, String, usize) {
    let path = fixture(&format!("errors/{}", case.file));
    let text = std::fs::read_to_string(&path).expect("fixture");
    assert_eq!(
        text.matches(case.needle).count(),
        1,
        "{}: the needle {:?} must occur exactly once",
        case.file,
        case.needle
    );
    let at = text.find(case.needle).expect("needle") + case.skip;
    let err = load(path.clone()).expect_err(case.file);
    let shown = err.to_string();
    let WorldError::Parse {
        path: p,
        line,
        column,
        message,
    } = err
    else {
        panic!("{}: expected a parse error, got {shown}", case.file);
    };
    assert_eq!(p, path, "{}: the error names the file", case.file);
    assert_eq!(
        shown,
        format!("{}:{line}:{column}: {message}", path.display()),
        "{}: Display is file:line:col: message",
        case.file
    );
    for s in case.says {
        assert!(
            message.contains(s),
            "{}: message {message:?} lacks {s:?}",
            case.file
        );
    }
    (text, line, column, message, at)
}

/// The reported position must be the needle's (plus `skip`), exactly.
fn check_position(case: &Case, text: &str, line: usize, column: usize, at: usize) {
    let want = line_col(text, at);
    assert_eq!(
        (line, column),
        want,
        "{}:{line}:{column}: expected {}:{}",
        case.file,
        want.0,
        want.1
    );
}

#[test]
fn the_valid_fixture_loads_and_passes_the_checks() {
    // Every error fixture is this file with one defect, so the errors are the defects'.
    let world = load(fixture("worlds/valid.toml")).expect("valid fixture");
    assert_eq!(world.name, "fixture");
    let violations = assumptions::check(&world);
    assert!(violations.is_empty(), "{violations:?}");
}

#[test]
fn each_defect_is_reported_at_its_position() {
    for case in CASES {
        let (text, line, column, _, at) = parse_error(case);
        check_position(case, &text, line, column, at);
    }
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let path = fixture("errors/no_such_world.toml");
    let err = load(path.clone()).expect_err("missing file");
    assert!(matches!(err, WorldError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("no_such_world.toml"), "{err}");
}

#[test]
fn parse_positions_survive_in_memory_text() {
    // World::parse on text (no file): the given path is the one reported.
    let text = std::fs::read_to_string(fixture("errors/nan_zone_radius.toml")).expect("fixture");
    let at = line_col(&text, text.find("nan").expect("nan"));
    let err = World::parse(&text, Path::new("in-memory.toml")).unwrap_err();
    let s = err.to_string();
    assert!(
        s.starts_with(&format!("in-memory.toml:{}:{}: ", at.0, at.1)),
        "{s}"
    );
}

/// The environment variable that makes the probe below parse on a default-sized thread.
const PROBE: &str = "VCZ_STACK_PROBE";

/// `World::parse` once needed more than 2 MiB of stack on error paths (an inline 20 KB
/// `FlatEx` per expression), which aborted test threads and would abort rayon workers.
#[test]
fn parse_fits_in_a_default_thread_stack() {
    if std::env::var_os(PROBE).is_some() {
        // Child: parse every error fixture on a thread with the default 2 MiB stack.
        let t = std::thread::Builder::new().stack_size(2 << 20);
        t.spawn(|| {
            for case in CASES {
                let _ = World::load(fixture(&format!("errors/{}", case.file)));
            }
            World::load(fixture("worlds/valid.toml")).expect("valid");
            World::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/paper.toml"))
                .expect("paper");
        })
        .expect("spawn")
        .join()
        .expect("no panic");
        return;
    }
    // Parent: a stack overflow aborts the process, so run the child as a subprocess, this
    // very test selected by its full name (the module path without the crate's name).
    let module = module_path!().split_once("::").map_or("", |(_, m)| m);
    let name = format!("{module}::parse_fits_in_a_default_thread_stack");
    let out = Command::new(std::env::current_exe().expect("test exe"))
        .args(["--exact", &name, "--nocapture"])
        .env(PROBE, "1")
        .output()
        .expect("run child");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "parsing bad worlds on a 2 MiB thread failed ({}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    // A name that selects no test would pass as "0 passed": the child must have run this one.
    assert!(
        stdout.contains("test result: ok. 1 passed"),
        "the child ran no test named {name}:\n{stdout}"
    );
}

// ---- Through the binary -------------------------------------------------------------------

fn vcz(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vcz"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run vcz")
}

fn assert_no_panic(out: &std::process::Output, what: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.code().is_some(),
        "{what}: killed by a signal ({})",
        out.status
    );
    assert!(!stderr.contains("panicked"), "{what}: panicked: {stderr}");
    assert!(!stderr.contains("overflow"), "{what}: {stderr}");
}

#[test]
fn vcz_run_reports_file_line_col_and_exits_nonzero() {
    for case in CASES {
        let path = fixture(&format!("errors/{}", case.file));
        let out_dir = tmp_path("world-errors");
        let out = vcz(&[
            "run".as_ref(),
            path.as_os_str(),
            "--out".as_ref(),
            out_dir.as_os_str(),
        ]);
        assert_no_panic(&out, case.file);
        assert!(
            !out.status.success(),
            "{}: exit status {}",
            case.file,
            out.status
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        // The same position the library reports, in the `file:line:col:` form editors jump to.
        let (_, line, column, message, _) = parse_error(case);
        let want = format!("{}:{line}:{column}: ", path.display());
        assert!(
            stderr.contains(&want),
            "{}: stderr lacks {want:?}: {stderr}",
            case.file
        );
        assert!(stderr.contains(&message), "{}: {stderr}", case.file);
        assert!(
            !out_dir.join("summary.json").exists(),
            "{}: wrote results",
            case.file
        );
    }
}

#[test]
fn vcz_check_reports_parse_errors_and_exits_nonzero() {
    let path = fixture("errors/unknown_key_top.toml");
    let out = vcz(&["check".as_ref(), path.as_os_str()]);
    assert_no_panic(&out, "check");
    assert!(!out.status.success());
    let all =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(all.contains(&format!("{}:", path.display())), "{all}");
    assert!(all.contains("unknown field `horizn`"), "{all}");
}

#[test]
fn vcz_check_accepts_the_valid_fixture() {
    let out = vcz(&["check".as_ref(), fixture("worlds/valid.toml").as_os_str()]);
    assert_no_panic(&out, "check valid");
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `vcz check` on a world that parses but violates an assumption: non-zero, and the
/// violation said in words.
fn check_refuses(file: &str, says: &[&str]) {
    let path = fixture(file);
    let out = vcz(&["check".as_ref(), path.as_os_str()]);
    assert_no_panic(&out, file);
    assert!(!out.status.success(), "{file}: check accepted it");
    let stdout =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    for s in says {
        assert!(stdout.contains(s), "{file}: output lacks {s:?}:\n{stdout}");
    }
    // `vcz run` refuses it too unless told `--unchecked`, naming the same rule.
    let out_dir = tmp_path("check-refuses");
    let run = vcz(&[
        "run".as_ref(),
        path.as_os_str(),
        "--out".as_ref(),
        out_dir.as_os_str(),
    ]);
    assert_no_panic(&run, file);
    assert!(!run.status.success(), "{file}: run accepted it");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains(says[0]),
        "{file}: run stderr lacks {:?}: {stderr}",
        says[0]
    );
}

#[test]
fn vcz_check_refuses_alpha_reach_below_the_floor() {
    // The fixture's floor: 2 |r_r'| / r_rf = 2 (10 - 0.5) / 5 / 0.5 = 7.6 > alpha_reach = 3.
    let world = load(fixture("worlds/alpha_reach_too_low.toml")).expect("parses");
    let v = assumptions::check(&world);
    assert_eq!(v.len(), 1, "{v:?}");
    assert!(v[0].message.contains("7.6"), "{}", v[0]);
    check_refuses(
        "worlds/alpha_reach_too_low.toml",
        &[
            "alpha_reach >= 2 |r_r'| / r_rf",
            "alpha_reach = 3",
            "below",
            "slack",
        ],
    );
}

#[test]
fn vcz_check_refuses_an_obstacle_covering_the_start() {
    let world = load(fixture("worlds/obstacle_on_start.toml")).expect("parses");
    let v = assumptions::check(&world);
    assert!(
        v.iter().any(|x| x.rule.contains("initial zone")),
        "no initial-zone violation in {v:?}"
    );
    check_refuses(
        "worlds/obstacle_on_start.toml",
        &["initial zone clear", "overlaps obstacle rock"],
    );
}

/// Two bodies of one label are refused where the world is read (issue #25), for `check` and
/// `run` alike, with the position of each; once only a fleet's `[stress]` refused them.
#[test]
fn two_bodies_of_one_label_are_refused_with_both_positions() {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/swap4.toml"))
            .expect("swap4");
    let text = text.replacen("name = \"se\"", "name = \"sw\"", 1);
    let dir = tmp_path("labels");
    std::fs::create_dir_all(&dir).expect("scratch");
    let path = dir.join("twins.toml");
    std::fs::write(&path, &text).expect("written");
    let first = line_col(&text, text.find("name = \"sw\"").unwrap());
    let second = line_col(&text, text.rfind("name = \"sw\"").unwrap());
    assert_ne!(first, second);
    let p = path.display().to_string();
    let want = [
        format!("{p}:{}:{}:", second.0, second.1),
        format!("at {p}:{}:{}", first.0, first.1),
        "body 1 has the label `sw` of body 0".to_string(),
    ];
    for (args, code) in [(vec!["check"], 1), (vec!["run", "--out"], 2)] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_vcz"));
        cmd.args(&args);
        if args.len() > 1 {
            cmd.arg(dir.join("out"));
        }
        let o = cmd.arg(&path).output().expect("vcz runs");
        let said = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(o.status.code(), Some(code), "{args:?}: {said}");
        for w in &want {
            assert!(said.contains(w.as_str()), "{args:?}: no `{w}` in {said}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
