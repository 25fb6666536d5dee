//! Tests that need a tool from outside Rust (GNU parallel, chromium), as one `harness = false`
//! binary (libtest-mimic): a test decides when it runs whether its tool is there. Without it
//! the test is reported `ignored` with the reason, never `ok`; under `CI` (where `.ci/run`
//! installs every tool) its absence is a failure. Plain libtest has no run-time ignore, and an
//! early `return` would pass vacuously.

use libtest_mimic::{Arguments, Completion, Failed, Trial};

mod cluster;
mod replay_browser;
mod support;

/// A test that needs a tool: `find` looks for it, `missing` says what is missing and how to
/// install it, `test` runs with what `find` found.
fn needs<T: 'static>(
    name: &str,
    find: fn() -> Option<T>,
    missing: &'static str,
    test: fn(T),
) -> Trial {
    Trial::ignorable_test(name, move || match find() {
        Some(tool) => {
            test(tool);
            Ok(Completion::Completed)
        }
        None if std::env::var_os("CI").is_some() => Err(Failed::from(format!(
            "{missing}, and CI is set: .ci/run installs it"
        ))),
        None => Ok(Completion::ignored_with(missing)),
    })
}

/// A test that needs nothing outside the crate.
fn plain(name: &str, test: fn()) -> Trial {
    Trial::test(name, move || {
        test();
        Ok(())
    })
}

fn main() {
    let args = Arguments::from_args();
    let mut trials = cluster::trials();
    trials.extend(replay_browser::trials());
    libtest_mimic::run(&args, trials).exit();
}
