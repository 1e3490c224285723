//! `[episode]`: the length, sampling, start state and its randomisation (Tables 5-2..5-4),
//! each range checked.

use anyhow::bail;
use serde::{Deserialize, Serialize};

/// One episode's settings (Tables 5-3, 5-4), for `simulate` and the experiments alike.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpisodeConfig {
    /// Simulated time (s): 16 s = 10 cycles, Table 5-4. Range (0, 3600].
    pub duration_s: f64,
    /// Start height z (m), Table 5-3. Range [0, 1].
    pub start_height_m: f64,
    /// Standard deviation of the start velocities (ẋ, ż, β̇, leg speeds) where the start is
    /// drawn, σ_start of Table 5-2. Range [0, 1].
    pub start_sigma: f64,
    /// Seed of `simulate`'s start-state draw; none: the deterministic start of Table 5-3. An
    /// experiment draws its episodes' starts from `experiment.seed` instead.
    pub seed: Option<u64>,
    /// Interval between trajectory rows written with `--out` (s). Range [1e-4, 1].
    pub record_interval_s: f64,
    /// The learner's sampling rate (Hz): 1.25 (Table 5-4), 3.75 (Table 5-6). Range
    /// [0.1, 100]; `simulate` holds its constant policy throughout.
    pub sample_rate_hz: f64,
    /// Random shift of each sample time within ± this share of the sample period, drawn per
    /// episode from its seed; range [0, 0.5); 0: the thesis's fixed rate.
    pub sample_jitter: f64,
    /// The start state: `rest` (Table 5-3: every leg at φ = 0, the body at
    /// `start_height_m`) or `on_reference` (every leg on its reference at t = 0).
    pub start: StartState,
    /// The learner's warm-up (s): a sample interval that ends within it earns no reward
    /// (only the body-contact penalty), so that the start transient is not what a power
    /// reward optimises (docs/learning.md, "Power-aware learning"). Range [0, duration);
    /// 0: the thesis.
    pub warm_up_s: f64,
}

/// How an episode starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartState {
    /// Table 5-3: all legs at φ = 0 on the ground, the body at `start_height_m`, at rest.
    /// The first tripod then lifts off against the second, which the schedule moves forward
    /// at once: the two stall each other at the voltage limit until the first has slipped a
    /// whole turn (docs/simulator.md, "The start transient"). The thesis's start.
    #[default]
    Rest,
    /// Every leg at its reference angle and rate at t = 0, the body at the height where the
    /// legs on the ground just touch it, moving forward as they roll (no slip); no start
    /// transient.
    OnReference,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        Self {
            duration_s: 16.0,
            start_height_m: 0.15,
            start_sigma: 0.04,
            seed: None,
            record_interval_s: 0.005,
            sample_rate_hz: 1.25,
            sample_jitter: 0.0,
            start: StartState::Rest,
            warm_up_s: 0.0,
        }
    }
}

/// `value` of `field` within `range` (inclusive), else an error naming both.
pub(super) fn check_range(
    field: &str,
    value: f64,
    range: std::ops::RangeInclusive<f64>,
    unit: &str,
) -> anyhow::Result<()> {
    if !range.contains(&value) {
        bail!(
            "{field} = {value}: expected {unit} in [{}, {}]",
            range.start(),
            range.end()
        );
    }
    Ok(())
}

impl EpisodeConfig {
    /// Checks every field's range.
    pub fn validate(&self) -> anyhow::Result<()> {
        if !(self.duration_s > 0.0 && self.duration_s <= 3600.0) {
            bail!(
                "episode.duration_s = {}: expected a time in (0, 3600] seconds",
                self.duration_s
            );
        }
        check_range(
            "episode.start_height_m",
            self.start_height_m,
            0.0..=1.0,
            "a height (m)",
        )?;
        check_range(
            "episode.start_sigma",
            self.start_sigma,
            0.0..=1.0,
            "a standard deviation (m/s, rad/s)",
        )?;
        check_range(
            "episode.record_interval_s",
            self.record_interval_s,
            1e-4..=1.0,
            "a time (s)",
        )?;
        check_range(
            "episode.sample_rate_hz",
            self.sample_rate_hz,
            0.1..=100.0,
            "a rate (Hz)",
        )?;
        if !(0.0..0.5).contains(&self.sample_jitter) {
            bail!(
                "episode.sample_jitter = {}: expected a share of the sample period in [0, 0.5)",
                self.sample_jitter
            );
        }
        if !(self.warm_up_s >= 0.0 && self.warm_up_s < self.duration_s) {
            bail!(
                "episode.warm_up_s = {:?}: expected a time in [0, duration_s = {:?}) s",
                self.warm_up_s,
                self.duration_s
            );
        }
        Ok(())
    }
}
