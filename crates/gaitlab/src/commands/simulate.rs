//! `gaitlab simulate`: one episode with a constant policy (Sections 4-3, 5-1;
//! runs::simulate), then its report.

use std::path::{Path, PathBuf};

use clap::Args;
use gait::ReferenceKind;
use gaittask::config::{SimulateConfig, TerrainConfig};
use runs::Control;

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
    /// The options the flags set.
    pub fn control(&self) -> Control {
        Control {
            reference: self.reference,
            impact: self.impact,
            feedback: self.feedback,
        }
    }
}

/// A reference generator's name, as `[reference] kind` spells it.
fn parse_reference_kind(name: &str) -> Result<ReferenceKind, String> {
    ReferenceKind::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = ReferenceKind::ALL.iter().map(|k| k.name()).collect();
        let (last, rest) = names.split_last().expect("kinds");
        format!("{name:?}: expected {} or {last}", rest.join(", "))
    })
}

/// Arguments of `gaitlab simulate`; flags override the configuration file's fields.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Configuration file (TOML); defaults are the thesis's values.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Lift-off angle phi_l (rad), finite, above phi_t and less than 2 pi above it; default 0.4 [policy.phi_l].
    #[arg(long, allow_negative_numbers = true)]
    pub phi_l: Option<f64>,
    /// Touchdown angle phi_t (rad), finite, below phi_l; default -0.4 [policy.phi_t].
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
            // (a file relative to the working directory, read now as a configuration's is)
            c.scenario.resolve(Path::new(""))?;
        }
        if let Some(v) = self.duration {
            c.scenario.episode.duration_s = v;
        }
        if self.seed.is_some() {
            c.scenario.episode.seed = self.seed;
        }
        self.control.control().apply(&mut c.scenario);
        c.validate()?;
        Ok(c)
    }
}

/// Runs `gaitlab simulate`.
pub fn run(args: &SimulateArgs) -> anyhow::Result<String> {
    let config = args.resolve()?;
    let summary = runs::simulate::run(&config, args.out.as_deref())?;
    if let Some(dir) = &args.out {
        report::write_report(dir, false)?;
    }
    if args.json {
        return Ok(serde_json::to_string_pretty(&summary)? + "\n");
    }
    runs::simulate::summary_text(&config, &summary, args.out.as_deref())
}
