//! The three cluster recipes (`deploy/parallel.sh`, `deploy/slurm.sbatch`,
//! `deploy/k8s-job.yaml`) run one campaign as shards whose merge is the campaign one run
//! gives: the same `campaign.json` but for its wall-clock `run` block, the same lines.
//! GNU parallel runs for real (`.ci/run` installs it); Slurm and Kubernetes are run as their
//! scheduler would run them, one task per index with its environment, from the shard
//! arithmetic the files themselves state.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

const WORLD: &str = "worlds/gusts.toml";
const RUNS: &str = "13";
const SEED: &str = "5";

use crate::support::cli::{root, tmp};

/// `PATH` with the built `vcz` first, as on a cluster node.
fn path_with_vcz() -> String {
    let bin = Path::new(env!("CARGO_BIN_EXE_vcz"))
        .parent()
        .expect("bin dir");
    format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    )
}

fn command(program: &str, out: &Path) -> Command {
    let mut c = Command::new(program);
    c.current_dir(root())
        .env("PATH", path_with_vcz())
        .env("WORLD", WORLD)
        .env("RUNS", RUNS)
        .env("SEED", SEED)
        .env("OUT", out);
    c
}

/// A campaign folder's result: `campaign.json` without `run`, and its sorted lines.
fn result(dir: &Path) -> (Value, Vec<String>) {
    let text = std::fs::read_to_string(dir.join("campaign.json")).expect("campaign.json");
    let mut v: Value = serde_json::from_str(&text).expect("json");
    v.as_object_mut().expect("object").remove("run");
    let mut lines: Vec<String> = std::fs::read_to_string(dir.join("episodes.jsonl"))
        .expect("episodes.jsonl")
        .lines()
        .map(String::from)
        .collect();
    lines.sort();
    (v, lines)
}

/// The campaign as one run (in a folder of its own per caller: tests run in parallel).
fn one_run(tag: &str) -> (Value, Vec<String>) {
    let dir = tmp(&format!("one-{tag}"));
    let o = command("vcz", &dir)
        .args([
            "stress", WORLD, "--runs", RUNS, "--seed", SEED, "--quiet", "--out",
        ])
        .arg(dir.join("one"))
        .output()
        .expect("vcz runs");
    assert!(matches!(o.status.code(), Some(0 | 1)), "{o:?}");
    let r = result(&dir.join("one"));
    let _ = std::fs::remove_dir_all(dir);
    r
}

fn merge(out: &Path, shards: u64) {
    let mut c = command("vcz", out);
    c.arg("merge");
    for k in 0..shards {
        c.arg(out.join(format!("shard-{k}")));
    }
    let o = c
        .arg("--out")
        .arg(out.join("merged"))
        .output()
        .expect("vcz merge");
    assert!(matches!(o.status.code(), Some(0 | 1)), "{o:?}");
}

fn assert_same(out: &Path, recipe: &str) {
    let (one, lines) = one_run(recipe);
    let (merged, merged_lines) = result(&out.join("merged"));
    assert_eq!(
        merged, one,
        "{recipe}: merged campaign.json differs from one run"
    );
    assert_eq!(
        merged_lines, lines,
        "{recipe}: merged episodes differ from one run"
    );
    assert_eq!(lines.len(), RUNS.parse::<usize>().expect("runs"));
}

/// The recipes' tests: GNU parallel's only where it is installed (`crate::needs`).
pub fn trials() -> Vec<libtest_mimic::Trial> {
    vec![
        crate::needs(
            "cluster::gnu_parallel_shards_merge_to_one_run",
            gnu_parallel,
            "GNU parallel is not installed (apt-get install parallel)",
            |()| gnu_parallel_shards_merge_to_one_run(),
        ),
        crate::plain(
            "cluster::a_slurm_job_array_merges_to_one_run",
            a_slurm_job_array_merges_to_one_run,
        ),
        crate::plain(
            "cluster::a_kubernetes_indexed_job_merges_to_one_run",
            a_kubernetes_indexed_job_merges_to_one_run,
        ),
        crate::plain(
            "cluster::a_missing_shard_is_refused_by_the_merge",
            a_missing_shard_is_refused_by_the_merge,
        ),
    ]
}

/// `Some` where `parallel --version` runs and says it is GNU parallel.
fn gnu_parallel() -> Option<()> {
    let o = Command::new("parallel").arg("--version").output().ok()?;
    (o.status.success() && String::from_utf8_lossy(&o.stdout).contains("GNU parallel"))
        .then_some(())
}

fn gnu_parallel_shards_merge_to_one_run() {
    let out = tmp("parallel");
    let o = command("sh", &out)
        .arg("deploy/parallel.sh")
        .env("N", "3")
        .output()
        .expect("sh runs");
    assert!(matches!(o.status.code(), Some(0 | 1)), "{o:?}");
    for k in 0..3 {
        assert!(
            out.join(format!("shard-{k}/campaign.json")).is_file(),
            "shard {k}"
        );
    }
    assert_same(&out, "parallel");
    let _ = std::fs::remove_dir_all(out);
}

/// `N` of `#SBATCH --array=0-(N-1)`.
fn slurm_tasks(script: &str) -> u64 {
    let line = script
        .lines()
        .find_map(|l| l.strip_prefix("#SBATCH --array="))
        .expect("an --array line");
    let (lo, hi) = line.split_once('-').expect("a range lo-hi");
    assert_eq!(lo, "0", "the shards are numbered from 0");
    hi.trim().parse::<u64>().expect("hi") + 1
}

fn a_slurm_job_array_merges_to_one_run() {
    let script = std::fs::read_to_string(root().join("deploy/slurm.sbatch")).expect("script");
    let n = slurm_tasks(&script);
    assert!(script.contains("--shard \"$K/$N\"") && script.contains("SLURM_ARRAY_TASK_ID"));
    let out = tmp("slurm");
    for k in 0..n {
        let o = command("bash", &out)
            .arg("deploy/slurm.sbatch")
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", n.to_string())
            .output()
            .expect("bash runs");
        assert!(matches!(o.status.code(), Some(0 | 1)), "task {k}: {o:?}");
    }
    merge(&out, n);
    assert_same(&out, "slurm");
    let _ = std::fs::remove_dir_all(out);
}

/// `completions`, the `SHARDS` value and the container's shell command.
fn k8s_job(yaml: &str) -> (u64, u64, String) {
    let field = |key: &str| {
        yaml.lines()
            .find_map(|l| l.trim().strip_prefix(key))
            .unwrap_or_else(|| panic!("no `{key}`"))
            .trim()
            .to_string()
    };
    let completions = field("completions:").parse().expect("completions");
    let lines: Vec<&str> = yaml.lines().map(str::trim).collect();
    let at = lines
        .iter()
        .position(|l| *l == "- name: SHARDS")
        .expect("SHARDS");
    let shards = lines[at + 1]
        .strip_prefix("value:")
        .expect("value")
        .trim()
        .trim_matches('"')
        .parse()
        .expect("SHARDS");
    let args = lines.iter().position(|l| *l == "args:").expect("args");
    let cmd = lines[args + 1]
        .strip_prefix("- ")
        .expect("an args item")
        .to_string();
    assert!(yaml.contains("completionMode: Indexed"));
    (completions, shards, cmd)
}

fn a_kubernetes_indexed_job_merges_to_one_run() {
    let yaml = std::fs::read_to_string(root().join("deploy/k8s-job.yaml")).expect("yaml");
    let (completions, shards, cmd) = k8s_job(&yaml);
    assert_eq!(completions, shards, "every index is one shard of SHARDS");
    assert!(
        cmd.contains("--shard \"$JOB_COMPLETION_INDEX/$SHARDS\""),
        "{cmd}"
    );
    let out = tmp("k8s");
    for k in 0..completions {
        let o = command("sh", &out)
            .args(["-c", &cmd])
            .env("JOB_COMPLETION_INDEX", k.to_string())
            .env("SHARDS", shards.to_string())
            .output()
            .expect("sh runs");
        assert!(o.status.success(), "index {k}: {o:?}");
    }
    merge(&out, completions);
    assert_same(&out, "kubernetes");
    let _ = std::fs::remove_dir_all(out);
}

fn a_missing_shard_is_refused_by_the_merge() {
    // The recipes lean on this: a shard that never ran cannot pass for a whole campaign.
    let out = tmp("missing");
    for k in [0, 2] {
        let o = command("vcz", &out)
            .args(["stress", WORLD, "--runs", RUNS, "--seed", SEED, "--quiet"])
            .args(["--shard", &format!("{k}/3"), "--out"])
            .arg(out.join(format!("shard-{k}")))
            .output()
            .expect("vcz");
        assert!(matches!(o.status.code(), Some(0 | 1)));
    }
    let o = command("vcz", &out)
        .arg("merge")
        .arg(out.join("shard-0"))
        .arg(out.join("shard-2"))
        .arg("--out")
        .arg(out.join("merged"))
        .output()
        .expect("vcz merge");
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    // Shards 0 and 2 of 3 hold episodes 0, 3, .., 12 and 2, 5, 8, 11: 5 + 4 of 13. The
    // refusal says so, and what to do.
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("the folders hold 9 of the campaign's 13 episodes (a shard is missing")
            && err.contains("add the missing shards, or pass --partial"),
        "{err}"
    );
    assert!(
        !out.join("merged/episodes.jsonl").exists(),
        "a merge was written"
    );
    let _ = std::fs::remove_dir_all(out);
}
