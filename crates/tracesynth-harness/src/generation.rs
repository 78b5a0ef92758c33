//! What every domain's benchmark generator shares: the check before it draws, that the
//! grammar has enough programs at each depth, and the progress it reports while it draws
//! ([`Tally`]).
//!
//! A generator draws `per_depth` distinct reference programs of each requested depth with at
//! most `max_size` nodes. When the grammar has fewer than that, no amount of drawing finds
//! them, so the generator refuses the parameters at once ([`enough_programs`]) with the count
//! it found, rather than searching forever.
//!
//! ```
//! use tracesynth_harness::enough_programs;
//! assert!(enough_programs("grid", 12.0, 6, 14, 10).is_ok());
//! let err = enough_programs("grid", 0.0, 6, 14, 10).unwrap_err();
//! assert_eq!(
//!     err,
//!     "the grid grammar has no program of depth 6 with at most 14 nodes, fewer than per_depth (10)"
//! );
//! ```

/// `Ok` when `programs` (how many programs of the `grammar` named so have exactly `depth`
/// and at most `max_size` nodes) reach `per_depth`; otherwise the error saying how many
/// there are.
pub fn enough_programs(
    grammar: &str,
    programs: f64,
    depth: usize,
    max_size: usize,
    per_depth: usize,
) -> Result<(), String> {
    if programs >= per_depth as f64 {
        return Ok(());
    }
    let some = if programs == 0.0 {
        "no program".to_string()
    } else {
        format!("only {programs} programs")
    };
    Err(format!(
        "the {grammar} grammar has {some} of depth {depth} with at most {max_size} nodes, fewer than per_depth ({per_depth})"
    ))
}

/// How far a generation has come, as it reports after every batch of attempts: the problems
/// accepted so far of all it must find, and the attempts made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GenerationProgress {
    /// Problems accepted so far, over every depth.
    pub found: usize,
    /// Problems the generation must find: `per_depth` for each depth.
    pub total: usize,
    /// Attempts made so far, over every depth.
    pub attempts: u64,
}

/// A generation's problems and attempts, counted over the groups it draws in turn (a depth,
/// or a depth's action target), each report going to `report`.
pub struct Tally<'a> {
    found: usize,
    attempts: u64,
    total: usize,
    report: &'a dyn Fn(GenerationProgress),
}

impl<'a> Tally<'a> {
    /// A tally of a generation that must find `total` problems, reporting to `report`.
    pub fn new(total: usize, report: &'a dyn Fn(GenerationProgress)) -> Tally<'a> {
        Tally {
            found: 0,
            attempts: 0,
            total,
            report,
        }
    }

    /// Reports that the group being drawn has accepted `found` problems in `attempts`.
    pub fn drawing(&self, found: usize, attempts: u64) {
        (self.report)(GenerationProgress {
            found: self.found + found,
            total: self.total,
            attempts: self.attempts + attempts,
        });
    }

    /// Counts a finished group's `found` problems and `attempts`, and reports.
    pub fn drawn(&mut self, found: usize, attempts: u64) {
        self.drawing(found, attempts);
        self.found += found;
        self.attempts += attempts;
    }
}
