//! What every domain's benchmark generator checks before it draws: that the grammar has
//! enough programs at each depth.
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
