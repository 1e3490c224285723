//! The thesis's figures for an experiment (`[thesis]`: Tables 5-4, 5-6 and the text of
//! Chapter 5, docs/learning.md) and the one table that sets ours beside them: the printed
//! summary and the report's table both read [`rows`].

use serde::{Deserialize, Serialize};

use crate::experiment::Summary;

/// The thesis's figures of an experiment, each optional (fields in alphabetical order, as
/// results.json has always listed them).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThesisFigures {
    /// The best run's improvement of the mean return (a fraction: 1.2 is +120%).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_improvement: Option<f64>,
    /// Learner episodes per run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub episodes_per_run: Option<f64>,
    /// The mean return after the last update.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_mean_return: Option<f64>,
    /// The mean return after the first update.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_mean_return: Option<f64>,
    /// The initial policy's return.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_return: Option<f64>,
    /// The initial gait's specific resistance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_specific_resistance: Option<f64>,
    /// The initial gait's velocity (m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_velocity: Option<f64>,
    /// The mean improvement of the mean return over the runs (a fraction).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_improvement: Option<f64>,
    /// Runs that ended valid (Table 5-4's 30 runs, Table 5-6's 5).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub valid_runs: Option<f64>,
}

impl ThesisFigures {
    /// Whether the configuration gives any of the thesis's figures.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// How a figure is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shown {
    /// A whole number (runs, episodes): compared without a percentage.
    Count,
    /// A value to four decimals (returns, velocities).
    Number,
    /// A change, as a signed percentage (improvements).
    Percent,
    /// A share, as a percentage.
    Share,
}

impl Shown {
    /// The value as shown; `-` for none.
    pub fn format(self, value: Option<f64>) -> String {
        match (self, value) {
            (_, None) => "-".into(),
            (Self::Count, Some(x)) => format!("{x:.0}"),
            (Self::Number, Some(x)) => format!("{x:.4}"),
            (Self::Percent, Some(x)) => format!("{:+.1}%", 100.0 * x),
            (Self::Share, Some(x)) => format!("{:.1}%", 100.0 * x),
        }
    }
}

/// One figure: ours beside the thesis's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// What it is.
    pub label: &'static str,
    /// gaitlab's figure.
    pub ours: Option<f64>,
    /// The thesis's, where it gives one.
    pub thesis: Option<f64>,
    /// How both are shown.
    pub shown: Shown,
}

impl Row {
    /// The relative difference from the thesis's figure, for figures that are not counts
    /// (a count of runs or episodes depends on how many were run, so it is not a result to
    /// compare in percent); `-` where either is missing.
    pub fn difference(&self) -> String {
        match (self.shown, self.ours, self.thesis) {
            (Shown::Count, ..) => "-".into(),
            (_, Some(a), Some(b)) if b != 0.0 => format!("{:+.1}%", 100.0 * (a - b) / b.abs()),
            _ => "-".into(),
        }
    }
}

/// The summary's figures beside the thesis's, in the order the report lists them.
pub fn rows(s: &Summary, t: &ThesisFigures) -> Vec<Row> {
    use Shown::{Count, Number, Percent};
    let count = |n: usize| Some(n as f64);
    let row = |label, ours, thesis, shown| Row {
        label,
        ours,
        thesis,
        shown,
    };
    let (first, last) = (
        s.mean_return.first().copied(),
        s.mean_return.last().copied(),
    );
    vec![
        row("runs in all", count(s.runs), None, Count),
        row("valid runs", count(s.valid), t.valid_runs, Count),
        row(
            "runs discarded (φ_t ≥ φ_l)",
            count(s.discarded),
            None,
            Count,
        ),
        row("runs failed (the simulation)", count(s.failed), None, Count),
        row(
            "initial return (deterministic)",
            s.initial_return,
            t.initial_return,
            Number,
        ),
        row(
            "initial velocity (m/s)",
            s.initial_velocity,
            t.initial_velocity,
            Number,
        ),
        row(
            "initial specific resistance",
            s.initial_specific_resistance,
            t.initial_specific_resistance,
            Number,
        ),
        row(
            "mean return after update 1",
            first,
            t.first_mean_return,
            Number,
        ),
        row(
            "mean return after the last update",
            last,
            t.final_mean_return,
            Number,
        ),
        row(
            "mean improvement",
            s.mean_improvement,
            t.mean_improvement,
            Percent,
        ),
        row(
            "best run's improvement",
            s.best_improvement,
            t.best_improvement,
            Percent,
        ),
        row(
            "episodes per run",
            Some(s.episodes_per_run),
            t.episodes_per_run,
            Count,
        ),
    ]
    .into_iter()
    .chain(beyond_rows(s))
    .collect()
}

/// The figures the thesis does not report: the handed-over policy and its share of the
/// optimum, the median and worst run, the reference check, the safeguard.
fn beyond_rows(s: &Summary) -> Vec<Row> {
    use Shown::{Count, Number, Share};
    let count = |n: usize| Some(n as f64);
    let row = |label, ours, shown| Row {
        label,
        ours,
        thesis: None,
        shown,
    };
    vec![
        row(
            "deterministic return after the last update",
            s.final_deterministic_return,
            Number,
        ),
        row(
            "share of the landscape's best feasible return",
            s.fraction_of_optimum,
            Share,
        ),
        row(
            "the median run's share of it",
            s.median_fraction_of_optimum,
            Share,
        ),
        row(
            "the worst run's share of it",
            s.worst_fraction_of_optimum,
            Share,
        ),
        row(
            "episodes until the thesis's final mean return",
            s.episodes_to_thesis_final,
            Count,
        ),
        row(
            "final policies holding at RK4 10 µs",
            count(s.reference_agreeing),
            Count,
        ),
        row(
            "... and from every random start",
            count(s.reference_robust),
            Count,
        ),
        row(
            "steps the safeguard rejected",
            count(s.rejected_steps),
            Count,
        ),
    ]
}

/// Where an experiment is not run as the thesis ran it (fewer runs, another budget), a
/// sentence saying so: its figures then are not the thesis's to compare.
pub fn scale_warning(s: &Summary, t: &ThesisFigures) -> Option<String> {
    if t.is_empty() {
        return None;
    }
    let runs = t
        .valid_runs
        .filter(|&v| (s.runs as f64) < v)
        .map(|v| format!("{} runs (the thesis: {v:.0} valid)", s.runs));
    let episodes = t
        .episodes_per_run
        .filter(|&e| (s.episodes_per_run - e).abs() > 0.5)
        .map(|e| {
            format!(
                "{:.0} episodes per run (the thesis: {e:.0})",
                s.episodes_per_run
            )
        });
    let differ: Vec<String> = runs.into_iter().chain(episodes).collect();
    (!differ.is_empty()).then(|| {
        format!(
            "this experiment ran {}: compare its figures with the thesis's with care",
            differ.join(" and ")
        )
    })
}
