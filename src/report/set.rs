//! Result folders written and read as one set: every file of a run is stamped with one run id
//! and listed in `manifest.json` (name, byte length, XXH3-64 hash), and the folder is built
//! under a temporary name beside its target and renamed into place. A reader sees an older
//! whole set, the new whole set, or (for an instant, while a set is replaced) none; never one
//! run's world beside another run's trace.

mod writer;

pub use writer::{SetWriter, Stream};

use super::ReportError;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The manifest's file name.
pub const MANIFEST: &str = "manifest.json";

/// FNV-1a, 64 bits: stable across platforms and versions (unlike `DefaultHasher`).
#[derive(Clone, Copy, Debug)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// Feeds `bytes`.
    pub fn write(&mut self, bytes: &[u8]) -> &mut Fnv {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
        self
    }

    /// Feeds a length-prefixed part, so that `("ab", "c")` and `("a", "bc")` differ.
    pub fn part(&mut self, bytes: &[u8]) -> &mut Fnv {
        self.write(&(bytes.len() as u64).to_le_bytes()).write(bytes)
    }

    /// The hash as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// The FNV-1a 64 hash of `bytes`, as 16 hex digits (the suite's and campaigns' world hashes,
/// and the run id: small inputs, and formats other files pin).
pub fn hash_hex(bytes: &[u8]) -> String {
    Fnv::default().write(bytes).hex()
}

/// XXH3-64 (seed 0) of a set's files: a specified, platform-independent hash that reads
/// gigabytes a second, where FNV-1a's byte-at-a-time loop was a tenth of a 1,024-body run.
#[derive(Clone)]
pub struct FileHash(xxhash_rust::xxh3::Xxh3);

impl Default for FileHash {
    fn default() -> FileHash {
        FileHash(xxhash_rust::xxh3::Xxh3::new())
    }
}

impl FileHash {
    /// Feeds `bytes`.
    pub fn write(&mut self, bytes: &[u8]) {
        self.0.update(bytes);
    }

    /// The hash as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0.digest())
    }
}

/// The XXH3-64 hash of a file's `bytes`, as 16 hex digits: what a manifest lists.
pub fn file_hash_hex(bytes: &[u8]) -> String {
    format!("{:016x}", xxhash_rust::xxh3::xxh3_64(bytes))
}

/// One file of a set.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct Entry {
    /// File name inside the folder.
    pub name: String,
    /// Length in bytes.
    pub bytes: u64,
    /// XXH3-64 of the bytes, hex.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub xxh3_64: String,
    /// FNV-1a 64 of the bytes, hex: what manifests listed before XXH3, still verified when read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fnv1a64: Option<String>,
}

impl Entry {
    /// The hash this entry lists: XXH3-64, or FNV-1a 64 in an older manifest.
    fn listed(&self) -> &str {
        match &self.fnv1a64 {
            Some(fnv) if self.xxh3_64.is_empty() => fnv,
            _ => &self.xxh3_64,
        }
    }

    /// The hash of `bytes` by the algorithm this entry lists.
    fn found(&self, bytes: &[u8]) -> String {
        match &self.fnv1a64 {
            Some(_) if self.xxh3_64.is_empty() => hash_hex(bytes),
            _ => file_hash_hex(bytes),
        }
    }
}

/// `manifest.json`: the run id and every file of the set.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct Manifest {
    /// The run id every file of the set carries.
    pub run_id: String,
    /// The files, in write order.
    pub files: Vec<Entry>,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn bad(path: &Path, message: impl Into<String>) -> ReportError {
    ReportError::Read {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// The folder's parent (`.` when none is given) and its own name.
pub(crate) fn split(dir: &Path) -> Result<(PathBuf, String), ReportError> {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| !n.is_empty())
        .ok_or_else(|| {
            bad(
                dir,
                "a result folder must be named (not `.`, `..` or a root)",
            )
        })?;
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name))
}

/// Whether the process that owns a temporary name (its last `-` field) may still be writing.
fn owner_alive(name: &str) -> bool {
    let Some(pid) = name.rsplit('-').next().and_then(|p| p.parse::<u32>().ok()) else {
        return false;
    };
    if pid == std::process::id() {
        return true;
    }
    if cfg!(target_os = "linux") {
        Path::new(&format!("/proc/{pid}")).exists()
    } else {
        // Without a process table to ask, assume the writer may be alive: never remove.
        true
    }
}

/// Removes `*.tmp-*` entries left by killed runs: folders beside `dir` named after it, and
/// hidden files inside it. Entries whose writer is still alive are left alone.
pub fn clean_stale(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let (parent, name) = split(dir)?;
    let mut removed = Vec::new();
    let prefix = format!("{name}.tmp-");
    let mut sweep = |folder: &Path, keep: &dyn Fn(&str) -> bool| {
        let Ok(entries) = std::fs::read_dir(folder) else {
            return;
        };
        for e in entries.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if keep(&n) || owner_alive(&n) {
                continue;
            }
            let p = e.path();
            let gone = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
            if gone.is_ok() {
                removed.push(p);
            }
        }
    };
    sweep(&parent, &|n: &str| !n.starts_with(&prefix));
    sweep(dir, &|n: &str| !(n.starts_with('.') && n.contains(".tmp-")));
    Ok(removed)
}

/// Files a result folder may hold besides its set (figures, the replay page); a folder with
/// anything else is not replaced, since it may be the user's own.
fn replaceable(dir: &Path) -> bool {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return true;
    };
    entries.flatten().all(|e| {
        let n = e.file_name().to_string_lossy().into_owned();
        let ext = Path::new(&n).extension().and_then(|x| x.to_str());
        e.path().is_dir()
            || n.contains(".tmp-")
            || super::lock::is_lock_name(&n)
            || matches!(ext, Some("json" | "csv" | "toml" | "png" | "svg" | "html"))
    })
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let mut f = std::fs::File::create(path).map_err(io(path))?;
    f.write_all(bytes).map_err(io(path))?;
    f.sync_all().map_err(io(path))
}

/// Writes `files` and `manifest.json` (stamped `run_id`) as the folder `dir`, replacing an
/// older result folder there. Sub-folders of the old one (campaigns, replays) are kept.
pub fn write_set(dir: &Path, run_id: &str, files: &[(&str, &[u8])]) -> Result<(), ReportError> {
    let mut set = SetWriter::begin(dir, run_id)?;
    for (n, bytes) in files {
        set.file(n, bytes)?;
    }
    set.finish()
}

/// Moves the old folder aside (keeping its sub-folders), renames `tmp` in and deletes the old.
fn place(dir: &Path, tmp: &Path, parent: &Path, name: &str) -> Result<(), ReportError> {
    let pid = std::process::id();
    let mut olds = Vec::new();
    // A concurrent run may put its set in between; move that aside too and try again.
    for attempt in 0..8 {
        if dir.exists() {
            let old = parent.join(format!("{name}.tmp-old{attempt}-{pid}"));
            if std::fs::rename(dir, &old).is_ok() {
                carry_folders(&old, tmp);
                olds.push(old);
            }
        }
        if std::fs::rename(tmp, dir).is_ok() {
            for old in olds {
                let _ = std::fs::remove_dir_all(old);
            }
            return Ok(());
        }
    }
    Err(bad(
        dir,
        "cannot rename the new results into place (another run keeps replacing it)",
    ))
}

/// Moves every sub-folder of `old` into `new` (other results that live inside this one),
/// with their lock files (moved, a held lock stays held and at its path).
fn carry_folders(old: &Path, new: &Path) {
    let Ok(entries) = std::fs::read_dir(old) else {
        return;
    };
    for e in entries.flatten() {
        let target = new.join(e.file_name());
        let lock = super::lock::is_lock_name(&e.file_name().to_string_lossy());
        if (e.path().is_dir() || lock) && !target.exists() {
            let _ = std::fs::rename(e.path(), target);
        }
    }
}

/// Checks that `dir` holds one whole set: its manifest lists `required`, and every listed
/// file has its recorded length and hash. Returns the manifest.
pub fn verify(dir: &Path, required: &[&str]) -> Result<Manifest, ReportError> {
    let path = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        bad(
            &path,
            format!(
                "cannot read ({e}): not a whole result set (trace.csv, summary.json, \
                 world.toml and manifest.json of one run); rerun the run that made it"
            ),
        )
    })?;
    let manifest: Manifest =
        serde_json::from_str(&text).map_err(|e| bad(&path, format!("not a manifest: {e}")))?;
    for r in required {
        if !manifest.files.iter().any(|f| f.name == *r) {
            return Err(bad(&path, format!("does not list `{r}`")));
        }
    }
    for f in &manifest.files {
        let p = dir.join(&f.name);
        let bytes = std::fs::read(&p).map_err(|e| bad(&p, format!("cannot read: {e}")))?;
        let found = f.found(&bytes);
        if bytes.len() as u64 != f.bytes || found != f.listed() {
            return Err(bad(
                &p,
                format!(
                    "is not the file of run {} ({} bytes, hash {found}; the manifest says {} \
                     bytes, hash {}): the folder mixes runs or a file was cut; rerun",
                    manifest.run_id,
                    bytes.len(),
                    f.bytes,
                    f.listed()
                ),
            ));
        }
    }
    Ok(manifest)
}
