//! gaitlab from Python (the extension module `gaitlab._gaitlab`; the package's Python half
//! is python/gaitlab, docs/python.md): the learning task of thesis Section 4-1 as stepping
//! objects, one (`env::Task`) or many in parallel (`env::VectorTask`), frames of the
//! robot, one episode of the simulator, gait schedules, max-plus algebra and the
//! experiments: typed functions over the `runs` crate (the command line's own services) and
//! the `report` crate. Rust runs without the GIL; the objects own their data (the model and
//! terrain shared by `Arc`).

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
        let (summary, record) = runs::simulate::simulate(&config, trajectory)?;
        Ok((
            serde_json::to_string(&summary)?,
            record.map(|r| (r.trajectory, r.events)),
        ))
    })
    .map_err(to_py_err)
}

/// The schedule of `gaitlab gait --json` for these settings, as JSON text.
#[pyfunction]
fn gait_schedule(
    gait: String,
    legs: usize,
    flight_time: f64,
    double_stance: f64,
    cycles: usize,
) -> PyResult<String> {
    let request = runs::schedule::GaitRequest {
        gait,
        legs,
        flight_time,
        double_stance,
        cycles,
    };
    let (_, report) = runs::schedule::report(&request).map_err(to_py_err)?;
    serde_json::to_string(&report).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// A max-plus operation (`star`, `eigen`, `mul`) on JSON matrices; its result as JSON text.
#[pyfunction]
fn maxplus_op(op: &str, matrices: Vec<String>) -> PyResult<String> {
    use runs::algebra::{eigen, mul, parse_matrix, star};
    let parsed = matrices
        .iter()
        .zip(["A", "B"])
        .map(|(text, name)| parse_matrix(name, text))
        .collect::<anyhow::Result<Vec<_>>>()
        .map_err(to_py_err)?;
    let value = match (op, parsed.as_slice()) {
        ("star", [a]) => star(a),
        ("eigen", [a]) => eigen(a),
        ("mul", [a, b]) => mul(a, b),
        _ => {
            return Err(PyValueError::new_err(format!(
                "maxplus {op:?} of {} matrices: expected star or eigen of one, mul of two",
                parsed.len()
            )));
        }
    };
    Ok(value.map_err(to_py_err)?.to_string())
}

/// An experiment's request from Python's keywords (those of `gaitlab.run_experiment`), the
/// one list of them: `experiment` runs it, `PreparedExperiment` sets its folder up.
#[pyclass(name = "ExperimentRequest", frozen)]
struct PyExperimentRequest(runs::experiment::ExperimentRequest);

#[pymethods]
impl PyExperimentRequest {
    #[new]
    #[pyo3(signature = (config, overrides_json, runs=None, updates=None, jobs=None, seed=None, out=None, learner=None, resume=false))]
    #[allow(clippy::too_many_arguments)] // the keywords of `run_experiment`, each optional
    fn new(
        config: PathBuf,
        overrides_json: &str,
        runs: Option<usize>,
        updates: Option<usize>,
        jobs: Option<usize>,
        seed: Option<u64>,
        out: Option<PathBuf>,
        learner: Option<String>,
        resume: bool,
    ) -> PyResult<Self> {
        Ok(Self(runs::experiment::ExperimentRequest {
            config,
            overrides: overrides(overrides_json)?,
            runs,
            updates,
            jobs,
            seed,
            out,
            resume,
            learner,
            control: runs::Control::default(),
        }))
    }
}

/// Runs (or resumes) an experiment as `gaitlab experiment` does, its report included; what
/// the command prints, and the run folder.
#[pyfunction]
fn experiment(py: Python<'_>, request: &PyExperimentRequest) -> PyResult<(String, PathBuf)> {
    py.detach(|| {
        let written = runs::experiment::run(&request.0)?;
        report::write_reports(&written, false)?;
        Ok((written.text, written.folder))
    })
    .map_err(to_py_err)
}

/// A new experiment's folder, set up for runs done elsewhere (the Ray runner): its portable
/// configuration goes to the workers, their records come back to `finish`.
#[pyclass]
struct PreparedExperiment {
    inner: Option<runs::portable::Prepared>,
    path: PathBuf,
}

#[pymethods]
impl PreparedExperiment {
    /// Sets up the folder of a new experiment as `experiment` would.
    #[new]
    fn new(py: Python<'_>, request: &PyExperimentRequest) -> PyResult<Self> {
        let request = &request.0;
        let inner = py
            .detach(|| runs::portable::prepare_experiment(request))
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

    /// Writes the runs' records (JSON, in run order) and everything after them, the report
    /// included; returns what `gaitlab experiment` prints. The folder's lock is released.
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
        py.detach(|| {
            let path = inner.path().to_path_buf();
            let text = inner.finish(&records, wall_s, jobs)?;
            report::write_report(&path, false)?;
            Ok(text)
        })
        .map_err(to_py_err)
    }
}

impl PreparedExperiment {
    fn prepared(&self) -> PyResult<&runs::portable::Prepared> {
        self.inner
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("the experiment is already finished"))
    }
}

/// Runs run `r` of a portable experiment configuration; its record as JSON text.
#[pyfunction]
fn run_portable(py: Python<'_>, portable: &str, r: usize) -> PyResult<String> {
    py.detach(|| runs::portable::run_portable(portable, r))
        .map_err(to_py_err)
}

/// The start seeds of the first `updates` episodes of Bayesian optimisation's run `run` in an
/// experiment of seed `seed` (for a peer given the same starts: bench/bench_peers.py).
#[pyfunction]
fn bayes_episode_seeds(seed: u64, run: usize, updates: usize) -> Vec<u64> {
    gaittask::experiment::bayes_episode_seeds(seed, run, updates)
}

/// The experiment configuration at `path` (`None`: the defaults) with `overrides_json`, as
/// `gaitlab experiment` would run it, checked as it is before the runs start: TOML text,
/// every default filled in (`gaitlab config CONFIG`).
#[pyfunction]
#[pyo3(signature = (path, overrides_json))]
fn resolved_config(path: Option<PathBuf>, overrides_json: &str) -> PyResult<String> {
    let config = runs::experiment::resolve(&source(path, overrides_json)?).map_err(to_py_err)?;
    toml::to_string_pretty(&config).map_err(|e| to_py_err(e.into()))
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
    m.add_function(wrap_pyfunction!(gait_schedule, m)?)?;
    m.add_function(wrap_pyfunction!(maxplus_op, m)?)?;
    m.add_function(wrap_pyfunction!(experiment, m)?)?;
    m.add_function(wrap_pyfunction!(run_portable, m)?)?;
    m.add_function(wrap_pyfunction!(bayes_episode_seeds, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_config, m)?)?;
    m.add_function(wrap_pyfunction!(resolved_config, m)?)?;
    m.add_class::<PyExperimentRequest>()?;
    m.add_class::<PreparedExperiment>()?;
    m.add_class::<env::Task>()?;
    m.add_class::<env::VectorTask>()?;
    m.add("STATE_NAMES", gaittask::task::STATE_NAMES.to_vec())?;
    m.add("STATE_UNITS", gaittask::task::STATE_UNITS.to_vec())?;
    m.add("CODE_VERSION", runs::code_version())?;
    m.add("BUILTIN_NAMES", env::builtin_names())?;
    Ok(())
}
