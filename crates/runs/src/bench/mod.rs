//! The benchmarks of `gaitlab bench` (docs/simulator.md), from a typed request: the thesis's
//! walk (speed, and accuracy against RK4), the benchmark set, its cases, the robust verdicts
//! on it, and the learning task's episodes. Each returns the text the command prints (a
//! table, or one JSON object with `json`).

mod cases;
mod set;
mod task;
mod verdicts;
mod walk;

use std::path::PathBuf;

use hexsim::Integrator;
use serde::Serialize;

pub use cases::{
    CONFIGS_DIR, Case, Ground, LEARNED, LearnedGaits, SET, all_cases, cases_matching, learned_cases,
};
pub use set::{CaseResult, Figures, SetReport};
pub use task::TaskBench;
pub use verdicts::{CaseVerdicts, Start, VerdictReport};
pub use walk::{Accuracy, BenchReport};

/// What to benchmark.
#[derive(Debug, Clone, PartialEq)]
pub enum BenchRequest {
    /// The thesis's walk with `integrator`: `repeats` timed episodes after the warm-up, and
    /// against RK4 at `reference_dt_s` (none: speed only).
    Walk {
        /// The scheme under test.
        integrator: Integrator,
        /// Timed repetitions after the warm-up.
        repeats: usize,
        /// The RK4 reference's step (s).
        reference_dt_s: Option<f64>,
    },
    /// Every case of the benchmark set (or those whose name contains `only`) with
    /// `integrator` against RK4 at `reference_dt_s`.
    Set {
        /// The scheme under test.
        integrator: Integrator,
        /// Timed repetitions after the warm-up.
        repeats: usize,
        /// The RK4 reference's step (s).
        reference_dt_s: f64,
        /// Only the cases whose name contains this.
        only: Option<String>,
    },
    /// The benchmark set's cases (or those whose name contains `only`), one a line
    /// (tab-separated).
    Cases {
        /// Only the cases whose name contains this.
        only: Option<String>,
    },
    /// The robust verdicts of `integrator` and of RK4 at `reference_dt_s` on every case (or
    /// those whose name contains `only`), from the nominal start and `starts` random ones
    /// (0..=100).
    Verdicts {
        /// The scheme under test.
        integrator: Integrator,
        /// Random starts per case, 0..=100.
        starts: u64,
        /// The RK4 reference's step (s).
        reference_dt_s: f64,
        /// Only the cases whose name contains this.
        only: Option<String>,
    },
    /// `episodes` episodes (1..=100000) of the learning task of the experiment
    /// configuration `config`.
    Task {
        /// The experiment configuration (TOML).
        config: PathBuf,
        /// Episodes, 1..=100000.
        episodes: usize,
    },
}

/// Runs the benchmark of `request`; what `gaitlab bench` prints (one JSON object with
/// `json`).
pub fn run(request: &BenchRequest, json: bool) -> anyhow::Result<String> {
    // each mode's report, printed as JSON or by its table
    fn print<R: Serialize>(
        report: R,
        json: bool,
        table: impl FnOnce(&R) -> anyhow::Result<String>,
    ) -> anyhow::Result<String> {
        match json {
            true => Ok(serde_json::to_string_pretty(&report)? + "\n"),
            false => table(&report),
        }
    }
    match request {
        BenchRequest::Walk {
            integrator,
            repeats,
            reference_dt_s,
        } => print(
            walk::walk(*integrator, *repeats, *reference_dt_s)?,
            json,
            |r| walk::table(r, *repeats),
        ),
        BenchRequest::Set {
            integrator,
            repeats,
            reference_dt_s,
            only,
        } => print(
            set::run_set(*integrator, *repeats, *reference_dt_s, only.as_deref())?,
            json,
            set::table,
        ),
        BenchRequest::Cases { only } => Ok(cases_matching(only.as_deref())?
            .iter()
            .map(|c| c.tsv() + "\n")
            .collect()),
        BenchRequest::Verdicts {
            integrator,
            starts,
            reference_dt_s,
            only,
        } => print(
            verdicts::run_verdicts(*integrator, *starts, *reference_dt_s, only.as_deref())?,
            json,
            verdicts::table,
        ),
        BenchRequest::Task { config, episodes } => {
            print(task::run_task(config, *episodes)?, json, |r| {
                Ok(task::table(r, config))
            })
        }
    }
}
