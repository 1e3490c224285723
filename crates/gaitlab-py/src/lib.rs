//! gaitlab from Python (the extension module `gaitlab._gaitlab`; the package's Python half
//! is python/gaitlab, docs/python.md): the learning task of thesis Section 4-1 as stepping
//! objects, one ([`env::Task`]) or many in parallel ([`env::VectorTask`]), frames of the
//! robot, one episode of the simulator, and the command line's commands and experiments
//! (`gaitlab::frontend`). Rust runs without the GIL; the objects own their data (the model
//! and terrain shared by `Arc`).

use std::path::PathBuf;

use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

mod env;
mod render;

create_exception!(
    _gaitlab,
    SimulationError,
    PyRuntimeError,
    "The simulation blew up or could not go on (the message says when and why)."
);

/// A Python exception with the command line's message: `OSError` where a file could not be
/// read or written, `ValueError` otherwise (a bad configuration or argument).
fn to_py_err(e: anyhow::Error) -> PyErr {
    let message = format!("{e:#}").trim_end().to_string();
    if e.chain().any(|c| c.is::<std::io::Error>()) {
        PyOSError::new_err(message)
    } else {
        PyValueError::new_err(message)
    }
}

/// Configuration overrides, JSON text of tables over the file's (the Python keyword
/// arguments), as TOML.
fn overrides(json: &str) -> PyResult<toml::Table> {
    let value: serde_json::Value = serde_json::from_str(json)
        .map_err(|e| PyValueError::new_err(format!("configuration overrides: {e}")))?;
    toml::Table::try_from(value).map_err(|e| {
        PyValueError::new_err(format!(
            "configuration overrides: {e} (expected tables of numbers, strings, booleans and lists; None has no TOML value)"
        ))
    })
}

/// The configuration source: the TOML file at `path` (`None`: the defaults, paths relative
/// to the working folder), with `overrides_json` merged in.
fn source(path: Option<PathBuf>, overrides_json: &str) -> PyResult<gaittask::config::ConfigSource> {
    let source = match path {
        Some(p) => gaittask::config::ConfigSource::file(&p).map_err(to_py_err)?,
        None => gaittask::config::ConfigSource::text("", "the defaults", std::path::Path::new("."))
            .map_err(to_py_err)?,
    };
    Ok(source.with_overrides(overrides(overrides_json)?))
}

/// One episode of `gaitlab simulate`'s configuration at `path` (`None`: the thesis's walk)
/// with `overrides_json`: the summary as JSON (the command's `--json`) and, with
/// `trajectory`, the trajectory and the events as CSV text.
#[pyfunction]
fn simulate(
    py: Python<'_>,
    path: Option<PathBuf>,
    overrides_json: &str,
    trajectory: bool,
) -> PyResult<(String, Option<(String, String)>)> {
    let config = gaittask::config::SimulateConfig::from_source(&source(path, overrides_json)?)
        .map_err(to_py_err)?;
    py.detach(|| {
        let (summary, record) = gaitlab::frontend::simulate(&config, trajectory)?;
        Ok((
            serde_json::to_string(&summary)?,
            record.map(|r| (r.trajectory, r.events)),
        ))
    })
    .map_err(to_py_err)
}

/// Runs `gaitlab WORDS…` and returns what it prints.
#[pyfunction]
fn run_command(py: Python<'_>, words: Vec<String>) -> PyResult<String> {
    py.detach(|| gaitlab::frontend::run_command(&words))
        .map_err(to_py_err)
}

/// Runs `gaitlab experiment WORDS…` with `overrides_json` over the configuration; what it
/// prints, and the run folder.
#[pyfunction]
fn experiment(
    py: Python<'_>,
    words: Vec<String>,
    overrides_json: &str,
) -> PyResult<(String, PathBuf)> {
    let overrides = overrides(overrides_json)?;
    py.detach(|| gaitlab::frontend::experiment(&words, overrides))
        .map_err(to_py_err)
}

/// A new experiment's folder, set up for runs done elsewhere (the Ray runner): its portable
/// configuration goes to the workers, their records come back to `finish`.
#[pyclass]
struct PreparedExperiment {
    inner: Option<gaitlab::frontend::Prepared>,
    path: PathBuf,
}

#[pymethods]
impl PreparedExperiment {
    /// Sets up the folder of `gaitlab experiment WORDS…` with `overrides_json`.
    #[new]
    fn new(py: Python<'_>, words: Vec<String>, overrides_json: &str) -> PyResult<Self> {
        let overrides = overrides(overrides_json)?;
        let inner = py
            .detach(|| gaitlab::frontend::prepare_experiment(&words, overrides))
            .map_err(to_py_err)?;
        Ok(Self {
            path: inner.path().to_path_buf(),
            inner: Some(inner),
        })
    }

    /// The number of runs.
    fn runs(&self) -> PyResult<usize> {
        Ok(self.prepared()?.runs())
    }

    /// The run folder.
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// The configuration the workers run, as JSON text.
    fn portable(&self) -> PyResult<String> {
        self.prepared()?.portable().map_err(to_py_err)
    }

    /// Writes the runs' records (JSON, in run order) and everything after them; returns what
    /// `gaitlab experiment` prints. The folder's lock is released.
    fn finish(
        &mut self,
        py: Python<'_>,
        records: Vec<String>,
        wall_s: f64,
        jobs: usize,
    ) -> PyResult<String> {
        let inner = self
            .inner
            .take()
            .ok_or_else(|| PyRuntimeError::new_err("the experiment is already finished"))?;
        py.detach(|| inner.finish(&records, wall_s, jobs))
            .map_err(to_py_err)
    }
}

impl PreparedExperiment {
    fn prepared(&self) -> PyResult<&gaitlab::frontend::Prepared> {
        self.inner
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("the experiment is already finished"))
    }
}

/// Runs run `r` of a portable experiment configuration; its record as JSON text.
#[pyfunction]
fn run_portable(py: Python<'_>, portable: &str, r: usize) -> PyResult<String> {
    py.detach(|| gaitlab::frontend::run_portable(portable, r))
        .map_err(to_py_err)
}

/// The file of the configuration registered as `name` (`Zebro-v0`, `ZebroRough-v0`), or
/// `None`.
#[pyfunction]
fn builtin_config(name: &str) -> PyResult<Option<PathBuf>> {
    env::builtin_file(name).map_err(|e| to_py_err(e.into()))
}

/// The extension module.
#[pymodule]
fn _gaitlab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(run_command, m)?)?;
    m.add_function(wrap_pyfunction!(experiment, m)?)?;
    m.add_function(wrap_pyfunction!(run_portable, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_config, m)?)?;
    m.add_class::<PreparedExperiment>()?;
    m.add_class::<env::Task>()?;
    m.add_class::<env::VectorTask>()?;
    m.add("STATE_NAMES", gaittask::task::STATE_NAMES.to_vec())?;
    m.add("STATE_UNITS", gaittask::task::STATE_UNITS.to_vec())?;
    m.add("CODE_VERSION", gaitlab::frontend::code_version())?;
    Ok(())
}
