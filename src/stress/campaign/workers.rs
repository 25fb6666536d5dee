//! The campaign's threads: workers claim episodes by position and send their lines; the
//! calling thread, the only writer, appends whole lines and honours a stop within [`GRACE`].

use super::line::{line, row};
use super::{GRACE, Options, WRITING, io, progress_bar};
use crate::report::AtomicFile;
use crate::report::trace::{CsvTrace, TraceSink};
use crate::stress::StressError;
use crate::stress::folder;
use crate::stress::stats::Row;
use crate::stress::subject::Subject;
use crate::world::stress::Parameter;
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

/// What the worker threads share.
pub(crate) struct Work {
    pub(crate) subject: Subject,
    /// Limits and controller, shared by every episode.
    pub(crate) base: crate::sim::RunOptions,
    pub(crate) params: Vec<Parameter>,
    pub(crate) opts: Options,
    pub(crate) planned: u64,
    pub(crate) done: Vec<bool>,
    pub(crate) next: AtomicU64,
    pub(crate) quit: AtomicBool,
}

/// A finished episode: its line, and the row the summary keeps of it.
pub(crate) type Done = Result<(String, Row), StressError>;

/// Claims episodes until none is left or `quit`, sending each line (its trace written first).
fn worker(w: &Work, tx: &mpsc::Sender<Done>) {
    let o = &w.opts;
    while !w.quit.load(Ordering::SeqCst) {
        let k = w.next.fetch_add(1, Ordering::SeqCst);
        if k >= w.planned {
            return;
        }
        if w.done[k as usize] {
            continue;
        }
        let i = folder::episode_at(k, o.shard);
        let Some(sent) = episode(w, i) else { return };
        if tx.send(sent).is_err() {
            return;
        }
    }
}

/// Runs episode `i` (its trace streamed into a hidden file, renamed in when whole); `None`
/// when the worker should stop. A fleet's line also names the first body–body touch, so its
/// row counts it as a collision.
fn episode(w: &Work, i: u64) -> Option<Done> {
    let o = &w.opts;
    let path = o.out.join("traces").join(format!("episode-{i}.csv"));
    let mut csv = match o.keep_traces.then(|| AtomicFile::create(&path)).transpose() {
        Ok(f) => f.map(|f| CsvTrace::new(f, path.clone())),
        Err(e) => return Some(Err(e.into())),
    };
    let sink = csv.as_mut().map(|c| -> &mut dyn TraceSink { c });
    let out = w.subject.run_episode_into(o.seed, i, sink, &w.base)?;
    let mut sent = Ok((line(&w.params, i, &out), row(i, &out)));
    if let Some(c) = csv
        && out.result.is_ok()
        && !w.quit.load(Ordering::SeqCst)
        && let Err(e) = c.finish().and_then(AtomicFile::commit)
    {
        sent = Err(e.into());
    }
    Some(sent)
}

/// Starts the workers and writes the lines they send; returns every row and the worker count.
pub(super) fn drive(
    work: &Arc<Work>,
    mut rows: Vec<Row>,
    file: &std::fs::File,
    path: &Path,
    stop: &AtomicBool,
) -> Result<(Vec<Row>, usize), StressError> {
    let left = work.planned - rows.len() as u64;
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let workers = work.opts.jobs.unwrap_or(all).min(left.max(1) as usize);
    let (tx, rx) = mpsc::channel::<Done>();
    for _ in 0..workers {
        let (w, tx) = (Arc::clone(work), tx.clone());
        // A world is a large value, copied and parsed through deep frames: a big stack.
        std::thread::Builder::new()
            .stack_size(32 << 20)
            .spawn(move || worker(&w, &tx))
            .map_err(|e| StressError::Usage(format!("cannot start a worker thread: {e}")))?;
    }
    drop(tx);
    let bar = progress_bar(work.planned, work.opts.progress);
    bar.set_position(rows.len() as u64);
    let mut failed = rows.iter().filter(|r| !r.success()).count() as u64;
    bar.set_message(failed.to_string());
    let mut stopped: Option<Instant> = None;
    let result = loop {
        if stopped.is_none() && stop.load(Ordering::SeqCst) {
            stopped = Some(Instant::now());
            work.quit.store(true, Ordering::SeqCst);
        }
        if stopped.is_some_and(|t| t.elapsed() >= GRACE) {
            break Ok(());
        }
        let (text, row) = match rx.recv_timeout(Duration::from_millis(20)) {
            Ok(Ok(done)) => done,
            Ok(Err(e)) => break Err(e),
            Err(mpsc::RecvTimeoutError::Timeout) => continue,
            Err(mpsc::RecvTimeoutError::Disconnected) => break Ok(()),
        };
        let written = {
            let _guard = WRITING.lock().unwrap_or_else(|e| e.into_inner());
            (&*file).write_all(format!("{text}\n").as_bytes())
        };
        if let Err(e) = written {
            break Err(io(path)(e));
        }
        if !row.success() {
            failed += 1;
            bar.set_message(failed.to_string());
        }
        rows.push(row);
        bar.inc(1);
    };
    work.quit.store(true, Ordering::SeqCst);
    bar.finish_and_clear();
    result.map(|()| (rows, workers))
}
