//! Experiments (thesis Chapter 5): an [`ExperimentRequest`] (what `gaitlab experiment`'s
//! flags and Python's `run_experiment` keywords say) resolved into a folder ([`prepare`]),
//! its runs in parallel from their checkpoints ([`execute`]), what they leave in the folder
//! ([`write_results`]) and the summary next to the thesis's figures ([`summary_text`]).

mod cold;
mod pool;
mod prepare;
mod results;
mod summary;

use std::path::PathBuf;
use std::time::Instant;

use gaittask::experiment::{ExperimentConfig, Results, RunStatus, TimeSplit};
use indicatif::{ProgressBar, ProgressStyle};

pub use pool::run_pool;
pub use prepare::{prepare, resolve, set_up};
pub use results::write_results;
pub use summary::summary_text;

use crate::Written;
use crate::control::Control;
use crate::folder::RunFolder;

/// How long an experiment took.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elapsed {
    /// Wall time of its runs (s).
    pub wall_s: f64,
    /// Worker threads.
    pub jobs: usize,
    /// Where the runs' time went, summed over them; none where they ran elsewhere (Ray).
    pub split: Option<TimeSplit>,
}

/// What to run: a new experiment or the resume of one; every field but `config` optional
/// over the configuration's.
#[derive(Debug, Clone, Default)]
pub struct ExperimentRequest {
    /// The experiment's configuration (TOML).
    pub config: PathBuf,
    /// Tables merged over the file's (Python's keyword overrides).
    pub overrides: toml::Table,
    /// Independent runs [experiment.runs].
    pub runs: Option<usize>,
    /// Parameter updates per run [experiment.updates]; a resume with more extends the runs.
    pub updates: Option<usize>,
    /// Worker threads, 1..=256 (default: all cores); results do not depend on it.
    pub jobs: Option<usize>,
    /// Experiment seed [experiment.seed].
    pub seed: Option<u64>,
    /// Run folder (default: runs/<experiment.name>).
    pub out: Option<PathBuf>,
    /// Continue the interrupted experiment in `out` (its saved configuration is used).
    pub resume: bool,
    /// Another learner of the configuration, by kind ([`enac::LEARNER_KINDS`]).
    pub learner: Option<String>,
    /// The controller's options over the configuration's.
    pub control: Control,
}

/// Runs (or resumes) the experiment of `request` into its folder: everything but the report,
/// which the caller draws from the folder. The text is the summary next to the thesis's
/// figures.
pub fn run(request: &ExperimentRequest) -> anyhow::Result<Written> {
    if let Some(j) = request.jobs {
        anyhow::ensure!(
            (1..=256).contains(&j),
            "--jobs {j}: expected 1..=256 threads"
        );
    }
    let (config, folder, _lock) = prepare(request)?;
    let (results, elapsed) = execute(&config, &folder, request.jobs)?;
    let mut text = summary_text(&config, &folder, &results, &elapsed)?;
    let mut parts = Vec::new();
    if config
        .experiment
        .warm_start
        .as_ref()
        .is_some_and(|w| w.against_cold)
    {
        let (cold, dir) = cold::run_cold(&config, &folder, request.jobs)?;
        text.push_str(&cold::comparison_text(&results.summary, &cold.summary)?);
        parts.push(dir);
    }
    Ok(Written {
        text,
        folder: folder.path().to_path_buf(),
        parts,
    })
}

/// The experiment's size as the terminal and the summary say it: the runs, their updates
/// and the episode budget that may end a run before its updates (no update starts once it
/// is spent: `enac::Executor::max_episodes`).
pub fn size(config: &ExperimentConfig) -> String {
    let e = &config.experiment;
    let runs = match e.runs {
        1 => "1 run".to_string(),
        n => format!("{n} runs"),
    };
    match e.episode_budget {
        Some(budget) => format!(
            "{runs} x {} updates, a budget of {budget} learner episodes each",
            e.updates
        ),
        None => format!("{runs} x {} updates", e.updates),
    }
}

/// Runs the experiment `config` in the folder set up for it (or continues it from its
/// checkpoints), with a progress bar; writes results, tables, meta.json and the chosen runs'
/// episodes. Returns the results and how long the runs took.
pub fn execute(
    config: &ExperimentConfig,
    folder: &RunFolder,
    jobs: Option<usize>,
) -> anyhow::Result<(Results, Elapsed)> {
    // with an episode budget the bar counts the learner's episodes (the updates a budget
    // allows depend on the learner): as many as the updates allow, the budget at most
    let (per_run, unit) = match config.experiment.episode_budget {
        Some(_) => (config.learner_episodes_per_run(), "learner episodes"),
        None => (config.experiment.updates, "updates"),
    };
    let progress = ProgressBar::new((config.experiment.runs * per_run) as u64);
    progress.set_style(
        ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:30}}] {{pos}}/{{len}} {unit}, ETA {{eta}} | {{msg}}"
        ))
        .expect("valid template")
        .progress_chars("=> "),
    );
    let (episodes, simulated_s) = config.work();
    eprintln!(
        "experiment {}: {}, at most {episodes:.0} episodes with the evaluations ({:.1} simulated hours){}",
        config.experiment.name,
        size(config),
        simulated_s / 3600.0,
        match config.experiment.reference_check {
            true => ", then each run's reference check",
            false => "",
        }
    );
    let started = Instant::now();
    let (records, split) = run_pool(config, folder, jobs, &progress)?;
    progress.finish_and_clear();
    let elapsed = Elapsed {
        wall_s: started.elapsed().as_secs_f64(),
        jobs: jobs.unwrap_or_else(rayon::current_num_threads),
        split: Some(split),
    };
    let results = write_results(config, folder, records, &elapsed)?;
    Ok((results, elapsed))
}

/// The name of a run's status in tables and logs.
fn status_name(status: &RunStatus) -> &'static str {
    match status {
        RunStatus::Valid => "valid",
        RunStatus::Discarded { .. } => "discarded",
        RunStatus::Failed { .. } => "failed",
        RunStatus::InProgress => "in_progress",
    }
}
