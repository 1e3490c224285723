//! One episode (`gaitlab simulate`, thesis Sections 4-3, 5-1): a constant policy on a
//! configuration, its measures, and with a folder its trajectory, events, resolved
//! configuration and summary.

use std::fmt::Write as _;
use std::path::Path;

use gaittask::config::SimulateConfig;
use gaittask::episode::{EpisodeSummary, RecordedEpisode};

use crate::folder::{Layout, Meta, RunFolder, RunKind, code_version};

/// The most rows `--out` writes to `trajectory.csv`, and the size of one (bytes).
const MAX_TRAJECTORY_ROWS: f64 = 2e6;
const TRAJECTORY_ROW_BYTES: f64 = 650.0;

/// An error when the episode's trajectory would be too large to record.
pub fn check_trajectory_size(config: &SimulateConfig) -> anyhow::Result<()> {
    let e = &config.scenario.episode;
    let rows = e.duration_s / e.record_interval_s;
    anyhow::ensure!(
        rows <= MAX_TRAJECTORY_ROWS,
        "the trajectory would have {rows:.0} rows (episode.duration_s / episode.record_interval_s), about {:.0} MB: at most {MAX_TRAJECTORY_ROWS:e} rows; raise episode.record_interval_s or shorten the episode",
        rows * TRAJECTORY_ROW_BYTES / 1e6
    );
    Ok(())
}

/// One episode of `config` as `gaitlab simulate` runs it (validated; with `trajectory`,
/// recorded within the size limit).
pub fn simulate(
    config: &SimulateConfig,
    trajectory: bool,
) -> anyhow::Result<(EpisodeSummary, Option<RecordedEpisode>)> {
    config.validate()?;
    if trajectory {
        check_trajectory_size(config)?;
    }
    gaittask::simulate(config, trajectory)
}

/// Runs the episode of `config`; with `out`, writes its folder (checked before the episode
/// runs, written only after it succeeded; its report is the caller's). The summary.
pub fn run(config: &SimulateConfig, out: Option<&Path>) -> anyhow::Result<EpisodeSummary> {
    if let Some(dir) = out {
        RunFolder::ensure_new(dir)?;
    }
    let (summary, record) = simulate(config, out.is_some())?;
    if let Some(dir) = out {
        let folder = RunFolder::create_new(dir)?;
        let record = record.expect("recorded");
        folder.write(Layout::TRAJECTORY, record.trajectory.as_bytes())?;
        folder.write(Layout::EVENTS, record.events.as_bytes())?;
        folder.write_toml(Layout::CONFIG, config)?;
        folder.write_json(Layout::SUMMARY_JSON, &summary)?;
        folder.write_json(
            Layout::META,
            &Meta {
                command: RunKind::Simulate,
                seed: config.scenario.episode.seed,
                code_version: code_version(),
                wall_time_s: None,
                jobs: None,
                time_split: None,
            },
        )?;
    }
    Ok(summary)
}

/// What `gaitlab simulate` prints for the episode of `config`: its measures next to the
/// thesis's figures, and the folder it was written to.
pub fn summary_text(
    config: &SimulateConfig,
    summary: &EpisodeSummary,
    out: Option<&Path>,
) -> anyhow::Result<String> {
    let m = &summary.measures;
    let opt = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{x:.3}"));
    let mut text = String::new();
    writeln!(
        text,
        "episode            {:.1} s, {} steps ({} sub-steps)",
        m.duration_s, m.steps, m.substeps
    )?;
    writeln!(
        text,
        "mean velocity      {:.4} m/s   (thesis: 0.11 m/s on flat ground, 0.12 m/s in Exp. 2)",
        m.mean_velocity
    )?;
    match m.steady_power {
        Some(steady) => writeln!(
            text,
            "mean power         {steady:.1} W after the first cycle, {:.1} W over the whole episode{}",
            m.mean_power,
            if m.mean_power > 1.5 * steady {
                " (the start transient dominates the whole: docs/simulator.md; episode.start = \"on_reference\" has none)"
            } else {
                ""
            }
        )?,
        None => writeln!(text, "mean power         {:.1} W", m.mean_power)?,
    }
    writeln!(
        text,
        "cost of transport  {}   (after the first cycle)",
        opt(m.cost_of_transport)
    )?;
    writeln!(
        text,
        "specific resist.   {}   (thesis's time average, first cycle skipped; thesis: 3.63)",
        opt(m.specific_resistance)
    )?;
    writeln!(
        text,
        "peak power         {:.1} W after the first cycle; a motor's within 50 ms of its touchdown {:.1} W",
        m.peak_power, summary.touchdown_peak_power_w
    )?;
    writeln!(
        text,
        "tracking error     max {:.3} rad after the first cycle ({:.3} rad with the start), rms {:.3} rad",
        m.settled_max_tracking_error, m.max_tracking_error, m.rms_tracking_error
    )?;
    writeln!(
        text,
        "voltage            the PD asks up to {:.1} V; clipped at the {:.0} V supply for {:.1}% of the leg-time",
        m.max_commanded_voltage,
        config.scenario.robot.motor.voltage_limit_v,
        100.0 * m.saturated_fraction
    )?;
    writeln!(
        text,
        "body touched       {} ({} times, least clearance {:.4} m)",
        m.body_touched, m.body_contacts, m.min_body_clearance
    )?;
    writeln!(
        text,
        "wall time          {:.2} ms ({:.0}x real time)",
        1e3 * summary.wall_time_s,
        summary.real_time_factor
    )?;
    if let Some(dir) = out {
        writeln!(text, "written to         {}", dir.display())?;
    }
    Ok(text)
}
