//! The summary of an experiment's runs (thesis Section 5-2-2 and beyond: median and worst
//! run, episodes to shares of the optimum, the reference check's verdicts) and its results.

use crate::experiment::record::Evaluation;
use crate::experiment::record::ReferenceCheck;
use crate::experiment::record::RunRecord;
use crate::experiment::record::RunStatus;
use crate::experiment::record::UpdateSummary;

use hexsim::Integrator;
use serde::{Deserialize, Serialize};

use crate::share::{ShareReached, median};
use crate::thesis::ThesisFigures;

/// Mean and standard deviation of the returns after each update over the valid runs, and the
/// other figures of Section 5-2-2.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Summary {
    /// Runs in all.
    pub runs: usize,
    /// Runs that finished with φ_t < φ_l.
    pub valid: usize,
    /// Runs discarded for φ_t ≥ φ_l (Section 5-1).
    pub discarded: usize,
    /// Runs stopped by a failed simulation.
    pub failed: usize,
    /// Deterministic return of the initial policy from the nominal start (thesis Exp. 1:
    /// 0.2285); `null` without runs.
    pub initial_return: Option<f64>,
    /// Its mean velocity (m/s) and specific resistance.
    pub initial_velocity: Option<f64>,
    /// The initial policy's specific resistance (thesis Exp. 1: 3.63).
    pub initial_specific_resistance: Option<f64>,
    /// Mean over valid runs of each update's mean episode return (Figure 5-3).
    pub mean_return: Vec<f64>,
    /// Their standard deviation.
    pub std_return: Vec<f64>,
    /// Same for the deterministic returns after each update.
    pub mean_deterministic_return: Vec<f64>,
    /// (final − first) / first of the mean returns, over valid runs; `null` without any.
    pub mean_improvement: Option<f64>,
    /// The best valid run's relative improvement of its mean return, and its index.
    pub best_improvement: Option<f64>,
    /// The best run's index.
    pub best_run: Option<usize>,
    /// Mean episodes per valid run (the learner's; the deterministic evaluations apart).
    pub episodes_per_run: f64,
    /// Mean over valid runs of the deterministic return after the last update.
    pub final_deterministic_return: Option<f64>,
    /// Its improvement over the initial deterministic return.
    pub deterministic_improvement: Option<f64>,
    /// The landscape's best feasible constant policy's return, if one was given, and the
    /// share of it the valid runs' final deterministic returns reach on average.
    pub landscape_best_return: Option<f64>,
    /// The share of the landscape's best the final deterministic return reaches: final /
    /// best for a positive best, best / final for a negative one (a cost such as the cost of
    /// transport), so that 1 is the optimum and less is worse either way.
    pub fraction_of_optimum: Option<f64>,
    /// The same share, the median over the valid runs (beyond the thesis: the mean hides
    /// the runs that fail).
    #[serde(default)]
    pub median_fraction_of_optimum: Option<f64>,
    /// The worst valid run's share.
    #[serde(default)]
    pub worst_fraction_of_optimum: Option<f64>,
    /// The worst valid run.
    #[serde(default)]
    pub worst_run: Option<usize>,
    /// For each of [`SHARES`] of a positive landscape best: the learner episodes until a
    /// valid run's deterministic return first reached it (median over the valid runs).
    #[serde(default)]
    pub episodes_to_share: Vec<ShareReached>,
    /// Mean over the valid runs of the final policy's steady cost of transport, velocity
    /// (m/s) and steady power (W), and the same of the initial policy.
    #[serde(default)]
    pub final_cost_of_transport: Option<f64>,
    /// The final mean velocity (m/s).
    #[serde(default)]
    pub final_velocity: Option<f64>,
    /// The final steady power (W).
    #[serde(default)]
    pub final_steady_power: Option<f64>,
    /// The initial policy's steady cost of transport.
    #[serde(default)]
    pub initial_cost_of_transport: Option<f64>,
    /// The initial policy's steady power (W).
    #[serde(default)]
    pub initial_steady_power: Option<f64>,
    /// Learner episodes until a run's deterministic return first reached the thesis's final
    /// mean return (`thesis.final_mean_return`), mean over the valid runs that reached it,
    /// and how many did.
    pub episodes_to_thesis_final: Option<f64>,
    /// Valid runs that reached it.
    pub runs_reaching_thesis_final: usize,
    /// Steps the safeguard rejected, over all valid runs.
    pub rejected_steps: usize,
    /// Valid runs re-simulated with the reference integrator.
    pub reference_checked: usize,
    /// Those that hold from the nominal start: the return within 1% of the reference's,
    /// no body contact with the reference.
    pub reference_agreeing: usize,
    /// The largest relative return error from the nominal start.
    pub max_reference_return_error: Option<f64>,
    /// The reference integrator.
    #[serde(default)]
    pub reference_integrator: Option<Integrator>,
    /// Random starts per checked run.
    #[serde(default)]
    pub reference_starts: usize,
    /// Of all checked runs' random starts, those the reference judged (the others: the
    /// experiment's integrator, with the body clear by `experiment.reference_band_m`).
    #[serde(default)]
    pub reference_judged_starts: usize,
    /// Checked runs that hold from the nominal start and from every random start.
    #[serde(default)]
    pub reference_robust: usize,
    /// The least body clearance with the reference over every checked run and start (m).
    #[serde(default)]
    pub min_reference_clearance_m: Option<f64>,
    /// The largest spread of a checked run's reference returns over its starts,
    /// (max − min) / |nominal|.
    #[serde(default)]
    pub max_reference_return_spread: Option<f64>,
}

/// `results.json`: the summary, the thesis's figures and every run's record; the report
/// reads it back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// The experiment's name.
    pub experiment: String,
    /// The summary of the runs.
    pub summary: Summary,
    /// The thesis's figures for this experiment (from the configuration), for comparison.
    pub thesis: ThesisFigures,
    /// Every run's record.
    pub runs: Vec<RunRecord>,
}

/// What the summary compares the runs with: the thesis's final mean return and the
/// landscape's best feasible return.
#[derive(Debug, Clone, Copy, Default)]
pub struct Targets {
    /// The thesis's final mean return.
    pub thesis_final_return: Option<f64>,
    /// The landscape's best feasible return.
    pub landscape_best_return: Option<f64>,
}

/// The shares of the landscape's best whose first passing the summary counts.
pub const SHARES: [f64; 3] = [0.9, 0.95, 0.99];

/// The reference check's figures of the valid runs' `checks` (the rest of the summary left
/// at its defaults).
fn reference_summary(checks: &[&ReferenceCheck]) -> Summary {
    Summary {
        reference_checked: checks.len(),
        reference_agreeing: checks.iter().filter(|c| c.holds()).count(),
        max_reference_return_error: checks
            .iter()
            .map(|c| c.return_rel_error)
            .max_by(f64::total_cmp),
        reference_integrator: checks.first().map(|c| c.integrator),
        reference_starts: checks.iter().map(|c| c.starts.len()).max().unwrap_or(0),
        reference_judged_starts: checks
            .iter()
            .flat_map(|c| &c.starts)
            .filter(|s| s.by_reference)
            .count(),
        reference_robust: checks.iter().filter(|c| c.holds_robustly()).count(),
        min_reference_clearance_m: checks
            .iter()
            .map(|c| c.min_clearance_m())
            .min_by(f64::total_cmp),
        max_reference_return_spread: checks
            .iter()
            .map(|c| c.return_spread())
            .max_by(f64::total_cmp),
        ..Summary::default()
    }
}

/// Each valid run's deterministic return against its learner episodes, update by update.
fn episode_curves(valid: &[&RunRecord]) -> Vec<Vec<(f64, f64)>> {
    valid
        .iter()
        .map(|r| {
            let mut episodes = 0;
            r.updates
                .iter()
                .map(|u| {
                    episodes += u.episodes;
                    (episodes as f64, u.deterministic_return)
                })
                .collect()
        })
        .collect()
}

/// The learner episodes each valid run took until its deterministic return reached `goal`
/// (the runs that never did left out).
fn episodes_to(valid: &[&RunRecord], goal: f64) -> Vec<f64> {
    valid
        .iter()
        .filter_map(|r| {
            let mut episodes = 0;
            r.updates.iter().find_map(|u| {
                episodes += u.episodes;
                (u.deterministic_return >= goal).then_some(episodes as f64)
            })
        })
        .collect()
}

/// The mean and standard deviation of the valid runs' mean returns after each update, and
/// the mean of their deterministic returns (a run that the return criterion stopped early
/// keeps its last update's figures).
fn update_means(valid: &[&RunRecord]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let updates = valid.iter().map(|r| r.updates.len()).max().unwrap_or(0);
    let column = |u: usize, f: &dyn Fn(&UpdateSummary) -> f64| -> Vec<f64> {
        valid
            .iter()
            .filter_map(|r| r.updates.get(u).or(r.updates.last()))
            .map(f)
            .collect()
    };
    let (mut mean_return, mut std_return, mut mean_det) = (Vec::new(), Vec::new(), Vec::new());
    for u in 0..updates {
        let (m, s) = enac::mean_std(&column(u, &|x| x.mean_return));
        mean_return.push(m);
        std_return.push(s);
        mean_det.push(enac::mean_std(&column(u, &|x| x.deterministic_return)).0);
    }
    (mean_return, std_return, mean_det)
}

/// The relative change from `first` to `last`.
fn improvement(first: f64, last: f64) -> f64 {
    (last - first) / first.abs()
}

/// The valid run whose mean return improved most, and by how much.
fn best_improvement(valid: &[&RunRecord]) -> Option<(usize, f64)> {
    valid
        .iter()
        .filter(|r| !r.updates.is_empty())
        .map(|r| {
            (
                r.run,
                improvement(
                    r.updates[0].mean_return,
                    r.updates[r.updates.len() - 1].mean_return,
                ),
            )
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// A return's share of the landscape's best `b` (for a negative best, a cost, the inverse).
fn share_of((b, f): (f64, f64)) -> f64 {
    if b < 0.0 { b / f } else { f / b }
}

/// Each valid run's (index, share of the landscape's best return), worst first.
fn shares(valid: &[&RunRecord], best: Option<f64>) -> Vec<(usize, f64)> {
    let mut per_run: Vec<(usize, f64)> = best
        .map(|b| {
            valid
                .iter()
                .filter_map(|r| {
                    Some((r.run, share_of((b, r.updates.last()?.deterministic_return))))
                })
                .collect()
        })
        .unwrap_or_default();
    per_run.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    per_run
}

/// The summary of finished runs.
pub fn summarize(records: &[RunRecord], targets: Targets) -> Summary {
    let valid: Vec<&RunRecord> = records
        .iter()
        .filter(|r| matches!(r.status, RunStatus::Valid))
        .collect();
    let (mean_return, std_return, mean_det) = update_means(&valid);
    let mean_improvement = match (mean_return.first(), mean_return.last()) {
        (Some(&a), Some(&b)) => Some(improvement(a, b)),
        _ => None,
    };
    let best = best_improvement(&valid);
    let initial = records.first().map(|r| &r.initial);
    let initial_return = initial.map(|e| e.average_return);
    let final_det = mean_det.last().copied();
    let reached: Vec<f64> = targets
        .thesis_final_return
        .map(|goal| episodes_to(&valid, goal))
        .unwrap_or_default();
    // a mean over the valid runs' final evaluations, none if any lacks the figure
    let final_mean = |f: &dyn Fn(&Evaluation) -> Option<f64>| -> Option<f64> {
        let v: Option<Vec<f64>> = valid
            .iter()
            .map(|r| r.final_evaluation.as_ref().and_then(f))
            .collect();
        v.filter(|v| !v.is_empty())
            .map(|v| v.iter().sum::<f64>() / v.len() as f64)
    };
    let checks: Vec<&ReferenceCheck> = valid
        .iter()
        .filter_map(|r| r.reference_check.as_ref())
        .collect();
    let per_run = shares(&valid, targets.landscape_best_return);
    let curves = episode_curves(&valid);
    Summary {
        runs: records.len(),
        valid: valid.len(),
        discarded: records
            .iter()
            .filter(|r| matches!(r.status, RunStatus::Discarded { .. }))
            .count(),
        failed: records
            .iter()
            .filter(|r| matches!(r.status, RunStatus::Failed { .. }))
            .count(),
        initial_return,
        initial_velocity: initial.map(|e| e.mean_velocity),
        initial_specific_resistance: initial.and_then(|e| e.specific_resistance),
        mean_return,
        std_return,
        mean_deterministic_return: mean_det.clone(),
        mean_improvement,
        best_improvement: best.map(|b| b.1),
        best_run: best.map(|b| b.0),
        episodes_per_run: valid.iter().map(|r| r.episodes() as f64).sum::<f64>()
            / valid.len().max(1) as f64,
        final_deterministic_return: final_det,
        deterministic_improvement: initial_return
            .zip(final_det)
            .map(|(a, b)| improvement(a, b)),
        landscape_best_return: targets.landscape_best_return,
        fraction_of_optimum: targets.landscape_best_return.zip(final_det).map(share_of),
        median_fraction_of_optimum: median(&per_run.iter().map(|r| r.1).collect::<Vec<_>>()),
        worst_fraction_of_optimum: per_run.first().map(|r| r.1),
        worst_run: per_run.first().map(|r| r.0),
        episodes_to_share: targets
            .landscape_best_return
            .filter(|&b| b > 0.0)
            .map(|b| {
                SHARES
                    .iter()
                    .map(|&s| ShareReached::of(s, b, &curves))
                    .collect()
            })
            .unwrap_or_default(),
        final_cost_of_transport: final_mean(&|e| e.cost_of_transport),
        final_velocity: final_mean(&|e| Some(e.mean_velocity)),
        final_steady_power: final_mean(&|e| e.steady_power),
        initial_cost_of_transport: initial.and_then(|e| e.cost_of_transport),
        initial_steady_power: initial.and_then(|e| e.steady_power),
        episodes_to_thesis_final: (!reached.is_empty())
            .then(|| reached.iter().sum::<f64>() / reached.len() as f64),
        runs_reaching_thesis_final: reached.len(),
        rejected_steps: valid
            .iter()
            .flat_map(|r| &r.updates)
            .map(|u| u.rejected_steps)
            .sum(),
        ..reference_summary(&checks)
    }
}

/// The runs shown before and after optimisation (Section 5-2-2): the valid run whose final
/// mean return is closest to the mean over runs, and the best run.
pub fn chosen_runs(records: &[RunRecord], summary: &Summary) -> Vec<usize> {
    let Some(&mean) = summary.mean_return.last() else {
        return Vec::new();
    };
    let closest = records
        .iter()
        .filter(|r| matches!(r.status, RunStatus::Valid) && !r.updates.is_empty())
        .min_by(|a, b| {
            let d = |r: &RunRecord| (r.updates[r.updates.len() - 1].mean_return - mean).abs();
            d(a).total_cmp(&d(b))
        })
        .map(|r| r.run);
    let mut runs: Vec<usize> = closest.into_iter().chain(summary.best_run).collect();
    runs.dedup();
    runs
}
