//! What `gaitlab experiment` prints: the summary next to the thesis's figures.

use std::fmt::Write as _;

use gaittask::experiment::{ExperimentConfig, REFERENCE_RETURN_TOLERANCE, Results, Summary};

use crate::folder::{Layout, RunFolder};

/// What `gaitlab experiment` prints: the summary next to the thesis's figures.
pub fn summary_text(
    config: &ExperimentConfig,
    folder: &RunFolder,
    results: &Results,
    wall: f64,
) -> anyhow::Result<String> {
    let mut out = String::new();
    let s = &results.summary;
    let number = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{x:.4}"));
    let percent = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{:+.1}%", 100.0 * x));
    writeln!(
        out,
        "experiment {} in {}: {} runs x {} updates, {:.0} s",
        config.experiment.name,
        folder.path().display(),
        s.runs,
        config.experiment.updates,
        wall
    )?;
    writeln!(
        out,
        "runs               {} valid, {} discarded (phi_t >= phi_l), {} failed",
        s.valid, s.discarded, s.failed
    )?;
    let thesis = |k: &str| {
        config.thesis.get(k).map_or(String::new(), |v| {
            if k.contains("improvement") {
                format!("   (thesis: {:+.0}%)", 100.0 * v)
            } else {
                format!("   (thesis: {v})")
            }
        })
    };
    writeln!(
        out,
        "initial return     {} (deterministic; velocity {} m/s){}",
        number(s.initial_return),
        number(s.initial_velocity),
        thesis("initial_return")
    )?;
    if let (Some(first), Some(last)) = (s.mean_return.first(), s.mean_return.last()) {
        writeln!(
            out,
            "mean return        {first:.4} after update 1 -> {last:.4} after update {}{}",
            s.mean_return.len(),
            thesis("final_mean_return")
        )?;
    }
    writeln!(
        out,
        "mean improvement   {}{}",
        percent(s.mean_improvement),
        thesis("mean_improvement")
    )?;
    writeln!(
        out,
        "best run           {}{}",
        s.best_run.map_or("n/a (no valid run)".into(), |r| format!(
            "{} (run {r})",
            percent(s.best_improvement)
        )),
        thesis("best_improvement")
    )?;
    writeln!(
        out,
        "deterministic      {} -> {} ({}), the policy itself from the nominal start",
        number(s.initial_return),
        number(s.final_deterministic_return),
        percent(s.deterministic_improvement)
    )?;
    if let (Some(best), Some(f)) = (s.landscape_best_return, s.fraction_of_optimum) {
        writeln!(
            out,
            "landscape optimum  {best:.4} (best feasible constant policy); the runs reach {:.1}% of it",
            100.0 * f
        )?;
    }
    share_lines(&mut out, s)?;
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
    writeln!(
        out,
        "episodes per run   {:.0}{}",
        s.episodes_per_run,
        thesis("episodes_per_run")
    )?;
    if let Some(goal) = config.thesis.get("final_mean_return") {
        match s.episodes_to_thesis_final {
            Some(e) => writeln!(
                out,
                "thesis's final     {goal} passed after {e:.0} episodes on average ({} of {} valid runs)",
                s.runs_reaching_thesis_final, s.valid
            )?,
            None => writeln!(out, "thesis's final     {goal} not reached by any run")?,
        }
    }
    if s.rejected_steps > 0 {
        writeln!(
            out,
            "safeguard          {} steps rejected and retried shorter",
            s.rejected_steps
        )?;
    }
    if s.reference_checked > 0 {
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
            writeln!(
                out,
                "                   {} of {} hold from it and from each of {} random starts ({} of the {} starts judged with {integrator}, the others by the experiment's integrator, the body {:.1} mm or more clear); least body clearance {}, return spread over the starts up to {:.2}%",
                s.reference_robust,
                s.reference_checked,
                s.reference_starts,
                s.reference_judged_starts,
                s.reference_starts * s.reference_checked,
                1e3 * config.experiment.reference_band_m,
                s.min_reference_clearance_m
                    .map_or("n/a".into(), |c| format!("{:.1} mm", 1e3 * c)),
                100.0 * s.max_reference_return_spread.unwrap_or(0.0)
            )?;
        }
    }
    writeln!(
        out,
        "report             {}",
        folder.path().join(Layout::REPORT).display()
    )?;
    Ok(out)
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
        let shares: Vec<String> = s
            .episodes_to_share
            .iter()
            .map(|r| format!("{:.0}%: {}", 100.0 * r.share, r.text(s.valid)))
            .collect();
        writeln!(
            out,
            "episodes to share  {} (median episodes, runs reaching it)",
            shares.join(", ")
        )?;
    }
    Ok(())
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
