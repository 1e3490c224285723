//! Learning experiments (thesis Chapter 5): independent runs of a learner (the thesis's eNAC,
//! or any of `enac`'s; the main job's is Bayesian optimisation) on the hexapod task, each a
//! series of parameter updates, with per-update records, validity checks, checkpoints and
//! the summary statistics of Section 5-2-2.
//!
//! Hierarchy (Section 5-2-1, footnote 7): episode → parameter update → run → experiment.
//! Every random draw comes from seeds derived from the experiment seed and the run, update and
//! episode indices, so results are the same whatever the number of threads and whether a
//! run was interrupted and resumed.
//!
//! One file per part: `config` and its [`Compiled`] form (`compiled`), the run's `record`,
//! `evaluate` (deterministic evaluations), `run`, the `reference` check, the `summary`, the
//! `timing`, a `warm` start's prior.

mod compiled;
mod config;
mod evaluate;
mod record;
mod reference;
mod run;
mod summary;
mod timing;
mod warm;

pub use enac::{LearnerConfig, LearnerRecord};

pub use compiled::Compiled;
pub use config::*;
pub use evaluate::*;
pub use record::*;
pub use reference::*;
pub use run::*;
pub use summary::*;
pub use timing::TimeSplit;
pub use warm::prior_samples;

#[cfg(test)]
mod tests {
    use super::*;
    use enac::PolicyParams;

    fn evaluation(average_return: f64) -> Evaluation {
        Evaluation {
            average_return,
            mean_velocity: 2.0 * average_return,
            mean_power: 100.0,
            steady_power: Some(90.0),
            specific_resistance: Some(3.0),
            cost_of_transport: Some(2.5),
            body_touched: false,
            min_body_clearance_m: 0.05,
            constraint_violations: 0,
            actions: Vec::new(),
            timing: None,
        }
    }

    /// A run whose updates have these mean returns (the deterministic ones 0.01 higher),
    /// 10 episodes each.
    fn run(r: usize, status: RunStatus, returns: &[f64]) -> RunRecord {
        RunRecord {
            run: r,
            seed: r as u64,
            status,
            initial: evaluation(0.2),
            final_evaluation: None,
            updates: returns
                .iter()
                .enumerate()
                .map(|(u, &m)| UpdateSummary {
                    update: u,
                    episode_returns: vec![m; 10],
                    mean_return: m,
                    deterministic_return: m + 0.01,
                    deterministic_velocity: 0.0,
                    episodes: 10,
                    angle_deg: None,
                    converged: true,
                    weights: vec![0.4, -0.4],
                    sigma: vec![0.1, 0.1],
                    rejected_steps: u,
                })
                .collect(),
            learner: Vec::new(),
            policy: PolicyParams {
                weights: vec![0.4, -0.4],
                sigma: vec![0.1, 0.1],
            },
            reference_check: None,
            stopped_by_return_criterion: false,
        }
    }

    #[test]
    fn the_summary_counts_only_valid_runs() {
        let records = [
            run(0, RunStatus::Valid, &[0.2, 0.3]),
            run(1, RunStatus::Valid, &[0.2, 0.5]),
            run(
                2,
                RunStatus::Failed {
                    error: "blew up".into(),
                },
                &[0.9],
            ),
        ];
        let s = summarize(
            &records,
            Targets {
                thesis_final_return: Some(0.3),
                landscape_best_return: Some(0.82),
            },
        );
        assert_eq!((s.runs, s.valid, s.failed, s.discarded), (3, 2, 1, 0));
        assert_eq!(s.mean_return, vec![0.2, 0.4]);
        assert!((s.std_return[1] - 0.02f64.sqrt()).abs() < 1e-15);
        assert!((s.mean_improvement.unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(s.best_run, Some(1));
        assert!((s.best_improvement.unwrap() - 1.5).abs() < 1e-12);
        assert_eq!(s.episodes_per_run, 20.0);
        assert!((s.final_deterministic_return.unwrap() - 0.41).abs() < 1e-12);
        assert!((s.fraction_of_optimum.unwrap() - 0.5).abs() < 1e-12);
        // the worst run ends at 0.31 of 0.82, the median of two at 0.41
        assert_eq!(s.worst_run, Some(0));
        assert!((s.worst_fraction_of_optimum.unwrap() - 0.31 / 0.82).abs() < 1e-12);
        assert!((s.median_fraction_of_optimum.unwrap() - 0.41 / 0.82).abs() < 1e-12);
        // neither reaches 90% of 0.82: the median is "never", no run counted
        let shares: Vec<(f64, Option<f64>, usize)> = s
            .episodes_to_share
            .iter()
            .map(|r| (r.share, r.median, r.runs))
            .collect();
        assert_eq!(shares, [(0.9, None, 0), (0.95, None, 0), (0.99, None, 0)]);
        // run 0 reaches 0.3 (deterministic 0.31) after 20 episodes, run 1 too
        assert_eq!(s.episodes_to_thesis_final, Some(20.0));
        assert_eq!(s.runs_reaching_thesis_final, 2);
        assert_eq!(
            s.rejected_steps, 2,
            "one in the second update of each valid run"
        );
        assert_eq!(s.initial_return, Some(0.2));
    }

    #[test]
    fn a_run_stopped_early_keeps_its_last_returns_in_the_means() {
        let mut short = run(1, RunStatus::Valid, &[0.3]);
        short.stopped_by_return_criterion = true;
        let records = [run(0, RunStatus::Valid, &[0.2, 0.4, 0.6]), short];
        let s = summarize(&records, Targets::default());
        assert_eq!(s.mean_return.len(), 3);
        assert!((s.mean_return[0] - 0.25).abs() < 1e-12);
        assert!((s.mean_return[2] - 0.45).abs() < 1e-12);
        assert_eq!(s.episodes_per_run, 20.0);
    }

    #[test]
    fn a_summary_without_valid_runs_has_no_figures_instead_of_nan() {
        let failed = RunStatus::Failed {
            error: "blew up".into(),
        };
        let s = summarize(&[run(0, failed, &[0.2])], Targets::default());
        assert_eq!((s.runs, s.valid), (1, 0));
        assert!(s.mean_return.is_empty());
        assert_eq!(s.mean_improvement, None);
        assert_eq!(s.best_improvement, None);
        assert_eq!(s.final_deterministic_return, None);
        assert_eq!(s.deterministic_improvement, None);
        assert_eq!(s.episodes_per_run, 0.0);
        let none = summarize(&[], Targets::default());
        assert_eq!((none.initial_return, none.initial_velocity), (None, None));
    }
}
