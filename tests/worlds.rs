//! Every world under `worlds/` is run and certified, each as its own test named after its
//! file: adding a world file adds a collision-certified test, with no Rust code.
//!
//! A world passes when both facts hold (`vcz::check_certified`): the judge certifies it (no
//! contact, every step proven, target reached at `t_f`), and the method's guarantee is intact
//! (no saturation, slack, QP fallback, lost confinement or broken assumption).

use libtest_mimic::{Arguments, Failed, Trial};
use std::path::PathBuf;

fn main() {
    let args = Arguments::from_args();
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("worlds");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    let mut trials: Vec<Trial> = files
        .into_iter()
        .map(|path| {
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            Trial::test(format!("world::{name}"), move || certify(&path))
        })
        .collect();
    // A world folder that silently lost its files must not pass as "no tests, all green".
    trials.push(Trial::test("world::folder_is_not_empty", move || {
        let n = std::fs::read_dir(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("worlds"))
            .map(|rd| rd.count())
            .unwrap_or(0);
        if n >= 10 {
            Ok(())
        } else {
            Err(format!("only {n} world files").into())
        }
    }));
    libtest_mimic::run(&args, trials).exit();
}

fn certify(path: &std::path::Path) -> Result<(), Failed> {
    let summary = vcz::certify_world(path).map_err(|e| Failed::from(e.to_string()))?;
    vcz::check_certified(&summary).map_err(Failed::from)
}
