//! The learning task of `gaitlab experiment` (thesis Section 4-1: the Eq. 4-9 observation,
//! the action [φ_l, φ_t], the experiment's reward) as Python objects: [`Task`], one
//! environment, and [`VectorTask`], many stepped in parallel threads. The package's
//! `ZebroEnv` and `ZebroVectorEnv` (python/gaitlab/env.py) are their Gymnasium faces.

use std::path::PathBuf;

use enac::Environment;
use gaittask::experiment::{Compiled, ExperimentConfig};
use gaittask::task::{HexapodEnv, Starts, StepInfo, TaskError};
use nalgebra::DVector;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use rayon::prelude::*;

use crate::{SimulationError, source, to_py_err};

/// The configurations that come with the package, by registered name: Experiment 1's task
/// (flat ground, 1.25 Hz) and Experiment 2's (the varying ground, 3.75 Hz), as
/// configs/exp1-flat.toml and configs/exp2-rough.toml set them, and the files they name.
const BUILTINS: [(&str, &str, &str); 2] = [
    (
        "Zebro-v0",
        "exp1-flat.toml",
        include_str!("../../../configs/exp1-flat.toml"),
    ),
    (
        "ZebroRough-v0",
        "exp2-rough.toml",
        include_str!("../../../configs/exp2-rough.toml"),
    ),
];
const BUILTIN_FILES: [(&str, &str); 2] = [
    (
        "terrain/exp2-profile.csv",
        include_str!("../../../configs/terrain/exp2-profile.csv"),
    ),
    (
        "landscape/exp1-flat.json",
        include_str!("../../../configs/landscape/exp1-flat.json"),
    ),
];

/// The names the configurations that come with the package are registered as.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTINS.iter().map(|(name, _, _)| *name).collect()
}

/// The built-in configuration `name`'s file (`None`: no such name), its folder written
/// (once per code version, each file by a rename, so that processes may race) under the
/// temporary folder.
pub fn builtin_file(name: &str) -> std::io::Result<Option<PathBuf>> {
    let Some((_, file, _)) = BUILTINS.iter().find(|(n, _, _)| *n == name) else {
        return Ok(None);
    };
    let version: String = runs::code_version()
        .chars()
        .filter_map(|c| match c {
            ' ' => None,
            '(' | ')' => Some('-'),
            c if c.is_ascii_alphanumeric() || c == '.' || c == '-' => Some(c),
            _ => Some('_'),
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("gaitlab-configs-{version}"));
    let contents = BUILTINS
        .iter()
        .map(|(_, f, text)| (*f, *text))
        .chain(BUILTIN_FILES);
    for (relative, text) in contents {
        let path = dir.join(relative);
        if std::fs::read_to_string(&path).is_ok_and(|t| t == text) {
            continue;
        }
        let parent = path.parent().expect("a file in the folder");
        std::fs::create_dir_all(parent)?;
        let partial = parent.join(format!(
            ".{}.{}",
            std::process::id(),
            relative.replace('/', "_")
        ));
        std::fs::write(&partial, text)?;
        std::fs::rename(&partial, &path)?;
    }
    Ok(Some(dir.join(file)))
}

/// The experiment configuration at `path` (`None`: the thesis's defaults) with
/// `overrides_json`, checked as `gaitlab experiment` checks it.
fn load(path: Option<PathBuf>, overrides_json: &str) -> PyResult<ExperimentConfig> {
    let config =
        ExperimentConfig::from_source(&source(path, overrides_json)?).map_err(to_py_err)?;
    config.validate().map_err(to_py_err)?;
    Ok(config)
}

/// `n` environments of one configuration, sharing its model and terrain.
fn environments(
    config: Option<PathBuf>,
    overrides_json: &str,
    n: usize,
) -> PyResult<(Vec<HexapodEnv>, String)> {
    let config = load(config, overrides_json)?;
    if config.policy.timing.is_some() {
        return Err(PyValueError::new_err(
            "policy.timing: the Gymnasium environments act with [phi_l, phi_t]; run a configuration that learns the timing with gaitlab.run_experiment or the command line",
        ));
    }
    let compiled = Compiled::new(&config).map_err(to_py_err)?;
    let envs = (0..n)
        .map(|_| {
            compiled
                .env(Starts::Random)
                .map_err(|e| PyValueError::new_err(e.to_string()))
        })
        .collect::<PyResult<_>>()?;
    let text = toml::to_string_pretty(&config).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok((envs, text))
}

/// A step's outcome as the Python side takes it: observation, reward, terminated,
/// truncated, and the info (reward terms, velocity, power, body contact, the return so far)
/// as JSON.
type StepOut = (Vec<f64>, f64, bool, bool, String);

/// One environment and where its episode stands.
struct Slot {
    env: HexapodEnv,
    /// Samples left in the episode (0: reset first).
    remaining: usize,
    /// The last observation (what a forbidden action, which runs nothing, observes).
    observation: Vec<f64>,
    /// The sum of the episode's rewards so far and their count.
    reward_sum: f64,
    rewards: usize,
}

impl Slot {
    fn new(env: HexapodEnv) -> Self {
        Self {
            env,
            remaining: 0,
            observation: Vec::new(),
            reward_sum: 0.0,
            rewards: 0,
        }
    }

    fn reset(&mut self, seed: u64) -> Result<Vec<f64>, TaskError> {
        let obs = self.env.reset(seed)?;
        self.remaining = self.env.samples();
        self.observation = obs.as_slice().to_vec();
        (self.reward_sum, self.rewards) = (0.0, 0);
        Ok(self.observation.clone())
    }

    /// One sample under `action`. The experiments' rule on φ_t ≥ φ_l (they discard such a
    /// run): the action runs nothing, earns the reward's body-contact penalty and ends the
    /// episode (terminated), so that no agent is paid for the forbidden region.
    fn step(&mut self, action: [f64; 2]) -> PyResult<StepOut> {
        if self.remaining == 0 {
            return Err(PyRuntimeError::new_err(
                "step() outside an episode: call reset() first (the episode is over, or never began)",
            ));
        }
        let [phi_l, phi_t] = action;
        let (info, terminated, truncated) = if phi_t >= phi_l {
            self.remaining = 0;
            (self.forbidden(), true, false)
        } else {
            let t = self
                .env
                .step(&DVector::from_row_slice(&action))
                .map_err(task_error)?;
            self.remaining -= 1;
            self.observation = t.observation.as_slice().to_vec();
            (t.info, t.terminated, t.truncated)
        };
        self.reward_sum += info.reward;
        self.rewards += 1;
        let reward = info.reward;
        let info = self.info_json(&info)?;
        Ok((
            self.observation.clone(),
            reward,
            terminated,
            truncated,
            info,
        ))
    }

    /// The robot now, drawn as in the reports: RGB bytes, `height` rows of `width` pixels.
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let env = &self.env;
        let sim = env.simulator();
        let frame = py
            .detach(|| crate::render::frame(sim.model(), sim.terrain(), env.state(), width, height))
            .map_err(PyValueError::new_err)?;
        Ok(PyBytes::new(py, &frame))
    }

    /// The info of a forbidden action: nothing ran, so no velocity, power or contact.
    fn forbidden(&self) -> StepInfo {
        StepInfo {
            t_s: self.env.state().t,
            reward: self.env.settings().reward.penalty(),
            velocity_term: 0.0,
            power_term: 0.0,
            mean_velocity: 0.0,
            mean_power: 0.0,
            body_touched: false,
            constraint_violated: true,
        }
    }

    /// The step's info with `episode_return`, the thesis's return of the episode so far:
    /// the mean of its sample rewards (the average return, Eq. 3-6; what the experiments report).
    fn info_json(&self, info: &StepInfo) -> PyResult<String> {
        let mut value =
            serde_json::to_value(info).map_err(|e| PyValueError::new_err(e.to_string()))?;
        value["episode_return"] = (self.reward_sum / self.rewards as f64).into();
        Ok(value.to_string())
    }
}

/// A failed step: a non-finite action is the caller's (`ValueError`), the rest the
/// simulation's (`SimulationError`).
fn task_error(e: TaskError) -> PyErr {
    match e {
        TaskError::NonFiniteAction { .. } => PyValueError::new_err(e.to_string()),
        _ => SimulationError::new_err(e.to_string()),
    }
}

/// The learning task, one environment.
#[pyclass]
pub struct Task {
    slot: Slot,
    config_toml: String,
}

#[pymethods]
impl Task {
    /// The task of the experiment configuration at `config` (`None`: the thesis's
    /// defaults) with `overrides_json` over it.
    /// With `frame_rate` (frames per second, 1..=240), the states for the frames of a video
    /// at that rate are kept as the episode runs (`render_frames`).
    #[new]
    #[pyo3(signature = (config, overrides_json, frame_rate=None))]
    fn new(
        config: Option<PathBuf>,
        overrides_json: &str,
        frame_rate: Option<f64>,
    ) -> PyResult<Self> {
        let (mut envs, config_toml) = environments(config, overrides_json, 1)?;
        let mut env = envs.pop().expect("one environment");
        if let Some(fps) = frame_rate {
            if !(1.0..=240.0).contains(&fps) {
                return Err(PyValueError::new_err(format!(
                    "frame rate {fps}: expected 1..=240 frames per second"
                )));
            }
            env = env.filming(1.0 / fps);
        }
        Ok(Self {
            slot: Slot::new(env),
            config_toml,
        })
    }

    /// The resolved configuration, TOML text.
    fn config_toml(&self) -> &str {
        &self.config_toml
    }

    /// Samples (steps) per episode.
    fn samples(&self) -> usize {
        self.slot.env.samples()
    }

    /// Starts an episode from `seed`; the first observation.
    fn reset(&mut self, py: Python<'_>, seed: u64) -> PyResult<Vec<f64>> {
        let slot = &mut self.slot;
        py.detach(|| slot.reset(seed)).map_err(task_error)
    }

    /// One sample interval under `action` = [φ_l, φ_t].
    fn step(&mut self, py: Python<'_>, action: [f64; 2]) -> PyResult<StepOut> {
        let slot = &mut self.slot;
        py.detach(|| slot.step(action))
    }

    /// The robot now, drawn as in the reports: RGB bytes, `height` rows of `width` pixels.
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyBytes>> {
        self.slot.render(py, width, height)
    }

    /// The frames kept since the last call (with a frame rate), each drawn as `render` draws
    /// the robot now.
    fn render_frames<'py>(
        &mut self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Vec<Bound<'py, PyBytes>>> {
        let states = self.slot.env.take_frames();
        let sim = self.slot.env.simulator();
        let frames = py
            .detach(|| {
                states
                    .iter()
                    .map(|s| crate::render::frame(sim.model(), sim.terrain(), s, width, height))
                    .collect::<Result<Vec<_>, String>>()
            })
            .map_err(PyValueError::new_err)?;
        Ok(frames.iter().map(|f| PyBytes::new(py, f)).collect())
    }
}

/// `num_envs` copies of the task, stepped in parallel threads.
#[pyclass]
pub struct VectorTask {
    slots: Vec<Slot>,
    pool: rayon::ThreadPool,
    config_toml: String,
}

#[pymethods]
impl VectorTask {
    /// `num_envs` copies of the task of `config` with `overrides_json`, stepped on
    /// `threads` threads (`None`: one per core); results do not depend on it.
    #[new]
    #[pyo3(signature = (config, overrides_json, num_envs, threads=None))]
    fn new(
        config: Option<PathBuf>,
        overrides_json: &str,
        num_envs: usize,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if !(1..=4096).contains(&num_envs) {
            return Err(PyValueError::new_err(format!(
                "num_envs = {num_envs}: expected 1..=4096"
            )));
        }
        if let Some(t) = threads
            && !(1..=256).contains(&t)
        {
            return Err(PyValueError::new_err(format!(
                "threads = {t}: expected 1..=256"
            )));
        }
        let (envs, config_toml) = environments(config, overrides_json, num_envs)?;
        let mut pool = rayon::ThreadPoolBuilder::new();
        if let Some(t) = threads {
            pool = pool.num_threads(t);
        }
        Ok(Self {
            slots: envs.into_iter().map(Slot::new).collect(),
            pool: pool
                .build()
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
            config_toml,
        })
    }

    /// The resolved configuration, TOML text.
    fn config_toml(&self) -> &str {
        &self.config_toml
    }

    /// Copy `index` now, drawn as `Task.render` draws it.
    fn render<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let slot = self.slots.get(index).ok_or_else(|| {
            PyValueError::new_err(format!(
                "index {index}: expected a copy in 0..{}",
                self.slots.len()
            ))
        })?;
        slot.render(py, width, height)
    }

    /// Per copy, a seed to reset it with, or `None` to step it with its action; the
    /// outcomes in copy order (a reset copy: its first observation, reward 0, no ending,
    /// info `{}`).
    fn step(
        &mut self,
        py: Python<'_>,
        actions: Vec<[f64; 2]>,
        resets: Vec<Option<u64>>,
    ) -> PyResult<Vec<StepOut>> {
        let n = self.slots.len();
        if actions.len() != n || resets.len() != n {
            return Err(PyValueError::new_err(format!(
                "{} actions and {} resets for {n} environments",
                actions.len(),
                resets.len()
            )));
        }
        let advance = |(slot, (action, reset)): (&mut Slot, ([f64; 2], Option<u64>))| match reset {
            Some(seed) => slot
                .reset(seed)
                .map(|obs| (obs, 0.0, false, false, "{}".to_string()))
                .map_err(task_error),
            None => slot.step(action),
        };
        let (slots, pool) = (&mut self.slots, &self.pool);
        let work = actions.into_iter().zip(resets);
        let outcomes: Vec<PyResult<StepOut>> = py.detach(|| match pool.current_num_threads() {
            // one thread: on the caller's, without waking a worker for every step
            1 => slots.iter_mut().zip(work).map(advance).collect(),
            _ => pool.install(|| {
                slots
                    .par_iter_mut()
                    .zip(work.collect::<Vec<_>>())
                    .map(advance)
                    .collect()
            }),
        });
        outcomes
            .into_iter()
            .enumerate()
            .map(|(i, o)| {
                o.map_err(|e| {
                    let message = format!("environment {i}: {}", e.value(py));
                    match e.is_instance_of::<SimulationError>(py) {
                        true => SimulationError::new_err(message),
                        false => PyErr::from_type(e.get_type(py), message),
                    }
                })
            })
            .collect()
    }
}
