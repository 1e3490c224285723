//! The run pool: an experiment's runs in parallel (rayon), each from its checkpoint where it
//! has one, checkpointed after every update, with a progress bar on a terminal and a line per
//! run in a log.

use std::sync::Mutex;

use anyhow::Context;
use gaittask::experiment::{
    ExperimentConfig, RunEvent, RunRecord, RunStatus, TimeSplit, UpdateSummary, run_one,
};
use indicatif::ProgressBar;
use rayon::prelude::*;

use super::prepare::load_checkpoint;
use super::status_name;
use crate::folder::{Layout, RunFolder};

/// Runs all runs of an experiment in parallel; returns the records in run order and where
/// the runs' time went, summed.
pub fn run_pool(
    config: &ExperimentConfig,
    folder: &RunFolder,
    jobs: Option<usize>,
    progress: &ProgressBar,
) -> anyhow::Result<(Vec<RunRecord>, TimeSplit)> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(j) = jobs {
        pool = pool.num_threads(j);
    }
    let pool = pool.build().context("thread pool")?;
    let dir = folder.path().to_path_buf();
    let episodes = Mutex::new(0usize);
    let runs: anyhow::Result<Vec<(RunRecord, TimeSplit)>> = pool.install(|| {
        (0..config.experiment.runs)
            .into_par_iter()
            .map(|r| {
                let checkpoint = load_checkpoint(config, &dir, r)?;
                let step = |u: &UpdateSummary| match config.experiment.episode_budget {
                    Some(_) => u.episodes as u64,
                    None => 1,
                };
                if let Some(c) = &checkpoint {
                    progress.inc(c.updates.iter().map(step).sum());
                }
                let mut written: anyhow::Result<()> = Ok(());
                let mut split = TimeSplit::default();
                let record = run_one(config, r, checkpoint, |event| match event {
                    RunEvent::Timing(t) => split = t,
                    RunEvent::ReferenceCheck { episodes } => {
                        let text = format!(
                            "run {r}: reference check, {episodes} episodes with the reference integrator"
                        );
                        match progress.is_hidden() {
                            true => eprintln!("{text}"),
                            false => progress.set_message(text),
                        }
                    }
                    RunEvent::Checkpoint(rec) => {
                        let json = serde_json::to_string(rec).expect("serializable");
                        if let Err(e) = folder.write(&Layout::checkpoint(r), json.as_bytes()) {
                            written = Err(e);
                        }
                        if let Some(u) = rec.updates.last()
                            && matches!(rec.status, RunStatus::InProgress)
                        {
                            let mut n = episodes.lock().expect("not poisoned");
                            *n += u.episodes;
                            progress.inc(step(u));
                            progress.set_message(format!(
                                "{} episodes, run {r} update {}: mean return {:.4}",
                                *n,
                                u.update + 1,
                                u.mean_return
                            ));
                        } else if progress.is_hidden() {
                            // not a terminal (a log, CI): a line per finished run instead of the bar
                            eprintln!(
                                "run {r} finished ({}): {} updates, {} episodes, deterministic return {:.4}",
                                status_name(&rec.status),
                                rec.updates.len(),
                                rec.episodes(),
                                rec.updates.last().map_or(f64::NAN, |u| u.deterministic_return)
                            );
                        }
                    }
                })?;
                written?;
                Ok((record, split))
            })
            .collect()
    });
    let (records, splits): (Vec<RunRecord>, Vec<TimeSplit>) = runs?.into_iter().unzip();
    Ok((records, splits.into_iter().sum()))
}
