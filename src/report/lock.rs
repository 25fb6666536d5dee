//! One writer per result folder: an exclusive OS advisory lock on a small file beside the
//! folder, `.NAME.lock`, naming the holder's pid and command.
//!
//! The lock file sits *beside* the folder, not in it: a run set is built under a temporary
//! name and renamed into place, so a file inside would move away with the old set, and the
//! set stays "one consistent set, or absent" (no lock file in it, none in its manifest). The
//! OS drops the lock with its process, so a killed holder never blocks the next run; its
//! stale file is simply locked again. A holder removes the file while it still holds the lock,
//! and a taker checks that the file it locked is still the one at the path (else it tries
//! again), so two writers never each hold "the" lock on two different files.

use super::ReportError;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// An exclusive hold on a result folder; released (and its file removed) when dropped.
#[derive(Debug)]
pub struct FolderLock {
    file: Option<File>,
    path: PathBuf,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// `.NAME.lock` beside `dir`, in its parent made absolute (so `out/x` and `./out/x` agree).
pub fn lock_path(dir: &Path) -> Result<PathBuf, ReportError> {
    let named = dir.file_name().is_some_and(|n| n != "." && n != "..");
    let dir = if named {
        dir.to_path_buf()
    } else {
        std::fs::canonicalize(dir).map_err(io(dir))?
    };
    let (parent, name) = super::set::split(&dir)?;
    std::fs::create_dir_all(&parent).map_err(io(&parent))?;
    let parent = std::fs::canonicalize(&parent).map_err(io(&parent))?;
    Ok(parent.join(format!(".{name}.lock")))
}

/// Whether the open `file` is the file now at `path` (a released lock's file is removed).
fn still_there(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        path.exists()
    }
}

/// What the holder of the lock on `seen` (the file at `path` when it was found locked) wrote:
/// `pid N: COMMAND`, waiting briefly for a holder that has just taken the lock and not yet
/// written it. `None` when `seen` is no longer the file at `path`: its holder released it
/// meanwhile (a holder removes its file), and the taker should try again.
fn holder(path: &Path, seen: &File) -> Option<String> {
    for _ in 0..50 {
        if !still_there(seen, path) {
            return None;
        }
        let mut text = String::new();
        if let Ok(mut f) = File::open(path) {
            let _ = f.read_to_string(&mut text);
        }
        if let Some(line) = text.strip_suffix('\n').filter(|t| alive(t)) {
            return Some(line.to_string());
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Some("a process that has not yet written its pid".into())
}

/// Whether a lock file's `pid N: ...` names a live process (a dead one's file is stale, about
/// to be stamped again by its new holder).
fn alive(text: &str) -> bool {
    let pid = text
        .strip_prefix("pid ")
        .and_then(|t| t.split(':').next())
        .and_then(|p| p.parse::<u32>().ok());
    match pid {
        None => false,
        Some(p) if cfg!(target_os = "linux") => Path::new(&format!("/proc/{p}")).exists(),
        Some(_) => true,
    }
}

/// This process's command line, for the lock file.
fn command_line() -> String {
    let words: Vec<String> = std::env::args().collect();
    words.join(" ").replace('\n', " ")
}

impl FolderLock {
    /// Takes the folder `dir` (which need not exist yet) for this process, or refuses with
    /// [`ReportError::Locked`] naming the holder. Never waits for another writer.
    pub fn acquire(dir: &Path) -> Result<FolderLock, ReportError> {
        let path = lock_path(dir)?;
        // A few tries: each failure to stay is a holder that released in between.
        for _ in 0..16 {
            let file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(io(&path))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => match holder(&path, &file) {
                    Some(holder) => {
                        return Err(ReportError::Locked {
                            path: dir.to_path_buf(),
                            holder,
                        });
                    }
                    // Released while it was being read: the folder may be free now.
                    None => continue,
                },
                Err(TryLockError::Error(e)) => return Err(io(&path)(e)),
            }
            if !still_there(&file, &path) {
                continue;
            }
            let mut lock = FolderLock {
                file: Some(file),
                path,
            };
            lock.stamp()?;
            return Ok(lock);
        }
        Err(ReportError::Locked {
            path: dir.to_path_buf(),
            holder: "writers that keep taking and releasing it".into(),
        })
    }

    /// Writes `pid N: COMMAND` into the lock file.
    fn stamp(&mut self) -> Result<(), ReportError> {
        let path = self.path.clone();
        let Some(f) = self.file.as_mut() else {
            return Ok(());
        };
        f.set_len(0).map_err(io(&path))?;
        let text = format!("pid {}: {}\n", std::process::id(), command_line());
        f.write_all(text.as_bytes()).map_err(io(&path))?;
        f.sync_all().map_err(io(&path))
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Removed while still held: see the module documentation.
        let _ = std::fs::remove_file(&self.path);
        drop(self.file.take());
    }
}

/// Whether `name` is a lock file ([`lock_path`]'s form), which a folder may hold beside the
/// result folders inside it.
pub fn is_lock_name(name: &str) -> bool {
    name.starts_with('.') && name.ends_with(".lock")
}
