//! What every domain's tests need: a scratch directory for a results file, removed however
//! the test ends, rows in a form two runs can be compared in, an allocator that counts, for
//! the tests that a hot path allocates nothing, and the checks every dataset takes (a fault
//! named after an edit, the problems per depth, saving and loading) and every generator.

use crate::dataset_file::{DatasetFile, ProblemCodec};
use crate::demonstrated::{DemoDomain, DemoSet};
use crate::generation::GenerationProgress;
use crate::row::BenchRow;
use crate::runner::BenchProblem;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::{Cell, RefCell};
use std::collections::{BTreeMap, HashSet};
use std::fmt;
use std::path::PathBuf;
use tracesynth_engine::{
    search_with, Config, CostModel, Domain, Equivalence, Limits, Options, Problem, SearchResult,
};

/// The system allocator, counting each thread's allocations: a test binary makes it its
/// `#[global_allocator]` and compares [`CountingAllocator::allocations`] around the code
/// under test. The count is the calling thread's, since the test harness's own threads may
/// allocate while a test runs (seen on a loaded machine), and code that runs on one thread
/// is what such a test measures.
pub struct CountingAllocator {
    _private: (),
}

thread_local! {
    /// This thread's allocations (a `const` initializer, so reading it never allocates).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

impl CountingAllocator {
    /// An allocator that has counted nothing.
    pub const fn new() -> CountingAllocator {
        CountingAllocator { _private: () }
    }

    /// The calling thread's allocations so far.
    pub fn allocations(&self) -> usize {
        ALLOCATIONS.with(Cell::get)
    }
}

impl Default for CountingAllocator {
    fn default() -> Self {
        CountingAllocator::new()
    }
}

// SAFETY: every call is passed on to the system allocator unchanged; counting touches only
// a thread-local cell, which needs no allocation (a `const` initializer and no destructor),
// and is skipped once the thread's locals are gone.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|count| count.set(count.get() + 1));
        // SAFETY: the caller's contract for `alloc` is the system allocator's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, that is from the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// A fresh, empty directory under the system's temporary one, named by `tag` and the
/// process, for one test's files.
pub fn scratch_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tracesynth-{tag}{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("the temporary directory is writable");
    dir
}

/// A [`scratch_dir`] that is removed when dropped: at the test's end, or while a failed
/// assertion unwinds, so that no run leaves its files behind.
pub struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    /// A fresh, empty scratch directory named by `tag` and the process.
    pub fn new(tag: &str) -> Scratch {
        Scratch {
            dir: scratch_dir(tag),
        }
    }

    /// The file `name` in it (not created).
    pub fn file(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// A fresh scratch directory named by `tag` and the file `name` in it (not created):
    /// one test's results file. The directory goes when the first of the pair is dropped,
    /// so a test binds it (`let (_dir, out) = ...`) for as long as it uses the file.
    pub fn with_file(tag: &str, name: &str) -> (Scratch, PathBuf) {
        let dir = Scratch::new(tag);
        let file = dir.file(name);
        (dir, file)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        // A file a test left open, or a directory already gone, must not turn a passing
        // test into a failure (nor a failing one into an abort): removal is best effort.
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// `rows` as any run of the same keys gives them, whatever its thread count or order: the
/// timings zeroed, sorted by key.
pub fn comparable(mut rows: Vec<BenchRow>) -> Vec<BenchRow> {
    for r in &mut rows {
        r.seconds = 0.0;
    }
    rows.sort_by_key(BenchRow::key);
    rows
}

/// The configurations named `names` ([`Config::named`]), for a bench test's runs.
pub fn configs(names: &[&str]) -> Vec<Config> {
    (names.iter())
        .map(|name| Config::named(name).expect("a test names known configurations"))
        .collect()
}

/// `work()` on a rayon pool of one thread, for comparing a parallel run with a serial one.
pub fn on_one_thread<T: Send>(work: impl FnOnce() -> T + Send) -> T {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool of one thread can be built");
    pool.install(work)
}

/// `make()` on rayon's pool, then on a pool of one thread, asserted equal: a parallel
/// generator or runner must not depend on how many threads share its work. Returns the
/// first result, for the test's further checks.
pub fn same_on_one_thread<T: PartialEq + fmt::Debug + Send>(make: impl Fn() -> T + Sync) -> T {
    let parallel = make();
    let alone = on_one_thread(&make);
    assert_eq!(parallel, alone, "one thread gives another result");
    parallel
}

/// Asserts that `result` is an error whose message contains `expected`, and returns the
/// message: for the tests that a refusal names its reason.
pub fn assert_refused<T, E: fmt::Display>(result: Result<T, E>, expected: &str) -> String {
    let Err(e) = result else {
        panic!("expected an error saying {expected:?}, got Ok");
    };
    let message = e.to_string();
    assert!(message.contains(expected), "{message}");
    message
}

/// The error reading `text` with `read`, or `""` when it reads: for the tests that a dataset
/// or task file's fault is named.
pub fn error_reading<T, E: fmt::Display>(
    text: &str,
    read: impl Fn(&str) -> Result<T, E>,
) -> String {
    read(text).err().map(|e| e.to_string()).unwrap_or_default()
}

/// The error reading `text`'s JSON after `edit` of it, or `""` when it reads.
pub fn error_after_edit<T, E: fmt::Display>(
    text: &str,
    read: impl Fn(&str) -> Result<T, E>,
    edit: &dyn Fn(&mut serde_json::Value),
) -> String {
    let mut v: serde_json::Value = serde_json::from_str(text).expect("the test's text is JSON");
    edit(&mut v);
    error_reading(&v.to_string(), read)
}

/// How many of `problems` there are at each reference depth, `(depth, count)` by depth.
pub fn per_depth<P: BenchProblem>(problems: &[P]) -> Vec<(Option<usize>, usize)> {
    let mut counts = BTreeMap::new();
    for p in problems {
        *counts.entry(p.depth()).or_insert(0) += 1;
    }
    counts.into_iter().collect()
}

/// Asserts that `set` saves atomically (no temporary file is left beside it) and loads back
/// equal, and that loading a missing file says it cannot read it; in a scratch directory
/// named by `tag`.
pub fn assert_saves_and_loads<C: ProblemCodec>(set: &DatasetFile<C>, tag: &str)
where
    C::Problem: PartialEq + fmt::Debug,
    C::Generator: PartialEq + fmt::Debug,
    C::Error: fmt::Debug,
{
    let dir = scratch_dir(tag);
    let path = dir.join("set.json");
    set.save(&path).unwrap();
    assert_eq!(&DatasetFile::<C>::load(&path).unwrap(), set);
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "no temporary file is left");
    assert_refused(
        DatasetFile::<C>::load(&dir.join("nope.json")),
        "cannot read",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `problem` searched in `domain` under uniform costs and the default limits twice: with
/// observational equivalence off, then on (the pair every domain's equivalence test compares).
pub fn equivalence_off_and_on<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
) -> (SearchResult, SearchResult) {
    let run = |equivalence| {
        let options = Options {
            equivalence,
            ..Options::default()
        };
        search_with(
            domain,
            problem,
            &CostModel::uniform(),
            &Limits::default(),
            &options,
        )
    };
    (run(Equivalence::Off), run(Equivalence::Observational))
}

/// Asserts what every domain's generator promises of the set `generate` draws, reporting to
/// the progress display it is given: the same set on one thread as on many, and with a
/// display as without, whose reports count up to every problem found; `count` problems, each
/// of a program no other has, at its stated depth, of at most `max_size` nodes, with `worlds`
/// shown and as many held-out worlds; its program reproduces every shown trace and transfers
/// to every held-out world. Returns the set, for the domain's own filters.
pub fn assert_generation_sound<D: DemoDomain>(
    generate: impl Fn(&dyn Fn(GenerationProgress)) -> DemoSet<D> + Sync,
    (count, worlds): (usize, usize),
    max_size: usize,
) -> DemoSet<D>
where
    DemoSet<D>: PartialEq + fmt::Debug + Send,
{
    let set = same_on_one_thread(|| generate(&|_| {}));
    let reports = RefCell::new(Vec::new());
    assert_eq!(generate(&|p| reports.borrow_mut().push(p)), set);
    assert_progress_counts_up(&reports.into_inner(), count);
    assert_eq!(set.problems.len(), count);
    let mut texts = HashSet::new();
    for p in &set.problems {
        let text = D::print(&p.setting, &p.program);
        let tree = D::tree(&p.setting, &p.program).unwrap();
        assert_eq!((tree.depth(), p.depth), (p.depth, p.depth), "{text}");
        assert!(tree.size() <= max_size, "{text}: {} nodes", tree.size());
        assert_eq!((p.examples.len(), p.held_out.len()), (worlds, worlds));
        for e in &p.examples {
            assert_eq!(D::reproduces(&p.setting, &p.program, e), Ok(()), "{text}");
        }
        assert_eq!(p.transfer(&p.program), Some(1.0), "{text}");
        assert!(texts.insert(text), "two problems of one program");
    }
    set
}

/// Asserts that a generation's `reports` count up, in problems found and attempts made, to
/// all `count` problems found in the last.
fn assert_progress_counts_up(reports: &[GenerationProgress], count: usize) {
    let last = reports.last().expect("a generation reports its progress");
    assert_eq!((last.found, last.total), (count, count), "{last:?}");
    for pair in reports.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        assert!(
            a.found <= b.found && a.attempts <= b.attempts,
            "{a:?} then {b:?}"
        );
        assert_eq!(a.total, b.total);
    }
    assert!(reports
        .iter()
        .all(|r| r.found <= r.total && r.found as u64 <= r.attempts));
}
