//! A counting allocator: the harness reads the peak of live heap bytes per mutant, and any
//! single request past [`REFUSE`] is refused (the process then aborts) after naming the mutant
//! on stderr, so a mutant that asks for gigabytes is found, not swapped to death.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

/// A single allocation this large is refused outright.
pub const REFUSE: usize = 1 << 30;

pub struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
/// The current mutant's name, for the message before a refusal (written without allocating).
static LABEL: std::sync::Mutex<([u8; 200], usize)> = std::sync::Mutex::new(([0; 200], 0));

fn say(bytes: &[u8]) {
    // SAFETY: writing a valid buffer to fd 2.
    unsafe {
        libc::write(2, bytes.as_ptr().cast(), bytes.len());
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if layout.size() > REFUSE {
            say(b"fuzz: refused an allocation over 1 GiB in mutant: ");
            if let Ok(l) = LABEL.try_lock() {
                say(&l.0[..l.1]);
            }
            say(b"\n");
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = LIVE.fetch_add(layout.size(), Relaxed) + layout.size();
            PEAK.fetch_max(now, Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Relaxed);
        // SAFETY: forwarded unchanged.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Names the mutant about to run, and restarts the peak from the live bytes now.
pub fn start(label: &str) -> usize {
    if let Ok(mut l) = LABEL.lock() {
        let n = label.len().min(l.0.len());
        l.0[..n].copy_from_slice(&label.as_bytes()[..n]);
        l.1 = n;
    }
    let live = LIVE.load(Relaxed);
    PEAK.store(live, Relaxed);
    live
}

/// The peak of live heap bytes since [`start`], above what was live then.
pub fn peak_since(base: usize) -> usize {
    PEAK.load(Relaxed).saturating_sub(base)
}
