//! The world fuzz harness (issue #11): every world in `worlds/` and every fixture under
//! `tests/fixtures/` is mutated (numbers to extremes, deleted lines, duplicated tables, swapped
//! types, expressions grown up to and past their length limit), and each mutant goes through
//! `World::parse`, `assumptions::check`, the pre-flight warnings and a bounded `sim::run`, or,
//! for a multi-body world (issue #25), `Fleet::parse`, its checks and a bounded fleet run,
//! in-process. No mutant may panic, take more than a few seconds, or hold more than a bounded
//! amount of heap. Deterministic: ChaCha from fixed seeds.

mod support;
use support::fuzz;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use vcz::sim::{LimitError, Limits, RunOptions, SimError};
use vcz::world::bodies::Fleet;
use vcz::world::{World, assumptions};

#[global_allocator]
static ALLOC: fuzz::alloc::Counting = fuzz::alloc::Counting;

/// The most steps a mutant's run may take (a longer horizon is cut to this many steps).
const STEPS: u64 = 200;
/// The longest one mutant may take (parse, check and run).
const PATIENCE: Duration = Duration::from_secs(3);
/// The most heap one mutant may hold at once, above what was live before it.
const HEAP: usize = 256 << 20;

use support::cli::root;

fn tomls(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            tomls(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml") {
            out.push(p);
        }
    }
}

/// Every world and fixture, as (name relative to the crate, text), in a fixed order.
fn corpus() -> Vec<(String, String)> {
    let mut paths = Vec::new();
    tomls(&root().join("worlds"), &mut paths);
    tomls(&root().join("tests/fixtures"), &mut paths);
    paths.sort();
    assert!(paths.len() >= 40, "the corpus is every world and fixture");
    paths
        .iter()
        .map(|p| {
            let name = p.strip_prefix(root()).unwrap_or(p).display().to_string();
            (name, std::fs::read_to_string(p).expect("a corpus file"))
        })
        .collect()
}

/// What one mutant did, when it did not go wrong.
#[derive(Debug, Default, Clone, Copy)]
struct Outcome {
    parsed: bool,
    ran: bool,
}

fn options() -> RunOptions {
    RunOptions {
        record_trace: true,
        // A long expression past this much work is refused (that path is fuzzed too); one
        // within it runs its bounded steps in well under the patience.
        limits: Limits {
            max_steps: STEPS,
            max_work: 100_000_000,
            ..Limits::default()
        },
        ..RunOptions::default()
    }
}

/// A fleet's parse, checks, and a run bounded to [`STEPS`] steps (the horizon cut).
fn exercise_fleet(text: &str) -> Outcome {
    let Ok(mut fleet) = Fleet::parse(text, Path::new("fuzz.toml")) else {
        return Outcome::default();
    };
    let _ = vcz::app::violations(&fleet);
    let options = options();
    let mut r = vcz::app::run(&fleet, &options, None);
    if let Err(vcz::app::AppError::Sim {
        source: SimError::Limit(LimitError::Steps { .. }),
        ..
    }) = r
    {
        let horizon = fleet.dt() * (STEPS as f64 / 2.0);
        for w in &mut fleet.bodies {
            w.horizon.0 = horizon;
        }
        r = vcz::app::run(&fleet, &options, None);
    }
    Outcome {
        parsed: true,
        ran: r.is_ok(),
    }
}

/// Whether `text` is a `[[bodies]]` file (for the counts; the loader decides on its own).
fn is_multi_body(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("bodies"))
}

/// Parse, check, and a run bounded to [`STEPS`] steps (the horizon cut when it is longer).
fn exercise(text: &str) -> Outcome {
    if is_multi_body(text) {
        return exercise_fleet(text);
    }
    let Ok(mut world) = World::parse(text, Path::new("fuzz.toml")) else {
        return Outcome::default();
    };
    let _ = assumptions::check(&world);
    let _ = vcz::world::preflight::warnings(&world);
    let options = options();
    let mut r = vz_run(&world, &options);
    if let Err(SimError::Limit(LimitError::Steps { .. })) = r {
        let dt = world.dt();
        world.horizon.0 = dt * (STEPS as f64 / 2.0);
        r = vz_run(&world, &options);
    }
    Outcome {
        parsed: true,
        ran: r.is_ok(),
    }
}

fn vz_run(world: &World, options: &RunOptions) -> Result<(), SimError> {
    vcz::sim::run(world, options).map(|_| ())
}

fn message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".into())
}

/// One mutant, guarded: `Err` says what went wrong (a panic, too slow, too much heap).
fn guarded(name: &str, text: &str) -> Result<Outcome, String> {
    let base = fuzz::alloc::start(name);
    let t0 = Instant::now();
    let r = catch_unwind(AssertUnwindSafe(|| exercise(text)));
    let (took, heap) = (t0.elapsed(), fuzz::alloc::peak_since(base));
    match r {
        Err(p) => Err(format!("{name}: panicked: {}", message(p.as_ref()))),
        Ok(_) if took > PATIENCE => Err(format!("{name}: took {took:?}")),
        Ok(_) if heap > HEAP => Err(format!("{name}: held {} MiB", heap >> 20)),
        Ok(o) => Ok(o),
    }
}

/// Runs `count` mutants from `seed`; fails listing every mutant that went wrong, with its text.
fn campaign(seed: u64, count: usize, within: Duration) {
    std::panic::set_hook(Box::new(|_| {}));
    let corpus = corpus();
    let t0 = Instant::now();
    let mutants = fuzz::mutants(&corpus, seed, count);
    assert_eq!(mutants.len(), count);
    let (mut parsed, mut ran, mut bad) = (0, 0, Vec::new());
    let (mut fleets, mut fleets_ran, mut long) = (0, 0, 0);
    for m in &mutants {
        let fleet = is_multi_body(&m.text);
        long += usize::from(m.text.len() > 100_000);
        match guarded(&m.name, &m.text) {
            Ok(o) => {
                parsed += usize::from(o.parsed);
                ran += usize::from(o.ran);
                fleets += usize::from(fleet && o.parsed);
                fleets_ran += usize::from(fleet && o.ran);
            }
            // A long expression's text is cut: its start shows which it was.
            Err(e) => bad.push(format!("{e}\n----\n{:.2000}----", m.text)),
        }
    }
    eprintln!("{fleets} fleets parsed, {fleets_ran} ran; {long} mutants over 100 kB");
    let _ = std::panic::take_hook();
    let took = t0.elapsed();
    eprintln!(
        "{count} mutants: {parsed} parsed, {ran} ran, {} failed, {took:?}",
        bad.len()
    );
    assert!(
        bad.is_empty(),
        "{} mutants failed:\n{}",
        bad.len(),
        bad.join("\n")
    );
    // A harness whose mutants all fail to parse, or never run, tests nothing.
    assert!(
        parsed * 20 >= count && ran * 40 >= count,
        "{parsed} parsed, {ran} ran"
    );
    // Fleets and long expressions are exercised too, not only generated.
    assert!(
        fleets * 200 >= count && fleets_ran * 400 >= count && long * 500 >= count,
        "{fleets} fleets parsed, {fleets_ran} ran, {long} long"
    );
    assert!(took < within, "{count} mutants took {took:?}");
}

#[test]
fn five_thousand_mutants_neither_panic_nor_hang_nor_hoard() {
    campaign(11, 5_000, Duration::from_secs(60));
}

#[test]
#[ignore = "ten times the default suite's fuzzing"]
fn fifty_thousand_mutants_neither_panic_nor_hang_nor_hoard() {
    campaign(0x5eed_0011, 50_000, Duration::from_secs(1800));
}

/// The guard itself can fail: a panic, and a hoard of heap, are both reported.
#[test]
fn the_guard_reports_a_panic() {
    std::panic::set_hook(Box::new(|_| {}));
    let r = catch_unwind(|| panic!("boom")).map_err(|p| message(p.as_ref()));
    let _ = std::panic::take_hook();
    assert_eq!(r, Err("boom".to_string()));
    let base = fuzz::alloc::start("hoard");
    let v = vec![1u8; HEAP + 1];
    assert!(fuzz::alloc::peak_since(base) > HEAP && v[HEAP] == 1);
}
