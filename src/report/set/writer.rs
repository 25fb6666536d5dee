//! Building one set: files added whole or streamed (hashed and counted as they pass), then
//! the manifest, then the rename into place.

use super::{
    Entry, FileHash, MANIFEST, Manifest, bad, clean_stale, file_hash_hex, io, place, replaceable,
    split, write_file,
};
use crate::report::ReportError;
use crate::report::lock::FolderLock;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A set being built under its temporary name `NAME.tmp-RUNID-PID` beside its target: files
/// are added whole ([`SetWriter::file`]) or streamed ([`SetWriter::stream`]), then
/// [`SetWriter::finish`] writes the manifest and renames the folder into place. Dropped
/// unfinished (an error, a failed run), it removes its temporary folder; a killed process
/// leaves it to the next run's [`clean_stale`].
pub struct SetWriter {
    dir: PathBuf,
    parent: PathBuf,
    name: String,
    tmp: PathBuf,
    manifest: Manifest,
    placed: bool,
    /// Held from [`SetWriter::begin`] until the set is placed or abandoned: one writer.
    _lock: FolderLock,
}

impl SetWriter {
    /// Takes the folder's lock (refusing a second writer), cleans what killed runs left,
    /// refuses a folder that is not a run's results, and creates the fresh temporary folder.
    pub fn begin(dir: &Path, run_id: &str) -> Result<SetWriter, ReportError> {
        let (parent, name) = split(dir)?;
        let lock = FolderLock::acquire(dir)?;
        std::fs::create_dir_all(&parent).map_err(io(&parent))?;
        clean_stale(dir)?;
        if dir.exists() && !(dir.is_dir() && replaceable(dir)) {
            return Err(bad(
                dir,
                "exists and holds files that are not a run's results; refusing to replace it \
                 (choose another --out)",
            ));
        }
        let pid = std::process::id();
        let tmp = parent.join(format!("{name}.tmp-{run_id}-{pid}"));
        let _ = std::fs::remove_dir_all(&tmp);
        std::fs::create_dir(&tmp).map_err(io(&tmp))?;
        Ok(SetWriter {
            dir: dir.to_path_buf(),
            parent,
            name,
            tmp,
            manifest: Manifest {
                run_id: run_id.to_string(),
                files: Vec::new(),
            },
            placed: false,
            _lock: lock,
        })
    }

    /// The temporary folder the set is built in.
    pub fn tmp_dir(&self) -> &Path {
        &self.tmp
    }

    /// Adds a whole file.
    pub fn file(&mut self, name: &str, bytes: &[u8]) -> Result<(), ReportError> {
        write_file(&self.tmp.join(name), bytes)?;
        self.manifest.files.push(Entry {
            name: name.to_string(),
            bytes: bytes.len() as u64,
            xxh3_64: file_hash_hex(bytes),
            fnv1a64: None,
        });
        Ok(())
    }

    /// Opens a file to be written piece by piece; hand it back with [`SetWriter::add`].
    pub fn stream(&self, name: &str) -> Result<Stream, ReportError> {
        let path = self.tmp.join(name);
        let file = std::fs::File::create(&path).map_err(io(&path))?;
        Ok(Stream {
            name: name.to_string(),
            path,
            out: std::io::BufWriter::with_capacity(1 << 16, file),
            hash: FileHash::default(),
            bytes: 0,
        })
    }

    /// Closes a streamed file (flushed and synced) and lists it with its length and hash.
    pub fn add(&mut self, stream: Stream) -> Result<(), ReportError> {
        let Stream {
            name,
            path,
            out,
            hash,
            bytes,
        } = stream;
        let file = out.into_inner().map_err(|e| ReportError::Io {
            path: path.clone(),
            source: e.into_error(),
        })?;
        file.sync_all().map_err(io(&path))?;
        self.manifest.files.push(Entry {
            name,
            bytes,
            xxh3_64: hash.hex(),
            fnv1a64: None,
        });
        Ok(())
    }

    /// Writes the manifest and renames the set into place, replacing an older one.
    pub fn finish(mut self) -> Result<(), ReportError> {
        let text = serde_json::to_string_pretty(&self.manifest).unwrap_or_default();
        write_file(&self.tmp.join(MANIFEST), format!("{text}\n").as_bytes())?;
        place(&self.dir, &self.tmp, &self.parent, &self.name)?;
        self.placed = true;
        Ok(())
    }
}

impl Drop for SetWriter {
    fn drop(&mut self) {
        if !self.placed {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

/// A file of a set being written: it counts and hashes (XXH3-64) the bytes as they pass,
/// so the manifest needs no second read of a file that may be gigabytes long.
pub struct Stream {
    name: String,
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
    hash: FileHash,
    bytes: u64,
}

impl Stream {
    /// The file's path (in the temporary folder).
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Write for Stream {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.out.write(buf)?;
        self.hash.write(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}
