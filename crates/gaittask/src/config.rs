//! Configuration of a simulation (and, later, of experiments): one documented TOML/serde
//! structure whose defaults are the thesis's values. Unknown keys are errors.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use gait::{Gait, GaitModel, LinearReference, Timing};
use hexsim::{Integrator, Model, ModelParams, Profile, Terrain};
use serde::{Deserialize, Serialize};

/// The gait: leg sets and timing (Table 5-1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaitConfig {
    /// A named gait (tripod, tetrapod, ripple, wave, pronk) or leg sets, "{1,4,5}<{2,3,6}".
    pub gait: String,
    /// Flight time τ_f (s), Table 5-1.
    pub flight_time_s: f64,
    /// Double stance time τ_Δ (s), Table 5-1.
    pub double_stance_s: f64,
}

impl Default for GaitConfig {
    fn default() -> Self {
        Self {
            gait: "tripod".into(),
            flight_time_s: 0.6,
            double_stance_s: 0.2,
        }
    }
}

impl GaitConfig {
    /// The max-plus gait model.
    pub fn model(&self) -> anyhow::Result<GaitModel> {
        let gait = Gait::from_name_or_notation(&self.gait, hexsim::N_LEGS)
            .with_context(|| format!("gait.gait = {:?}", self.gait))?;
        GaitModel::new(
            gait,
            Timing {
                flight_time_s: self.flight_time_s,
                double_stance_s: self.double_stance_s,
            },
        )
        .context("gait timing (gait.flight_time_s, gait.double_stance_s)")
    }
}

/// A constant policy: the lift-off and touchdown angles (Section 5-1's initial policy).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConstantPolicy {
    /// Lift-off angle φ_l (rad).
    pub phi_l: f64,
    /// Touchdown angle φ_t (rad); φ_t < φ_l.
    pub phi_t: f64,
}

impl Default for ConstantPolicy {
    fn default() -> Self {
        Self {
            phi_l: 0.4,
            phi_t: -0.4,
        }
    }
}

impl ConstantPolicy {
    /// The reference generator of these angles.
    pub fn reference(&self) -> anyhow::Result<LinearReference> {
        LinearReference::new(self.phi_l, self.phi_t).context("policy.phi_l / policy.phi_t")
    }
}

/// The ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TerrainConfig {
    /// Level ground at `height_m` (m).
    Flat {
        #[serde(default)]
        height_m: f64,
    },
    /// A piecewise-linear profile from a CSV file of `x,z` (m); a relative path is relative
    /// to the configuration file.
    Profile { file: PathBuf },
    /// A staircase from `start_x_m`: `count` steps of `rise_m` every `run_m` (m).
    Steps {
        start_x_m: f64,
        run_m: f64,
        rise_m: f64,
        count: usize,
    },
    /// Seeded random rough ground from `start_x_m` over `length_m`, a height in
    /// ±`amplitude_m` every `spacing_m` (m).
    Rough {
        seed: u64,
        start_x_m: f64,
        length_m: f64,
        spacing_m: f64,
        amplitude_m: f64,
    },
}

impl Default for TerrainConfig {
    fn default() -> Self {
        Self::Flat { height_m: 0.0 }
    }
}

impl TerrainConfig {
    /// The terrain; profile files are read here.
    pub fn build(&self) -> anyhow::Result<Terrain> {
        Ok(match self {
            Self::Flat { height_m } => Terrain::Flat {
                height_m: *height_m,
            },
            Self::Profile { file } => {
                let text = std::fs::read_to_string(file)
                    .with_context(|| format!("terrain.file: reading {}", file.display()))?;
                Terrain::Profile(
                    Profile::from_csv(&text)
                        .with_context(|| format!("terrain.file {}", file.display()))?,
                )
            }
            Self::Steps {
                start_x_m,
                run_m,
                rise_m,
                count,
            } => Terrain::Profile(
                Profile::steps(*start_x_m, *run_m, *rise_m, *count).context("terrain (steps)")?,
            ),
            Self::Rough {
                seed,
                start_x_m,
                length_m,
                spacing_m,
                amplitude_m,
            } => Terrain::Profile(
                Profile::rough(*seed, *start_x_m, *length_m, *spacing_m, *amplitude_m)
                    .context("terrain (rough)")?,
            ),
        })
    }

    /// Makes a relative profile path relative to `base` (the configuration's folder).
    pub fn resolve_paths(&mut self, base: &Path) {
        if let Self::Profile { file } = self
            && file.is_relative()
        {
            *file = base.join(&*file);
        }
    }
}

/// One episode's settings (Tables 5-3, 5-4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpisodeConfig {
    /// Simulated time (s): 16 s = 10 cycles, Table 5-4.
    pub duration_s: f64,
    /// Start height z (m), Table 5-3.
    pub start_height_m: f64,
    /// Standard deviation of the start velocities (ẋ, ż, β̇, leg speeds) when a seed is given,
    /// σ_start of Table 5-2.
    pub start_sigma: f64,
    /// Seed of the start-state draw; none: the deterministic start of Table 5-3.
    pub seed: Option<u64>,
    /// Interval between trajectory rows written with `--out` (s).
    pub record_interval_s: f64,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        Self {
            duration_s: 16.0,
            start_height_m: 0.15,
            start_sigma: 0.04,
            seed: None,
            record_interval_s: 0.005,
        }
    }
}

/// Everything `gaitlab simulate` needs.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulateConfig {
    /// The robot (Tables 4-2..4-6).
    pub robot: ModelParams,
    /// The gait (Table 5-1).
    pub gait: GaitConfig,
    /// The constant lift-off / touchdown angles.
    pub policy: ConstantPolicy,
    /// The ground.
    pub terrain: TerrainConfig,
    /// The episode.
    pub episode: EpisodeConfig,
    /// The integrator.
    pub integrator: Integrator,
}

impl SimulateConfig {
    /// Reads a TOML file; relative paths in it are taken relative to its folder.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let mut config: Self =
            toml::from_str(&text).with_context(|| format!("in {}", path.display()))?;
        config
            .terrain
            .resolve_paths(path.parent().unwrap_or(Path::new(".")));
        Ok(config)
    }

    /// Checks what the parts do not check themselves.
    pub fn validate(&self) -> anyhow::Result<()> {
        let e = &self.episode;
        if !(e.duration_s.is_finite() && e.duration_s > 0.0) {
            bail!(
                "episode.duration_s = {}: expected a positive time in seconds",
                e.duration_s
            );
        }
        if !(e.start_sigma.is_finite() && e.start_sigma >= 0.0) {
            bail!(
                "episode.start_sigma = {}: expected a non-negative standard deviation",
                e.start_sigma
            );
        }
        if !(e.record_interval_s.is_finite() && e.record_interval_s > 0.0) {
            bail!(
                "episode.record_interval_s = {}: expected a positive time in seconds",
                e.record_interval_s
            );
        }
        if !e.start_height_m.is_finite() {
            bail!(
                "episode.start_height_m = {}: expected a height in metres",
                e.start_height_m
            );
        }
        Ok(())
    }

    /// The robot model.
    pub fn model(&self) -> anyhow::Result<Model> {
        Model::new(self.robot).context("robot")
    }
}
