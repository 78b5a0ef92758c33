//! Benchmark datasets from Python, one wrapper for every domain.
//!
//! A domain's dataset type (Karel's `Dataset`, the grid's `GridDataset`) reads, writes and
//! validates its versioned JSON file; what Python sees of it is the same for every domain:
//! `load`, `from_json`, `to_json`, `save`, `generator`, `ids`, `len`, indexing by position
//! or id, pickling. [`wrapper::dataset_class!`] writes those methods once for any such type and
//! `problem_class!` the shared part of its problems (`id`, `depth`, pickling, `repr`); a
//! domain's module adds only what is its own (the Karel generator's parameters, the shipped
//! sets, how a program is given to `transfer`). `bench` and `grid_bench` share their
//! arguments' reading in [`mod@bench`].

pub(crate) mod bench;
pub(crate) mod grid;
pub(crate) mod grid_bench;
pub(crate) mod karel;
pub(crate) mod karel_bench;
pub(crate) mod wrapper;

use crate::module::register;

register!(
    /// Adds the dataset classes and the bench runners to the module.
    classes: [
        karel::PyDataset,
        karel::PyBenchmarkProblem,
        grid::PyGridDataset,
        grid::PyGridProblem,
    ],
    functions: [karel_bench::py_bench, grid_bench::py_grid_bench],
);
