//! The trace streams (issue #11): a run's memory does not grow with its horizon, and the
//! streamed CSV is the in-memory trace's CSV bit for bit, for every world and through the CLI.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
mod support;
use support::cli::{code, root, s, stderr, tmp, vcz};
use vcz::report::trace::{CsvTrace, Trace, TraceSink};
use vcz::sim::{self, RunOptions};
use vcz::world::World;
use vcz::world::values::Num;

/// Counts live heap bytes and their peak.
struct Peak;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Peak {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let now = LIVE.fetch_add(layout.size(), Ordering::SeqCst) + layout.size();
        PEAK.fetch_max(now, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::SeqCst);
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Peak = Peak;

/// The peak counter is global: the tests of this binary take turns.
static TURN: Mutex<()> = Mutex::new(());

fn paper(horizon: f64) -> World {
    let mut w = World::load(root().join("worlds/paper.toml")).expect("paper world");
    w.horizon = Num(horizon);
    w
}

/// Peak heap bytes above the start while `f` runs.
fn peak_of(f: impl FnOnce()) -> usize {
    let start = LIVE.load(Ordering::SeqCst);
    PEAK.store(start, Ordering::SeqCst);
    f();
    PEAK.load(Ordering::SeqCst).saturating_sub(start)
}

/// A writer that keeps only the byte count (the file system plays no part in the peak).
#[derive(Default)]
struct Count(u64);

impl std::io::Write for Count {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0 += buf.len() as u64;
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn streamed_peak(world: &World) -> (usize, u64, usize) {
    let mut rows = 0;
    let mut bytes = 0;
    let peak = peak_of(|| {
        let mut csv = CsvTrace::new(Count::default(), "count");
        sim::run_into(world, &RunOptions::default(), &mut csv).expect("run");
        rows = csv.rows();
        assert_eq!(csv.retained_rows(), 0);
        bytes = csv.finish().expect("flushed").0;
    });
    (peak, bytes, rows)
}

#[test]
fn a_streamed_run_does_not_grow_with_the_horizon() {
    let _turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
    let (short, long) = (paper(2.0), paper(20.0));
    // Warm up lazily built statics, so that the first measurement is not charged for them.
    streamed_peak(&short);
    let (p1, b1, n1) = streamed_peak(&short);
    let (p10, b10, n10) = streamed_peak(&long);
    assert_eq!((n1, n10), (2_001, 20_001));
    assert!(
        b10 > 9 * b1,
        "ten times the rows, ten times the bytes: {b1} vs {b10}"
    );
    // Flat: the longer run's peak is within a few KiB of the shorter's.
    assert!(
        p10 <= p1 + 16 * 1024,
        "peak heap grew with the horizon: {p1} B at 2,001 rows, {p10} B at 20,001"
    );
    // The measurement can see growth: the in-memory trace of the long run costs its rows.
    let held = peak_of(|| {
        let options = RunOptions {
            record_trace: true,
            ..RunOptions::default()
        };
        let r = sim::run(&long, &options).expect("run");
        assert_eq!(r.trace.as_ref().map(Trace::len), Some(20_001));
    });
    let row_bytes = 8 * 20_001 * paper(2.0).obstacles.len();
    assert!(
        held > p10 + row_bytes,
        "an in-memory trace of 20,001 rows should show: {held} B vs streamed {p10} B"
    );
}

fn in_memory_csv(world: &World) -> String {
    let options = RunOptions {
        record_trace: true,
        ..RunOptions::default()
    };
    let r = sim::run(world, &options).expect("run");
    r.trace.expect("a trace").to_csv()
}

#[test]
fn the_streamed_csv_is_the_in_memory_csv_for_every_world() {
    let _turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
    let dir = root().join("worlds");
    let mut seen = 0;
    for e in std::fs::read_dir(&dir).expect("worlds") {
        let path = e.expect("entry").path();
        // Multi-body worlds stream their own trace (tests/fleet.rs).
        if path.extension().and_then(|x| x.to_str()) != Some("toml")
            || vcz::world::bodies::Fleet::load(&path).is_ok_and(|f| f.body_count() > 1)
        {
            continue;
        }
        let world = World::load(&path).expect("world loads");
        let mut csv = CsvTrace::new(Vec::new(), "memory");
        sim::run_into(&world, &RunOptions::default(), &mut csv).expect("run");
        let streamed = csv.finish().expect("flushed");
        let held = in_memory_csv(&world);
        assert!(
            streamed == held.as_bytes(),
            "{}: the streamed trace differs from to_csv()",
            path.display()
        );
        seen += 1;
    }
    assert!(seen >= 10, "only {seen} worlds");
}

#[test]
fn an_in_memory_sink_takes_the_same_rows_as_sim_run() {
    let _turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
    let world = World::load(root().join("worlds/debris.toml")).expect("world");
    let mut t = Trace::new(0, 0, 0);
    sim::run_into(&world, &RunOptions::default(), &mut t as &mut dyn TraceSink).expect("run");
    assert!(t.layout().debris > 0, "debris world without debris columns");
    assert_eq!(t.to_csv(), in_memory_csv(&world));
}

#[test]
fn vcz_run_writes_the_in_memory_csv_and_lists_its_hash() {
    let _turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
    let out = tmp("stream-cli").join("debris");
    let world = root().join("worlds/debris.toml");
    let o = vcz(&["run", s(&world), "--out", s(&out)]);
    assert!(code(&o) <= 1, "{}", stderr(&o));
    let written = std::fs::read(out.join("trace.csv")).expect("trace.csv");
    let held = in_memory_csv(&World::load(&world).expect("world"));
    assert!(
        written == held.as_bytes(),
        "trace.csv differs from to_csv()"
    );
    let manifest = vcz::report::set::verify(&out, &["trace.csv"]).expect("a whole set");
    let entry = manifest
        .files
        .iter()
        .find(|f| f.name == "trace.csv")
        .expect("listed");
    assert_eq!(entry.bytes, held.len() as u64);
    assert_eq!(
        entry.xxh3_64,
        format!("{:016x}", xxhash_rust::xxh3::xxh3_64(held.as_bytes()))
    );
    assert_no_temporaries(out.parent().expect("a parent"));
}

fn assert_no_temporaries(parent: &Path) {
    for e in std::fs::read_dir(parent).expect("parent").flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        assert!(!n.contains(".tmp-"), "left behind: {n}");
    }
}
