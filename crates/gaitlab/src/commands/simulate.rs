//! `gaitlab simulate`: one episode with a constant policy (Sections 4-3, 5-1).

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use gait::ReferenceKind;
use gaittask::config::{Scenario, SimulateConfig, TerrainConfig};
use gaittask::simulate;
use serde::Deserialize;

use crate::output::{Layout, Meta, RunFolder, code_version};

/// The controller's options of the thesis's future work, as flags over a configuration
/// (`simulate` and `experiment` share them).
#[derive(Debug, Args)]
pub struct ControlArgs {
    /// Reference generator: linear, latched or monotone [reference.kind].
    #[arg(long, value_parser = parse_reference_kind)]
    pub reference: Option<ReferenceKind>,
    /// Impact-aware tracking on, with the configuration's settings [impact.enabled].
    #[arg(long)]
    pub impact: bool,
    /// Feed the legs' actual touchdowns and lift-offs back to the scheduler [gait.feedback].
    #[arg(long)]
    pub feedback: bool,
}

impl ControlArgs {
    /// Sets the flags' fields of `scenario`.
    pub fn apply(&self, scenario: &mut Scenario) {
        if let Some(kind) = self.reference {
            scenario.reference.kind = kind;
        }
        scenario.impact.enabled |= self.impact;
        scenario.gait.feedback |= self.feedback;
    }

    /// What the flags change, for a run's name: `-monotone`, `-impact`, `-feedback`.
    pub fn suffix(&self) -> String {
        let mut s = String::new();
        if let Some(kind) = self.reference {
            s.push_str(&format!("-{kind:?}").to_lowercase());
        }
        for (on, name) in [(self.impact, "-impact"), (self.feedback, "-feedback")] {
            if on {
                s.push_str(name);
            }
        }
        s
    }
}

/// A reference generator's name, as `[reference] kind` spells it.
fn parse_reference_kind(name: &str) -> Result<ReferenceKind, String> {
    ReferenceKind::deserialize(
        serde::de::value::StrDeserializer::<serde::de::value::Error>::new(name),
    )
    .map_err(|_| format!("{name:?}: expected linear, latched or monotone"))
}

/// Arguments of `gaitlab simulate`; flags override the configuration file's fields.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Configuration file (TOML); defaults are the thesis's values.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Lift-off angle phi_l (rad), -pi..pi; default 0.4 [policy.phi_l].
    #[arg(long, allow_negative_numbers = true)]
    pub phi_l: Option<f64>,
    /// Touchdown angle phi_t (rad), -pi..pi, below phi_l; default -0.4 [policy.phi_t].
    #[arg(long, allow_negative_numbers = true)]
    pub phi_t: Option<f64>,
    /// Gait name (tripod, tetrapod, wave) or leg sets, e.g. "0,3,4;1,2,5"; default tripod
    /// [gait.gait].
    #[arg(long)]
    pub gait: Option<String>,
    /// Flight time tau_f (s), (0, 1e4]; default 0.6 [gait.flight_time_s].
    #[arg(long)]
    pub flight_time: Option<f64>,
    /// Double stance time tau_Delta (s), [-1e4, 1e4] with a positive ground time; default 0.2
    /// [gait.double_stance_s].
    #[arg(long, allow_negative_numbers = true)]
    pub double_stance: Option<f64>,
    /// flat, or a CSV file of x,z ground points (m); default flat. The staircase and the
    /// seeded rough ground are set in a configuration file's [terrain] (kind = "steps",
    /// "rough"; docs/simulator.md, "Terrain") [terrain].
    #[arg(long)]
    pub terrain: Option<String>,
    /// Simulated time (s), (0, 3600]; default 16 [episode.duration_s].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Seed: randomises the start velocities as in Section 5-1; default none, the nominal
    /// start (Table 5-3) [episode.seed].
    #[arg(long)]
    pub seed: Option<u64>,
    #[command(flatten)]
    pub control: ControlArgs,
    /// Folder for the trajectory, the resolved configuration and the summary.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

impl SimulateArgs {
    /// The configuration with the flags applied.
    pub fn resolve(&self) -> anyhow::Result<SimulateConfig> {
        let mut c = match &self.config {
            Some(path) => SimulateConfig::load(path)?,
            None => SimulateConfig::default(),
        };
        if let Some(v) = self.phi_l {
            c.policy.phi_l = v;
        }
        if let Some(v) = self.phi_t {
            c.policy.phi_t = v;
        }
        if let Some(v) = &self.gait {
            c.scenario.gait.gait = v.clone();
        }
        if let Some(v) = self.flight_time {
            c.scenario.gait.flight_time_s = v;
        }
        if let Some(v) = self.double_stance {
            c.scenario.gait.double_stance_s = v;
        }
        if let Some(t) = &self.terrain {
            c.scenario.terrain = if t == "flat" {
                TerrainConfig::Flat { height_m: 0.0 }
            } else {
                TerrainConfig::Profile {
                    file: PathBuf::from(t),
                }
            };
        }
        if let Some(v) = self.duration {
            c.scenario.episode.duration_s = v;
        }
        if self.seed.is_some() {
            c.scenario.episode.seed = self.seed;
        }
        self.control.apply(&mut c.scenario);
        c.validate()?;
        Ok(c)
    }
}

/// The most rows `--out` writes to `trajectory.csv`, and the size of one (bytes).
const MAX_TRAJECTORY_ROWS: f64 = 2e6;
const TRAJECTORY_ROW_BYTES: f64 = 650.0;

/// An error when the episode's trajectory would be too large to record.
pub(crate) fn check_trajectory_size(config: &SimulateConfig) -> anyhow::Result<()> {
    let e = &config.scenario.episode;
    let rows = e.duration_s / e.record_interval_s;
    anyhow::ensure!(
        rows <= MAX_TRAJECTORY_ROWS,
        "the trajectory would have {rows:.0} rows (episode.duration_s / episode.record_interval_s), about {:.0} MB: at most {MAX_TRAJECTORY_ROWS:e} rows; raise episode.record_interval_s or shorten the episode",
        rows * TRAJECTORY_ROW_BYTES / 1e6
    );
    Ok(())
}

/// Runs `gaitlab simulate`.
pub fn run(args: &SimulateArgs) -> anyhow::Result<String> {
    let config = args.resolve()?;
    // the folder is checked before the episode runs, and written only after it succeeded
    if let Some(dir) = &args.out {
        RunFolder::ensure_new(dir)?;
        check_trajectory_size(&config)?;
    }
    let (summary, record) = simulate(&config, args.out.is_some())?;
    if let Some(dir) = &args.out {
        let folder = RunFolder::create_new(dir)?;
        let record = record.expect("recorded");
        folder.write(Layout::TRAJECTORY, record.trajectory.as_bytes())?;
        folder.write(Layout::EVENTS, record.events.as_bytes())?;
        let mut saved = config.clone();
        folder.keep_terrain(&mut saved.scenario.terrain)?;
        folder.write_toml(Layout::CONFIG, &saved)?;
        folder.write_json(Layout::SUMMARY_JSON, &summary)?;
        folder.write_json(
            Layout::META,
            &Meta {
                command: "simulate",
                seed: config.scenario.episode.seed,
                code_version: code_version(),
                wall_time_s: None,
                jobs: None,
            },
        )?;
        crate::report::write_report(dir, false)?;
    }
    if args.json {
        return Ok(serde_json::to_string_pretty(&summary)? + "\n");
    }
    let m = &summary.measures;
    let opt = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{x:.3}"));
    let mut out = String::new();
    writeln!(
        out,
        "episode            {:.1} s, {} steps ({} sub-steps)",
        m.duration_s, m.steps, m.substeps
    )?;
    writeln!(
        out,
        "mean velocity      {:.4} m/s   (thesis: 0.11 m/s on flat ground, 0.12 m/s in Exp. 2)",
        m.mean_velocity
    )?;
    match m.steady_power {
        Some(steady) => writeln!(
            out,
            "mean power         {:.1} W over the episode, {steady:.1} W after the first cycle{}",
            m.mean_power,
            if m.mean_power > 1.5 * steady {
                " (the start transient dominates the first: docs/simulator.md; episode.start = \"on_reference\" has none)"
            } else {
                ""
            }
        )?,
        None => writeln!(out, "mean power         {:.1} W", m.mean_power)?,
    }
    writeln!(
        out,
        "cost of transport  {}   (after the first cycle)",
        opt(m.cost_of_transport)
    )?;
    writeln!(
        out,
        "specific resist.   {}   (thesis's time average, first cycle skipped; thesis: 3.63)",
        opt(m.specific_resistance)
    )?;
    writeln!(
        out,
        "peak power         {:.1} W after the first cycle; a motor's within 50 ms of its touchdown {:.1} W",
        m.peak_power, summary.touchdown_peak_power_w
    )?;
    writeln!(
        out,
        "tracking error     max {:.3} rad after the first cycle ({:.3} rad with the start), rms {:.3} rad",
        m.settled_max_tracking_error, m.max_tracking_error, m.rms_tracking_error
    )?;
    writeln!(
        out,
        "voltage            max commanded {:.1} V, {:.1}% of leg-time at the limit",
        m.max_commanded_voltage,
        100.0 * m.saturated_fraction
    )?;
    writeln!(
        out,
        "body touched       {} ({} times, least clearance {:.4} m)",
        m.body_touched, m.body_contacts, m.min_body_clearance
    )?;
    writeln!(
        out,
        "wall time          {:.2} ms ({:.0}x real time)",
        1e3 * summary.wall_time_s,
        summary.real_time_factor
    )?;
    if let Some(dir) = &args.out {
        writeln!(out, "written to         {}", dir.display())?;
    }
    Ok(out)
}
