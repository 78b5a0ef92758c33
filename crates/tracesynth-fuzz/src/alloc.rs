//! A counting global allocator: live bytes, the peak since the current input began, and a
//! hard bound on what one input may hold.
//!
//! The binary installs [`CountingAlloc`] as its global allocator. Before each input the
//! worker calls [`begin_input`]; an allocation that would bring the bytes allocated since then
//! above [`MAX_INPUT_ALLOCATION`] is a finding: the allocator writes one line naming it to
//! stderr and aborts the worker before asking the system for the memory, so a runaway
//! allocation is reported instead of exhausting the machine (the driver has recorded the
//! input in flight and names its replay line).

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The most bytes one input may have allocated at once, above what was live when it began:
/// 512 MiB. Every reader bounds its input (1,024 statements, nesting 200, worlds of 255 x
/// 255), so an input that needs more has escaped a bound.
pub const MAX_INPUT_ALLOCATION: usize = 512 << 20;

/// The line the allocator writes to stderr before it aborts; the driver looks for it.
pub const OVER_BOUND: &str = "tracesynth-fuzz: allocation bound exceeded";

static LIVE: AtomicUsize = AtomicUsize::new(0);
static BASE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static BOUNDED: AtomicBool = AtomicBool::new(false);

/// The system allocator, counting. Relaxed atomics: one worker thread runs inputs, and the
/// counts need no ordering with other memory.
pub struct CountingAlloc;

impl CountingAlloc {
    fn grow(size: usize) {
        let live = LIVE.fetch_add(size, Ordering::Relaxed) + size;
        let used = live.saturating_sub(BASE.load(Ordering::Relaxed));
        if used > MAX_INPUT_ALLOCATION && BOUNDED.load(Ordering::Relaxed) {
            over_bound(size, used);
        }
        PEAK.fetch_max(live, Ordering::Relaxed);
    }
}

/// Writes the finding without allocating (a stack buffer) and aborts.
#[cold]
fn over_bound(size: usize, used: usize) -> ! {
    let mut line = [0u8; 160];
    let mut cursor = std::io::Cursor::new(&mut line[..]);
    let _ = writeln!(
        cursor,
        "{OVER_BOUND}: {size} bytes more would hold {used}, above {MAX_INPUT_ALLOCATION}"
    );
    let len = cursor.position() as usize;
    let _ = std::io::stderr().write_all(&line[..len]);
    std::process::abort()
}

// SAFETY: every call forwards to `System` with the caller's layout; the counters do not
// touch the memory.
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        Self::grow(layout.size());
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        Self::grow(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() {
            Self::grow(new_size - layout.size());
        } else {
            LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Starts an input: the bound and the peak count from the bytes live now.
pub fn begin_input() {
    let live = LIVE.load(Ordering::Relaxed);
    BASE.store(live, Ordering::Relaxed);
    PEAK.store(live, Ordering::Relaxed);
    BOUNDED.store(true, Ordering::Relaxed);
}

/// The most bytes the current input has held at once (0 without [`CountingAlloc`]).
pub fn input_peak() -> usize {
    PEAK.load(Ordering::Relaxed)
        .saturating_sub(BASE.load(Ordering::Relaxed))
}
