//! `gaitlab bench`: speed and accuracy of the simulator on the thesis's walk (16 s, flat
//! ground, constant policy φ_l = 0.4, φ_t = −0.4, tripod, τ_f = 0.6 s, τ_Δ = 0.2 s).

use std::fmt::Write as _;

use clap::Args;
use hexsim::Integrator;
use serde::Serialize;

use crate::commands::simulate::simulate;
use crate::config::SimulateConfig;

/// Untimed episodes before the timed ones (caches, page faults, frequency scaling).
const WARM_UP: usize = 3;

/// Arguments of `gaitlab bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Timed repetitions of the episode (the median and the best are reported), after three
    /// untimed warm-up runs.
    #[arg(long, default_value_t = 21)]
    pub repeats: usize,
    /// Step of the RK4 reference solution (s).
    #[arg(long, default_value_t = 1e-5)]
    pub reference_dt: f64,
    /// Skip the (slow, a few seconds) RK4 reference and report speed only.
    #[arg(long)]
    pub no_reference: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The accuracy part of the benchmark.
#[derive(Debug, Serialize)]
pub struct Accuracy {
    pub reference_dt_s: f64,
    pub reference_mean_velocity: f64,
    pub reference_mean_power: f64,
    /// |v − v_ref| / v_ref.
    pub velocity_rel_error: f64,
    /// |P − P_ref| / P_ref.
    pub power_rel_error: f64,
    pub reference_wall_time_s: f64,
}

/// What `gaitlab bench --json` prints.
#[derive(Debug, Serialize)]
pub struct BenchReport {
    pub integrator: Integrator,
    pub simulated_s: f64,
    /// Median wall-clock time of one episode, one thread (s).
    pub wall_time_s: f64,
    /// Best wall-clock time of one episode (s).
    pub best_wall_time_s: f64,
    /// Simulated seconds per wall-clock second (median).
    pub real_time_factor: f64,
    pub steps: u64,
    pub substeps: u64,
    pub mean_velocity: f64,
    pub mean_power: f64,
    pub accuracy: Option<Accuracy>,
}

/// Runs `gaitlab bench`.
pub fn run(args: &BenchArgs) -> anyhow::Result<String> {
    anyhow::ensure!(args.repeats > 0, "--repeats must be at least 1");
    let config = SimulateConfig::default();
    let mut walls = Vec::with_capacity(args.repeats);
    let mut last = None;
    for _ in 0..WARM_UP {
        simulate(&config, false)?;
    }
    for _ in 0..args.repeats {
        let (summary, _) = simulate(&config, false)?;
        walls.push(summary.wall_time_s);
        last = Some(summary);
    }
    walls.sort_by(f64::total_cmp);
    let wall = walls[walls.len() / 2];
    let best = walls[0];
    let s = last.expect("repeats > 0");
    let accuracy = if args.no_reference {
        None
    } else {
        let reference = SimulateConfig {
            integrator: Integrator::Rk4 {
                dt_s: args.reference_dt,
            },
            ..config.clone()
        };
        let (r, _) = simulate(&reference, false)?;
        Some(Accuracy {
            reference_dt_s: args.reference_dt,
            reference_mean_velocity: r.measures.mean_velocity,
            reference_mean_power: r.measures.mean_power,
            velocity_rel_error: ((s.measures.mean_velocity - r.measures.mean_velocity)
                / r.measures.mean_velocity)
                .abs(),
            power_rel_error: ((s.measures.mean_power - r.measures.mean_power)
                / r.measures.mean_power)
                .abs(),
            reference_wall_time_s: r.wall_time_s,
        })
    };
    let report = BenchReport {
        integrator: config.integrator,
        simulated_s: s.measures.duration_s,
        wall_time_s: wall,
        best_wall_time_s: best,
        real_time_factor: s.measures.duration_s / wall,
        steps: s.measures.steps,
        substeps: s.measures.substeps,
        mean_velocity: s.measures.mean_velocity,
        mean_power: s.measures.mean_power,
        accuracy,
    };
    if args.json {
        return Ok(serde_json::to_string_pretty(&report)? + "\n");
    }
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
        args.repeats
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
