//! `World`: a Karel world from Python, built from arrays, ASCII, JSON, an observation tensor
//! or a seed.

use crate::args::{Int, Text};
use crate::errors::{guard, value_error};
use crate::karel::program::semantics;
use crate::pickle::reduce_to;
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2, PyReadonlyArray3,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use tracesynth_karel::{Direction, RandomWorld, World, MAX_SIDE};

/// Reads a 2-D grid given as a numpy array or nested sequences of integers or booleans.
fn grid(
    value: &Bound<'_, PyAny>,
    rows: usize,
    cols: usize,
    name: &str,
    max: i64,
) -> PyResult<Vec<i64>> {
    let nested: Vec<Vec<i64>> = if let Ok(a) = value.extract::<PyReadonlyArray2<'_, bool>>() {
        a.as_array()
            .rows()
            .into_iter()
            .map(|r| r.iter().map(|&b| i64::from(b)).collect())
            .collect()
    } else {
        let np = value.py().import("numpy")?;
        let array = np.call_method1("asarray", (value, "int64"))?;
        array.call_method0("tolist")?.extract().map_err(|_| {
            PyValueError::new_err(format!("{name} must be a {rows} x {cols} grid of integers"))
        })?
    };
    if nested.len() != rows || nested.iter().any(|r| r.len() != cols) {
        return Err(PyValueError::new_err(format!(
            "{name} must be a {rows} x {cols} grid"
        )));
    }
    let flat: Vec<i64> = nested.into_iter().flatten().collect();
    if let Some(v) = flat.iter().find(|&&v| !(0..=max).contains(&v)) {
        return Err(PyValueError::new_err(format!(
            "{name} values must be in 0..={max}, got {v}"
        )));
    }
    Ok(flat)
}

/// A world's `rows` and `cols` arguments, each from 1 to `MAX_SIDE`.
pub(crate) fn side_lengths(rows: Int, cols: Int) -> PyResult<(usize, usize)> {
    Ok((
        rows.within("rows", 1..=MAX_SIDE)?,
        cols.within("cols", 1..=MAX_SIDE)?,
    ))
}

/// A `markers=(min, max)` argument: how many markers a random world scatters.
pub(crate) fn marker_range(markers: (Int, Int)) -> PyResult<(u32, u32)> {
    Ok((
        markers.0.get("markers' minimum")?,
        markers.1.get("markers' maximum")?,
    ))
}

/// A Karel world: interior walls, markers per cell, the hero and its marker bag.
///
/// `rows` and `cols` count interior cells; the border walls are always there and are not in
/// `walls`. Row 0 is the top and North is up.
#[pyclass(module = "tracesynth._core", name = "World", frozen, eq, hash)]
#[derive(Clone, PartialEq, Eq, Hash)]
pub(crate) struct PyWorld {
    pub(crate) inner: World,
}

#[pymethods]
impl PyWorld {
    #[new]
    #[pyo3(signature = (rows, cols, *, walls=None, markers=None, hero=(Int::Value(0), Int::Value(0)), direction=Text::from("E"), bag=Int::Value(0)), text_signature = "(rows, cols, *, walls=None, markers=None, hero=(0, 0), direction='E', bag=0)")]
    fn new(
        rows: Int,
        cols: Int,
        walls: Option<&Bound<'_, PyAny>>,
        markers: Option<&Bound<'_, PyAny>>,
        hero: (Int, Int),
        direction: Text,
        bag: Int,
    ) -> PyResult<PyWorld> {
        let (rows, cols) = side_lengths(rows, cols)?;
        let hero = (
            hero.0.within("hero's row", 0..=rows - 1)?,
            hero.1.within("hero's column", 0..=cols - 1)?,
        );
        let (direction, bag) = (direction.get("direction")?, bag.get("bag")?);
        guard(|| {
            let empty = World::new(rows, cols).map_err(value_error)?;
            let walls = match walls {
                Some(w) => grid(w, rows, cols, "walls", 1)?
                    .into_iter()
                    .map(|v| v == 1)
                    .collect(),
                None => empty.walls().to_vec(),
            };
            let markers = match markers {
                Some(m) => grid(m, rows, cols, "markers", 255)?
                    .into_iter()
                    .map(|v| v as u8)
                    .collect(),
                None => empty.markers().to_vec(),
            };
            let dir = Direction::parse(direction).map_err(value_error)?;
            let inner = World::from_parts(rows, cols, walls, markers, hero, dir, bag)
                .map_err(value_error)?;
            Ok(PyWorld { inner })
        })
    }

    /// Reads the ASCII format (`#` wall, `.` empty, `o` one marker, `2`-`9`, `*` ten or more,
    /// `^ > v <` the hero, then optional `bag:` and `markers:` lines).
    #[staticmethod]
    fn from_ascii(text: Text) -> PyResult<PyWorld> {
        let text = text.get("text")?;
        guard(|| {
            World::from_ascii(text)
                .map(|inner| PyWorld { inner })
                .map_err(value_error)
        })
    }

    /// A seeded random world (interior size `rows x cols`); hero and markers never on walls.
    #[staticmethod]
    #[pyo3(signature = (rows=Int::Value(6), cols=Int::Value(6), wall_prob=0.1, markers=(Int::Value(1), Int::Value(5)), seed=Int::Value(0)), text_signature = "(rows=6, cols=6, wall_prob=0.1, markers=(1, 5), seed=0)")]
    fn random(
        rows: Int,
        cols: Int,
        wall_prob: f64,
        markers: (Int, Int),
        seed: Int,
    ) -> PyResult<PyWorld> {
        let (rows, cols) = side_lengths(rows, cols)?;
        let markers = marker_range(markers)?;
        let seed = seed.get("seed")?;
        guard(|| {
            let params = RandomWorld {
                rows,
                cols,
                wall_prob,
                markers,
            };
            World::random(&params, seed)
                .map(|inner| PyWorld { inner })
                .map_err(value_error)
        })
    }

    /// Reads the JSON form written by `to_json`.
    #[staticmethod]
    fn from_json(text: Text) -> PyResult<PyWorld> {
        let text = text.get("text")?;
        guard(|| {
            serde_json::from_str(text)
                .map(|inner| PyWorld { inner })
                .map_err(|e| PyValueError::new_err(format!("invalid world JSON: {e}")))
        })
    }

    /// The world as JSON (`rows`, `cols`, `walls`, `markers`, `hero`, `direction`, `bag`).
    fn to_json(&self) -> PyResult<String> {
        guard(|| {
            serde_json::to_string(&self.inner).map_err(|e| PyRuntimeError::new_err(e.to_string()))
        })
    }

    /// The world in the ASCII format; `World.from_ascii(w.to_ascii()) == w`.
    fn to_ascii(&self) -> String {
        self.inner.to_ascii()
    }

    /// The observation tensor, `uint8` of shape `(C, rows + 2, cols + 2)`: channels 0-15 in the
    /// LEAPS layout, plus channel 16 (the bag) when `semantics` has a finite bag.
    #[pyo3(signature = (semantics=Text::from("thesis")), text_signature = "($self, semantics='thesis')")]
    fn observation<'py>(
        &self,
        py: Python<'py>,
        semantics: Text,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let bag =
            self::semantics(semantics.get("semantics")?)?.bag == tracesynth_karel::BagRule::Finite;
        let shape = self.inner.observation_shape(bag);
        let flat = guard(|| Ok(self.inner.observation(bag)))?;
        flat.into_pyarray(py).reshape([shape.0, shape.1, shape.2])
    }

    /// The world an observation tensor shows: shape `(16 or 17, rows + 2, cols + 2)`, bool or
    /// integer, in the layout of `observation` or the LEAPS / `prog_policies` one (a
    /// `KarelEnvironment`'s `get_state()`), so `World.from_observation(w.observation()) == w`
    /// up to markers above 10 and a bag above 255. Errors name the cell that breaks the layout.
    #[staticmethod]
    fn from_observation(tensor: &Bound<'_, PyAny>) -> PyResult<PyWorld> {
        let kind: String = tensor.getattr("dtype")?.getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "b" | "i" | "u") {
            return Err(PyValueError::new_err(format!(
                "an observation is a bool or integer array; got dtype kind {kind:?}"
            )));
        }
        let numpy = tensor.py().import("numpy")?;
        if kind != "b" && tensor.getattr("size")?.extract::<usize>()? > 0 {
            let (low, high): (i64, i64) = (
                numpy.call_method1("min", (tensor,))?.extract()?,
                numpy.call_method1("max", (tensor,))?.extract()?,
            );
            if low < 0 || high > 255 {
                return Err(PyValueError::new_err(format!(
                    "an observation's values are 0..=255; got values from {low} to {high}"
                )));
            }
        }
        let array = numpy.call_method1("ascontiguousarray", (tensor, "uint8"))?;
        let array: PyReadonlyArray3<u8> = array.extract().map_err(|_| {
            PyValueError::new_err(
                "an observation has three dimensions: (channels, rows + 2, cols + 2)",
            )
        })?;
        let shape = array.shape();
        let shape = (shape[0], shape[1], shape[2]);
        let flat = array.as_slice()?;
        guard(|| {
            World::from_observation(flat, shape)
                .map(|inner| PyWorld { inner })
                .map_err(value_error)
        })
    }

    /// The same world with `bag` markers in the hero's bag.
    fn with_bag(&self, bag: Int) -> PyResult<PyWorld> {
        Ok(PyWorld {
            inner: self.inner.clone().with_bag(bag.get("bag")?),
        })
    }

    /// Interior rows.
    #[getter]
    fn rows(&self) -> usize {
        self.inner.rows()
    }

    /// Interior columns.
    #[getter]
    fn cols(&self) -> usize {
        self.inner.cols()
    }

    /// The hero's `(row, col)`.
    #[getter]
    fn hero(&self) -> (usize, usize) {
        self.inner.hero()
    }

    /// The hero's direction: `"N"`, `"E"`, `"S"` or `"W"`.
    #[getter]
    fn direction(&self) -> String {
        self.inner.direction().to_string()
    }

    /// Markers in the bag.
    #[getter]
    fn bag(&self) -> u32 {
        self.inner.bag()
    }

    /// Interior walls, a new `bool` array of shape `(rows, cols)`.
    #[getter]
    fn walls<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let w = &self.inner;
        let a = Array2::from_shape_vec((w.rows(), w.cols()), w.walls().to_vec())
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(a.into_pyarray(py))
    }

    /// Markers per interior cell, a new `uint8` array of shape `(rows, cols)`.
    #[getter]
    fn markers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u8>>> {
        let w = &self.inner;
        let a = Array2::from_shape_vec((w.rows(), w.cols()), w.markers().to_vec())
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(a.into_pyarray(py))
    }

    fn __str__(&self) -> String {
        self.inner.to_ascii()
    }

    fn __repr__(&self) -> String {
        format!("World.from_ascii({:?})", self.inner.to_ascii())
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        reduce_to::<PyWorld>(py, "from_json", (self.to_json()?,))
    }
}
