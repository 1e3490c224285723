//! `gaitlab bench --task CONFIG`: the learning task's episodes timed as the Python package's
//! benchmark steps them (crates/gaitlab-py/bench/bench_envs.py).

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::walk::WARM_UP;

/// What `gaitlab bench --task CONFIG --json` prints.
#[derive(Debug, Serialize)]
pub struct TaskBench {
    /// Episodes timed.
    pub episodes: usize,
    /// Steps (sample intervals) of all episodes.
    pub steps: usize,
    /// Simulated time of all episodes (s).
    pub simulated_s: f64,
    /// Their wall-clock time, one thread (s).
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Mean wall-clock time of one step (one sample interval) (µs).
    pub step_us: f64,
    /// Each episode's return, the sum of its rewards in step order (the Python benchmark
    /// checks that it ran the same episodes).
    pub returns: Vec<f64>,
}

/// Times `episodes` episodes of the task of the experiment configuration at `path`.
pub(super) fn run_task(path: &Path, episodes: usize) -> anyhow::Result<TaskBench> {
    use enac::Environment;
    anyhow::ensure!(
        (1..=100_000).contains(&episodes),
        "--episodes {episodes}: expected 1..=100000"
    );
    let config = gaittask::experiment::ExperimentConfig::load(path)?;
    config.validate()?;
    let mut env =
        gaittask::experiment::Compiled::new(&config)?.env(gaittask::task::Starts::Random)?;
    let p = &config.policy.initial;
    let action = nalgebra::DVector::from_vec(vec![p.phi_l, p.phi_t]);
    let mut episode = |seed: u64| -> anyhow::Result<(usize, f64)> {
        env.reset(seed)?;
        let (mut steps, mut reward) = (0, 0.0);
        loop {
            let t = env.step(&action)?;
            steps += 1;
            reward += t.reward;
            if t.terminated || t.truncated {
                return Ok((steps, reward));
            }
        }
    };
    for seed in 0..WARM_UP as u64 {
        episode(seed)?;
    }
    let started = Instant::now();
    let (mut steps, mut returns) = (0, Vec::with_capacity(episodes));
    for seed in 0..episodes as u64 {
        let (n, r) = episode(seed)?;
        steps += n;
        returns.push(r);
    }
    let wall = started.elapsed().as_secs_f64();
    let simulated = episodes as f64 * config.scenario.episode.duration_s;
    Ok(TaskBench {
        episodes,
        steps,
        simulated_s: simulated,
        wall_time_s: wall,
        real_time_factor: simulated / wall,
        step_us: 1e6 * wall / steps as f64,
        returns,
    })
}

/// The task bench's report as text, for the configuration at `path`.
pub(super) fn table(report: &TaskBench, path: &Path) -> String {
    format!(
        "task of {}: {} episodes, {} steps, {:.0} simulated s in {:.3} s: {:.0}x real time, {:.1} us per step (one thread)\n",
        path.display(),
        report.episodes,
        report.steps,
        report.simulated_s,
        report.wall_time_s,
        report.real_time_factor,
        report.step_us
    )
}
