//! `gaitlab bench` on the thesis's walk (16 s, flat ground, constant policy φ_l = 0.4,
//! φ_t = −0.4, tripod, τ_f = 0.6 s, τ_Δ = 0.2 s): the scheme's speed, and its accuracy
//! against RK4 (docs/simulator.md).

use std::fmt::Write as _;

use hexsim::{Integrator, Measures};
use serde::Serialize;

use gaittask::config::SimulateConfig;
use gaittask::simulate;

/// Untimed episodes before the timed ones (caches, page faults, frequency scaling).
pub(super) const WARM_UP: usize = 3;

/// The accuracy part of the benchmark.
#[derive(Debug, Serialize)]
pub struct Accuracy {
    /// The RK4 reference's step (s).
    pub reference_dt_s: f64,
    /// The reference's mean velocity (m/s).
    pub reference_mean_velocity: f64,
    /// The reference's mean power (W).
    pub reference_mean_power: f64,
    /// |v − v_ref| / v_ref.
    pub velocity_rel_error: f64,
    /// |P − P_ref| / P_ref.
    pub power_rel_error: f64,
    /// The reference episode's wall time (s).
    pub reference_wall_time_s: f64,
}

/// What `gaitlab bench --json` prints.
#[derive(Debug, Serialize)]
pub struct BenchReport {
    /// The scheme under test.
    pub integrator: Integrator,
    /// Simulated time of one episode (s).
    pub simulated_s: f64,
    /// Median wall-clock time of one episode, one thread (s).
    pub wall_time_s: f64,
    /// Best wall-clock time of one episode (s).
    pub best_wall_time_s: f64,
    /// Simulated seconds per wall-clock second (median).
    pub real_time_factor: f64,
    /// Integrator steps of the episode.
    pub steps: u64,
    /// Their sub-steps.
    pub substeps: u64,
    /// Mean forward velocity (m/s).
    pub mean_velocity: f64,
    /// Mean electrical power (W).
    pub mean_power: f64,
    /// Against RK4, where asked for.
    pub accuracy: Option<Accuracy>,
}

/// Median and best wall time of `repeats` episodes after the warm-up, and the last
/// episode's measures.
pub(super) fn timed(
    config: &SimulateConfig,
    repeats: usize,
) -> anyhow::Result<(f64, f64, Measures)> {
    anyhow::ensure!(repeats > 0, "--repeats must be at least 1");
    for _ in 0..WARM_UP {
        simulate(config, false)?;
    }
    let mut walls = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats {
        let (summary, _) = simulate(config, false)?;
        walls.push(summary.wall_time_s);
        last = Some(summary.measures);
    }
    walls.sort_by(f64::total_cmp);
    Ok((walls[walls.len() / 2], walls[0], last.expect("repeats > 0")))
}

/// The thesis walk with `integrator`: `repeats` timed episodes, and against RK4 at
/// `reference_dt_s` (none: speed only).
pub(super) fn walk(
    integrator: Integrator,
    repeats: usize,
    reference_dt_s: Option<f64>,
) -> anyhow::Result<BenchReport> {
    let config = SimulateConfig::default().with_integrator(integrator);
    config.scenario.integrator.validate()?;
    let (wall, best, s) = timed(&config, repeats)?;
    let accuracy = match reference_dt_s {
        None => None,
        Some(dt_s) => {
            let reference = config.clone().with_integrator(Integrator::Rk4 { dt_s });
            let (r, _) = simulate(&reference, false)?;
            Some(Accuracy {
                reference_dt_s: dt_s,
                reference_mean_velocity: r.measures.mean_velocity,
                reference_mean_power: r.measures.mean_power,
                velocity_rel_error: rel_error(s.mean_velocity, r.measures.mean_velocity),
                power_rel_error: rel_error(s.mean_power, r.measures.mean_power),
                reference_wall_time_s: r.wall_time_s,
            })
        }
    };
    Ok(BenchReport {
        integrator: config.scenario.integrator,
        simulated_s: s.duration_s,
        wall_time_s: wall,
        best_wall_time_s: best,
        real_time_factor: s.duration_s / wall,
        steps: s.steps,
        substeps: s.substeps,
        mean_velocity: s.mean_velocity,
        mean_power: s.mean_power,
        accuracy,
    })
}

/// The thesis walk's report as text (`repeats`: the timed episodes).
pub(super) fn table(report: &BenchReport, repeats: usize) -> anyhow::Result<String> {
    let mut out = String::new();
    writeln!(
        out,
        "thesis walk: {:.0} s simulated, {:?}",
        report.simulated_s, report.integrator
    )?;
    writeln!(
        out,
        "wall time        {:.2} ms median, {:.2} ms best of {} (one thread, after {WARM_UP} warm-up runs)",
        1e3 * report.wall_time_s,
        1e3 * report.best_wall_time_s,
        repeats
    )?;
    writeln!(
        out,
        "real-time factor {:.0}x   (target 2000x; Matlab/Simulink: about 0.5x)",
        report.real_time_factor
    )?;
    writeln!(
        out,
        "steps            {} ({} sub-steps)",
        report.steps, report.substeps
    )?;
    if let Some(a) = &report.accuracy {
        writeln!(
            out,
            "vs RK4 at {:.0e} s: mean velocity {:.5} vs {:.5} m/s ({:.3}% error, target < 0.5%)",
            a.reference_dt_s,
            report.mean_velocity,
            a.reference_mean_velocity,
            100.0 * a.velocity_rel_error
        )?;
        writeln!(
            out,
            "                 mean power {:.3} vs {:.3} W ({:.3}% error, target < 1%)",
            report.mean_power,
            a.reference_mean_power,
            100.0 * a.power_rel_error
        )?;
    }
    Ok(out)
}

/// |x − reference| / |reference|.
pub(super) fn rel_error(x: f64, reference: f64) -> f64 {
    ((x - reference) / reference).abs()
}
