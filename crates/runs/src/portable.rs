//! An experiment split into its independent runs, so that a cluster runner (the Python
//! package's Ray runner, crates/gaitlab-py/python/gaitlab/ray.py) can run each elsewhere and
//! the folder still ends as `gaitlab experiment` leaves it: the same preparation, the same
//! run, the same results (docs/python.md).

use std::fs::File;
use std::path::Path;

use anyhow::Context;
use gaittask::experiment::{ExperimentConfig, RunRecord, run_one};

use crate::experiment::{Elapsed, ExperimentRequest, prepare, summary_text, write_results};
use crate::folder::{Layout, RunFolder};

/// An experiment's folder set up as `gaitlab experiment` sets it up (its lock held until
/// [`Prepared::finish`]), waiting for the records of its runs.
pub struct Prepared {
    config: ExperimentConfig,
    folder: RunFolder,
    _lock: File,
}

/// Sets up the new experiment of `request`; a resume is refused (each run is given whole to
/// a worker).
pub fn prepare_experiment(request: &ExperimentRequest) -> anyhow::Result<Prepared> {
    anyhow::ensure!(
        !request.resume,
        "--resume: the distributed runner starts new experiments only; resume with `gaitlab experiment --resume`"
    );
    let (config, folder, lock) = prepare(request)?;
    Ok(Prepared {
        config,
        folder,
        _lock: lock,
    })
}

impl Prepared {
    /// The number of independent runs.
    pub fn runs(&self) -> usize {
        self.config.experiment.runs
    }

    /// The run folder.
    pub fn path(&self) -> &Path {
        self.folder.path()
    }

    /// The configuration for [`run_portable`], as JSON text (a profile ground in it inline,
    /// as loaded).
    pub fn portable(&self) -> anyhow::Result<String> {
        Ok(serde_json::to_string(&self.config)?)
    }

    /// Writes each run's record (JSON, in run order) as its checkpoint, then everything
    /// `gaitlab experiment` writes after its runs but the report (the caller's); returns
    /// what it prints. The folder's lock is released.
    pub fn finish(self, records: &[String], wall_s: f64, jobs: usize) -> anyhow::Result<String> {
        anyhow::ensure!(
            records.len() == self.runs(),
            "{} records for an experiment of {} runs",
            records.len(),
            self.runs()
        );
        let mut parsed = Vec::with_capacity(records.len());
        for (r, text) in records.iter().enumerate() {
            let record: RunRecord =
                serde_json::from_str(text).with_context(|| format!("the record of run {r}"))?;
            anyhow::ensure!(
                record.run == r && record.seed == self.config.run_seed(r),
                "record {r} is of run {} with seed {}: expected run {r} with seed {}",
                record.run,
                record.seed,
                self.config.run_seed(r)
            );
            self.folder.write(&Layout::checkpoint(r), text.as_bytes())?;
            parsed.push(record);
        }
        let elapsed = Elapsed {
            wall_s,
            jobs,
            split: None,
        };
        let results = write_results(&self.config, &self.folder, parsed, &elapsed)?;
        summary_text(&self.config, &self.folder, &results, &elapsed)
    }
}

/// Runs run `r` of a [`Prepared::portable`] configuration, anywhere; its record as JSON.
pub fn run_portable(portable: &str, r: usize) -> anyhow::Result<String> {
    let config: ExperimentConfig =
        serde_json::from_str(portable).context("the portable configuration")?;
    anyhow::ensure!(
        r < config.experiment.runs,
        "run {r}: the experiment has {} runs",
        config.experiment.runs
    );
    let record = run_one(&config, r, None, |_| {})?;
    Ok(serde_json::to_string(&record)?)
}
