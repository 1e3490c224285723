//! What `gaitlab experiment` prints: what the runs reached first (the policy handed over, its
//! share of the best feasible return, the median and the worst run, the reference check),
//! then the steady gait, then the figures beside the thesis's.

use std::fmt::Write as _;

use enac::LearnerConfig;
use gaittask::experiment::{
    ExperimentConfig, REFERENCE_RETURN_TOLERANCE, Results, RunStatus, Summary,
};
use gaittask::share::median;
use gaittask::thesis::{ThesisFigures, scale_warning};

use super::Elapsed;
use crate::folder::{Layout, RunFolder};

/// A figure to four decimals, `n/a` for none.
fn number(v: Option<f64>) -> String {
    v.map_or("n/a".to_string(), |x| format!("{x:.4}"))
}

/// A change as a signed percentage, `n/a` for none.
fn percent(v: Option<f64>) -> String {
    v.map_or("n/a".to_string(), |x| format!("{:+.1}%", 100.0 * x))
}

/// What `gaitlab experiment` prints: the summary next to the thesis's figures.
pub fn summary_text(
    config: &ExperimentConfig,
    folder: &RunFolder,
    results: &Results,
    elapsed: &Elapsed,
) -> anyhow::Result<String> {
    let mut out = String::new();
    let s = &results.summary;
    writeln!(
        out,
        "experiment {} in {}: {}, {:.0} s",
        config.experiment.name,
        folder.path().display(),
        super::size(config),
        elapsed.wall_s
    )?;
    writeln!(
        out,
        "runs               {} valid, {} discarded (phi_t >= phi_l), {} failed",
        s.valid, s.discarded, s.failed
    )?;
    outcome_lines(&mut out, s, config.experiment.best_return.is_some())?;
    timing_lines(&mut out, results)?;
    reference_lines(&mut out, s, config.experiment.reference_band_m)?;
    time_lines(&mut out, elapsed)?;
    gait_lines(&mut out, s)?;
    thesis_lines(&mut out, s, &config.thesis)?;
    if let Some(note) = exploration_note(config, s) {
        writeln!(out, "note               {note}")?;
    }
    writeln!(
        out,
        "report             {}",
        folder.path().join(Layout::REPORT).display()
    )?;
    Ok(out)
}

/// Where Bayesian optimisation's final exploitation (`learner.exploit_from`) never began
/// (e.g. `--updates` below it), the runs' last episodes explored: the mean return is theirs,
/// not the handed-over policy's, which a reader would otherwise take it for.
fn exploration_note(config: &ExperimentConfig, s: &Summary) -> Option<String> {
    let LearnerConfig::Bayes(b) = &config.learner else {
        return None;
    };
    let from = b.exploit_from?;
    (from as f64 >= s.episodes_per_run).then(|| {
        format!(
            "the learner's final exploitation (learner.exploit_from = {from}) begins after the {:.0} episodes a run ran: their last episodes explore, so the mean return is the exploring episodes'; the policy handed over is `deterministic`'s",
            s.episodes_per_run
        )
    })
}

/// The policy handed over and how close the runs came to the best feasible return (a
/// landscape's, or the configuration's `best_return` where `known`).
fn outcome_lines(out: &mut String, s: &Summary, known: bool) -> std::fmt::Result {
    writeln!(
        out,
        "deterministic      {} -> {} ({}), the policy itself from the nominal start",
        number(s.initial_return),
        number(s.final_deterministic_return),
        percent(s.deterministic_improvement)
    )?;
    if let (Some(best), Some(f)) = (s.landscape_best_return, s.fraction_of_optimum) {
        let (label, what) = match known {
            true => (
                "best known        ",
                "experiment.best_return, from a long search",
            ),
            false => ("landscape optimum ", "best feasible constant policy"),
        };
        writeln!(
            out,
            "{label} {best:.4} ({what}); the runs reach {:.1}% of it",
            100.0 * f
        )?;
    }
    share_lines(out, s)
}

/// The learned timing of the valid runs' handed-over policies, where the policy learns it.
fn timing_lines(out: &mut String, results: &Results) -> std::fmt::Result {
    let timings: Vec<[f64; 2]> = results
        .runs
        .iter()
        .filter(|r| r.status == RunStatus::Valid)
        .filter_map(|r| r.final_evaluation.as_ref().and_then(|e| e.timing))
        .collect();
    let median_of = |i: usize| {
        let mut v: Vec<f64> = timings.iter().map(|t| t[i]).collect();
        v.sort_by(f64::total_cmp);
        median(&v)
    };
    let (Some(f), Some(d)) = (median_of(0), median_of(1)) else {
        return Ok(());
    };
    writeln!(
        out,
        "learned timing     tau_f {f:.3} s, tau_Delta {d:.3} s (the medians over the valid runs' handed-over policies)"
    )
}

/// The reference check's verdicts (`band_m`: the clearance above which a random start is
/// judged by the experiment's integrator).
fn reference_lines(out: &mut String, s: &Summary, band_m: f64) -> std::fmt::Result {
    if s.reference_checked == 0 {
        return Ok(());
    }
    let integrator = s
        .reference_integrator
        .map_or_else(|| "the reference".into(), integrator_name);
    writeln!(
        out,
        "reference check    {} of {} final policies hold with {integrator} from the nominal start (return within {:.0}%, no body contact; largest return error {:.3}%)",
        s.reference_agreeing,
        s.reference_checked,
        100.0 * REFERENCE_RETURN_TOLERANCE,
        100.0 * s.max_reference_return_error.unwrap_or(0.0)
    )?;
    if s.reference_starts > 0 {
        let starts = s.reference_starts * s.reference_checked;
        let judged = match s.reference_judged_starts == starts {
            true => format!("every start judged with {integrator}"),
            false => format!(
                "{} of the {starts} starts judged with {integrator}, the others by the experiment's integrator, the body {:.1} mm or more clear",
                s.reference_judged_starts,
                1e3 * band_m
            ),
        };
        writeln!(
            out,
            "                   {} of {} hold from it and from each of {} random starts ({judged}); least body clearance {}, return spread over the starts up to {:.2}%",
            s.reference_robust,
            s.reference_checked,
            s.reference_starts,
            s.min_reference_clearance_m
                .map_or("n/a".into(), |c| format!("{:.1} mm", 1e3 * c)),
            100.0 * s.max_reference_return_spread.unwrap_or(0.0)
        )?;
    }
    Ok(())
}

/// Where the runs' time went.
fn time_lines(out: &mut String, e: &Elapsed) -> std::fmt::Result {
    let Some(t) = e.split else {
        return Ok(());
    };
    let total = t.total_s();
    let part = |s: f64| {
        format!(
            "{s:.0} s ({:.0}%)",
            100.0 * s / total.max(f64::MIN_POSITIVE)
        )
    };
    writeln!(
        out,
        "time               {:.0} s wall on {} threads; of the runs' {total:.0} thread-seconds: simulation {}, the learner's own work {}, verification {}, checkpoints {}",
        e.wall_s,
        e.jobs,
        part(t.simulation_s),
        part(t.learner_s),
        part(t.verification_s),
        part(t.checkpoint_s)
    )
}

/// The steady gait before and after, and the safeguard's rejected steps.
fn gait_lines(out: &mut String, s: &Summary) -> std::fmt::Result {
    if let (Some(a), Some(b)) = (s.initial_cost_of_transport, s.final_cost_of_transport) {
        writeln!(
            out,
            "steady gait        cost of transport {a:.3} -> {b:.3}, velocity {} -> {} m/s, steady power {} -> {} W",
            number(s.initial_velocity),
            number(s.final_velocity),
            s.initial_steady_power
                .map_or("n/a".into(), |p| format!("{p:.1}")),
            s.final_steady_power
                .map_or("n/a".into(), |p| format!("{p:.1}"))
        )?;
    }
    if s.rejected_steps > 0 {
        writeln!(
            out,
            "safeguard          {} steps rejected and retried shorter",
            s.rejected_steps
        )?;
    }
    Ok(())
}

/// The figures the thesis reports, each beside its own, and a warning where this experiment
/// is not run at the thesis's scale.
fn thesis_lines(out: &mut String, s: &Summary, t: &ThesisFigures) -> std::fmt::Result {
    let thesis = |v: Option<f64>| v.map_or(String::new(), |v| format!("   (thesis: {v})"));
    let change = |v: Option<f64>| {
        v.map_or(String::new(), |v| {
            format!("   (thesis: {:+.0}%)", 100.0 * v)
        })
    };
    writeln!(
        out,
        "initial return     {} (deterministic; velocity {} m/s){}",
        number(s.initial_return),
        number(s.initial_velocity),
        thesis(t.initial_return)
    )?;
    if let (Some(first), Some(last)) = (s.mean_return.first(), s.mean_return.last()) {
        writeln!(
            out,
            "mean return        {first:.4} after update 1 -> {last:.4} after update {}{}",
            s.mean_return.len(),
            thesis(t.final_mean_return)
        )?;
    }
    writeln!(
        out,
        "mean improvement   {}{}",
        percent(s.mean_improvement),
        change(t.mean_improvement)
    )?;
    let best = s.best_run.map_or("n/a (no valid run)".into(), |r| {
        format!("{} (run {r})", percent(s.best_improvement))
    });
    writeln!(
        out,
        "best run           {best}{}",
        change(t.best_improvement)
    )?;
    writeln!(
        out,
        "episodes per run   {:.0}{}",
        s.episodes_per_run,
        thesis(t.episodes_per_run)
    )?;
    if let Some(goal) = t.final_mean_return {
        match s.episodes_to_thesis_final {
            Some(e) => writeln!(
                out,
                "thesis's final     {goal} passed after {e:.0} episodes on average ({} of {} valid runs)",
                s.runs_reaching_thesis_final, s.valid
            )?,
            None => writeln!(out, "thesis's final     {goal} not reached by any run")?,
        }
    }
    if let Some(warning) = scale_warning(s, t) {
        writeln!(out, "note               {warning}")?;
    }
    Ok(())
}

/// The median and worst run's share of the optimum, and the episodes to 90/95/99% of it.
fn share_lines(out: &mut String, s: &Summary) -> std::fmt::Result {
    if let (Some(m), Some(w), Some(run)) = (
        s.median_fraction_of_optimum,
        s.worst_fraction_of_optimum,
        s.worst_run,
    ) {
        writeln!(
            out,
            "median, worst run  {:.1}%, {:.1}% (run {run}) of the optimum",
            100.0 * m,
            100.0 * w
        )?;
    }
    if !s.episodes_to_share.is_empty() {
        writeln!(
            out,
            "episodes to share  {} (median episodes, runs reaching it)",
            shares_text(s)
        )?;
    }
    Ok(())
}

/// The episodes to each share of the optimum: `90%: 12.5 (30/30), 95%: …`.
pub(super) fn shares_text(s: &Summary) -> String {
    let shares: Vec<String> = s
        .episodes_to_share
        .iter()
        .map(|r| format!("{:.0}%: {}", 100.0 * r.share, r.text(s.valid)))
        .collect();
    shares.join(", ")
}

/// An integrator as the summary names it: "RK4 at 10 us", "the adaptive scheme at 1.5e-5".
fn integrator_name(i: hexsim::Integrator) -> String {
    match i {
        hexsim::Integrator::Rk4 { dt_s } => {
            format!("RK4 at {:.3} us", 1e6 * dt_s).replace(".000 us", " us")
        }
        hexsim::Integrator::LinearlyImplicit { dt_s } => {
            format!("the linearly-implicit step of {:.3} ms", 1e3 * dt_s)
        }
        hexsim::Integrator::Adaptive { tolerance, .. } => {
            format!("the adaptive scheme at tolerance {tolerance:e}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_lines_say_which_starts_the_reference_judged() {
        let text = |judged: usize, band_m: f64| {
            let s = Summary {
                reference_checked: 2,
                reference_starts: 10,
                reference_judged_starts: judged,
                ..Summary::default()
            };
            let mut out = String::new();
            reference_lines(&mut out, &s, band_m).unwrap();
            out
        };
        let banded = text(3, 0.008);
        assert!(
            banded.contains("3 of the 20 starts judged with the reference, the others by the experiment's integrator, the body 8.0 mm or more clear"),
            "{banded}"
        );
        let every = text(20, f64::INFINITY);
        assert!(
            every.contains("(every start judged with the reference)"),
            "{every}"
        );
        assert!(!every.contains("inf"), "{every}");
    }

    #[test]
    fn a_run_cut_before_the_final_exploitation_says_its_mean_return_explores() {
        let mut config = ExperimentConfig::default();
        let mut bayes = enac::BayesConfig {
            exploit_from: Some(50),
            ..Default::default()
        };
        config.learner = LearnerConfig::Bayes(bayes.clone());
        let ran = |episodes: f64| Summary {
            episodes_per_run: episodes,
            ..Summary::default()
        };
        let note = exploration_note(&config, &ran(20.0)).expect("cut before episode 50");
        assert!(note.contains("learner.exploit_from = 50"), "{note}");
        assert!(note.contains("after the 20 episodes"), "{note}");
        assert_eq!(exploration_note(&config, &ran(60.0)), None);
        bayes.exploit_from = None;
        config.learner = LearnerConfig::Bayes(bayes);
        assert_eq!(exploration_note(&config, &ran(20.0)), None);
        config.learner = LearnerConfig::default_of("cmaes").unwrap();
        assert_eq!(exploration_note(&config, &ran(20.0)), None);
    }

    #[test]
    fn the_size_names_the_episode_budget_that_may_end_a_run_early() {
        let mut config = ExperimentConfig::default();
        config.experiment.runs = 2;
        config.experiment.updates = 60;
        assert_eq!(super::super::size(&config), "2 runs x 60 updates");
        config.experiment.episode_budget = Some(60);
        assert_eq!(
            super::super::size(&config),
            "2 runs x 60 updates, a budget of 60 learner episodes each"
        );
        config.experiment.runs = 1;
        assert!(super::super::size(&config).starts_with("1 run x 60 updates"));
    }
}
