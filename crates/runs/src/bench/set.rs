//! `gaitlab bench --set`: the scheme against RK4 on every case of the benchmark set, its
//! figures and its body-contact verdicts (docs/simulator.md).

use std::fmt::Write as _;

use hexsim::{Integrator, Measures};
use rayon::prelude::*;
use serde::Serialize;

use gaittask::simulate;

use super::cases::{CORNER_REFERENCE, Case, cases_matching};
use super::walk::{rel_error, timed};

/// Sample period of the body-contact verdicts (s): the thesis's 1.25 Hz (Table 5-4).
const VERDICT_PERIOD_S: f64 = 0.8;

/// The target on the mean velocity's relative error (docs/simulator.md).
const VELOCITY_TARGET: f64 = 0.005;

/// The target on the mean and steady power's and the cost of transport's relative errors.
const POWER_TARGET: f64 = 0.02;

/// What the set compares of one episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figures {
    /// Mean forward velocity (m/s).
    pub mean_velocity: f64,
    /// Mean electrical power (W).
    pub mean_power: f64,
    /// Steady power over whole cycles (W).
    pub steady_power: Option<f64>,
    /// Steady cost of transport.
    pub cost_of_transport: Option<f64>,
    /// The 0.8 s sample intervals (the thesis's 1.25 Hz) in which the body touched.
    pub body_contact_samples: Vec<usize>,
    /// When the body first touched (s).
    pub first_body_contact_s: Option<f64>,
    /// The body's least clearance above the ground (m).
    pub min_body_clearance_m: f64,
    /// The largest leg tracking error (rad).
    pub max_tracking_error: f64,
    /// Integrator steps of the episode.
    pub steps: u64,
}

impl From<&Measures> for Figures {
    fn from(m: &Measures) -> Self {
        let mut samples: Vec<usize> = m
            .body_contact_spans_s
            .iter()
            .flat_map(|&[a, b]| (a / VERDICT_PERIOD_S) as usize..=((b / VERDICT_PERIOD_S) as usize))
            .collect();
        samples.dedup();
        Self {
            mean_velocity: m.mean_velocity,
            mean_power: m.mean_power,
            steady_power: m.steady_power,
            cost_of_transport: m.cost_of_transport,
            body_contact_samples: samples,
            first_body_contact_s: m.body_contact_spans_s.first().map(|s| s[0]),
            min_body_clearance_m: m.min_body_clearance,
            max_tracking_error: m.max_tracking_error,
            steps: m.steps,
        }
    }
}

/// One case's result.
#[derive(Debug, Serialize)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// The scheme's figures.
    pub scheme: Figures,
    /// The reference's figures.
    pub reference: Figures,
    /// The reference of this case (RK4 at the set's step over the case's divisor).
    pub reference_integrator: Integrator,
    /// |v − v_ref| / v_ref.
    pub velocity_rel_error: f64,
    /// |P − P_ref| / P_ref.
    pub power_rel_error: f64,
    /// The steady power's relative error.
    pub steady_power_rel_error: Option<f64>,
    /// The cost of transport's relative error.
    pub cost_of_transport_rel_error: Option<f64>,
    /// The reference at half its step, where the scheme's body-contact samples differ from
    /// the reference's or a figure misses its target: is the reference itself converged
    /// there?
    pub reference_half_step: Option<Figures>,
    /// |v_ref − v_ref/2| / v_ref/2: how far the reference's velocity moves when its step is
    /// halved (where the half step ran).
    pub reference_half_step_velocity_rel_error: Option<f64>,
    /// The same for the steady power (the mean power where an episode has no whole cycle).
    pub reference_half_step_power_rel_error: Option<f64>,
    /// The body-contact verdicts agree: the same samples, or, where the reference at half
    /// its step touches in other samples than at its own (the trajectory there is decided by
    /// numerical noise, docs/simulator.md), both touch.
    pub body_verdicts_equal: bool,
    /// Median wall time of one episode, one thread (s).
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
}

impl CaseResult {
    /// The reference's samples were not converged in its step (its half step differs).
    pub fn reference_unconverged(&self) -> bool {
        self.reference_half_step
            .as_ref()
            .is_some_and(|h| h.body_contact_samples != self.reference.body_contact_samples)
    }
}

/// What `gaitlab bench --set --json` prints.
#[derive(Debug, Serialize)]
pub struct SetReport {
    /// The scheme under test.
    pub integrator: Integrator,
    /// The reference integrator (a case judges with its step over the case's divisor).
    pub reference: Integrator,
    /// Every case's result.
    pub cases: Vec<CaseResult>,
    /// The largest velocity error.
    pub max_velocity_rel_error: f64,
    /// The largest power error (mean or steady).
    pub max_power_rel_error: f64,
    /// The largest cost-of-transport error.
    pub max_cost_of_transport_rel_error: f64,
    /// Whether every case's body-contact verdicts agree.
    pub body_verdicts_equal: bool,
}

/// Each case's reference at the set's step `dt_s`, in parallel.
fn references(cases: &[Case], dt_s: f64) -> anyhow::Result<Vec<Measures>> {
    cases
        .par_iter()
        .map(|c| {
            let reference = c.reference(dt_s);
            reference.validate()?;
            Ok(simulate(&c.config(reference)?, false)?.0.measures)
        })
        .collect()
}

/// Whether the velocity's error and the power's and cost of transport's (those an episode
/// has) are within their targets.
fn within_targets(velocity_rel_error: f64, power_rel_errors: [Option<f64>; 3]) -> bool {
    velocity_rel_error <= VELOCITY_TARGET
        && power_rel_errors
            .into_iter()
            .flatten()
            .all(|e| e <= POWER_TARGET)
}

/// The case's result from the scheme's measures `m` (median wall time `wall`) and the
/// reference's `r` (RK4 at `dt_s`); the reference at half its step runs only where the
/// body-contact samples differ or a figure misses its target.
fn case_result(
    case: &Case,
    (m, wall): (&Measures, f64),
    (r, dt_s): (&Measures, f64),
) -> anyhow::Result<CaseResult> {
    let both = |f: fn(&Measures) -> Option<f64>| f(m).zip(f(r)).map(|(x, y)| rel_error(x, y));
    let (scheme, reference) = (Figures::from(m), Figures::from(r));
    let same = scheme.body_contact_samples == reference.body_contact_samples;
    let velocity_rel_error = rel_error(m.mean_velocity, r.mean_velocity);
    let power_rel_error = rel_error(m.mean_power, r.mean_power);
    let steady_power_rel_error = both(|m| m.steady_power);
    let cost_of_transport_rel_error = both(|m| m.cost_of_transport);
    let within = within_targets(
        velocity_rel_error,
        [
            Some(power_rel_error),
            steady_power_rel_error,
            cost_of_transport_rel_error,
        ],
    );
    let reference_half_step = if same && within {
        None
    } else {
        let half = case.reference(dt_s / 2.0);
        Some(Figures::from(
            &simulate(&case.config(half)?, false)?.0.measures,
        ))
    };
    let mut result = CaseResult {
        case: case.clone(),
        reference_integrator: case.reference(dt_s),
        reference_half_step_velocity_rel_error: reference_half_step
            .as_ref()
            .map(|h| rel_error(r.mean_velocity, h.mean_velocity)),
        reference_half_step_power_rel_error: reference_half_step.as_ref().map(|h| {
            match (reference.steady_power, h.steady_power) {
                (Some(p), Some(p2)) => rel_error(p, p2),
                _ => rel_error(r.mean_power, h.mean_power),
            }
        }),
        velocity_rel_error,
        power_rel_error,
        steady_power_rel_error,
        cost_of_transport_rel_error,
        reference_half_step,
        body_verdicts_equal: same,
        scheme,
        reference,
        wall_time_s: wall,
        real_time_factor: m.duration_s / wall,
    };
    let touches = |f: &Figures| !f.body_contact_samples.is_empty();
    result.body_verdicts_equal |=
        result.reference_unconverged() && touches(&result.scheme) && touches(&result.reference);
    Ok(result)
}

/// The benchmark set's cases whose name contains `only` (none: all) with `integrator`
/// (`repeats` timed episodes a case) against RK4 at `reference_dt_s`.
pub(super) fn run_set(
    integrator: Integrator,
    repeats: usize,
    reference_dt_s: f64,
    only: Option<&str>,
) -> anyhow::Result<SetReport> {
    integrator.validate()?;
    let cases = cases_matching(only)?;
    // the references in parallel first, then the timed runs one at a time
    let refs = references(&cases, reference_dt_s)?;
    let mut results = Vec::with_capacity(cases.len());
    for (c, r) in cases.iter().zip(&refs) {
        let (wall, _, m) = timed(&c.config(integrator)?, repeats)?;
        results.push(case_result(c, (&m, wall), (r, reference_dt_s))?);
    }
    let max = |f: fn(&CaseResult) -> f64| results.iter().map(f).fold(0.0, f64::max);
    let report = SetReport {
        integrator,
        reference: Integrator::Rk4 {
            dt_s: reference_dt_s,
        },
        max_velocity_rel_error: max(|c| c.velocity_rel_error),
        max_power_rel_error: max(|c| {
            c.power_rel_error
                .max(c.steady_power_rel_error.unwrap_or(0.0))
        }),
        max_cost_of_transport_rel_error: max(|c| c.cost_of_transport_rel_error.unwrap_or(0.0)),
        body_verdicts_equal: results.iter().all(|c| c.body_verdicts_equal),
        cases: results,
    };
    Ok(report)
}

/// The set's report as text.
pub(super) fn table(report: &SetReport) -> anyhow::Result<String> {
    let mut out = String::new();
    writeln!(
        out,
        "benchmark set: {:?} against {:?} ({CORNER_REFERENCE}), 16 s each",
        report.integrator, report.reference
    )?;
    writeln!(
        out,
        "{:<24} {:>11} {:>9} {:>9} {:>9} {:>7} {:>7} {:>11} {:>8} {:>8} {:>8}",
        "case",
        "phi_l/phi_t",
        "v m/s",
        "dv %",
        "dP %",
        "dPss %",
        "dCoT %",
        "body",
        "ref/2 dv",
        "ref/2 dP",
        "x real"
    )?;
    for c in &report.cases {
        let pct = |x: Option<f64>| x.map_or("-".into(), |x| format!("{:.2}", 100.0 * x));
        let n = c.reference.body_contact_samples.len();
        let body = match (c.body_verdicts_equal, n) {
            (true, 0) => "none ok".to_string(),
            (true, _) if c.reference_unconverged() => {
                format!("{}/{n} noise", c.scheme.body_contact_samples.len())
            }
            (true, n) => format!("{n} ok"),
            (false, n) => format!("{}/{n} DIFF", c.scheme.body_contact_samples.len()),
        };
        writeln!(
            out,
            "{:<24} {:>5.2}/{:<5.3} {:>9.4} {:>9.3} {:>9.3} {:>7} {:>7} {:>11} {:>8} {:>8} {:>8.0}",
            c.case.name,
            c.case.phi_l,
            c.case.phi_t,
            c.scheme.mean_velocity,
            100.0 * c.velocity_rel_error,
            100.0 * c.power_rel_error,
            pct(c.steady_power_rel_error),
            pct(c.cost_of_transport_rel_error),
            body,
            pct(c.reference_half_step_velocity_rel_error),
            pct(c.reference_half_step_power_rel_error),
            c.real_time_factor
        )?;
    }
    writeln!(
        out,
        "largest errors: velocity {:.3}% (target < {}%), power {:.3}% (target < {}%), cost of transport {:.3}% (target < {}%); body-contact verdicts {} (\"noise\": both touch, in samples that the reference at half its step moves too; \"ref/2 dv\", \"ref/2 dP\": how far the reference's velocity and steady power move at half its step, where the verdicts differ or a figure misses)",
        100.0 * report.max_velocity_rel_error,
        100.0 * VELOCITY_TARGET,
        100.0 * report.max_power_rel_error,
        100.0 * POWER_TARGET,
        100.0 * report.max_cost_of_transport_rel_error,
        100.0 * POWER_TARGET,
        if report.body_verdicts_equal {
            "agree"
        } else {
            "DIFFER"
        }
    )?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_power_miss_alone_is_a_miss() {
        assert!(within_targets(0.004, [Some(0.01), Some(0.019), None]));
        assert!(!within_targets(0.006, [Some(0.01), Some(0.019), None]));
        assert!(!within_targets(0.004, [Some(0.01), Some(0.025), None]));
        assert!(!within_targets(0.004, [Some(0.01), None, Some(0.021)]));
        assert!(!within_targets(0.004, [Some(0.03), None, None]));
    }
}
