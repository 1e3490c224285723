//! Augmented random search (Mania, Guy and Recht 2018, "Simple random search of static linear
//! policies is competitive for reinforcement learning", Algorithm 1, version V1-t): per
//! update `N` directions `δ_i ~ N(0, I)` in the weights scaled by
//! [`GaussianPolicy::weight_scale`]; the deterministic policies `θ ± ν δ_i` are run from one
//! start each; the `b` directions with the largest `max(r_i⁺, r_i⁻)` are kept and
//! `θ ← θ + α / (b σ_R) Σ (r_i⁺ − r_i⁻) δ_i`, σ_R the standard deviation of the `2b` returns
//! kept (a step of about α scale units). The step does not shrink near an optimum; an
//! optional `decay` multiplies α and ν by `decay^u` at update `u`, so that a run settles.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use crate::explore::{mean_std, mirrored_pair, noise, normal};
use crate::fd::check_scale;
use crate::learner::{ConfigError, LearnError, Learner, Observer, UpdateId, UpdateStats};
use crate::vpg::{check_episodes, check_setting};
use crate::{Environment, EpisodeRecord, GaussianPolicy, Setting};

/// ARS's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ArsConfig {
    /// The return setting.
    pub setting: Setting,
    /// Directions N per update (two episodes each). Range 1..=100000.
    pub directions: usize,
    /// Directions kept, b; `None`: all. Range 1..=N.
    pub top: Option<usize>,
    /// Exploration ν in units of the policy's σ. Range (0, 100].
    pub noise: f64,
    /// Step size α in the same units. Range (0, 100].
    pub step_size: f64,
    /// Factor on α and ν per update. Range (0, 1]; 1: none (the paper).
    pub decay: f64,
}

impl Default for ArsConfig {
    /// Four directions, the best two kept, ν = 2, α = 1, no decay (ν and α picked on
    /// Experiment 1, docs/learning.md).
    fn default() -> Self {
        Self {
            setting: Setting::AverageReward,
            directions: 4,
            top: Some(2),
            noise: 2.0,
            step_size: 1.0,
            decay: 1.0,
        }
    }
}

/// One ARS update: its episodes and the step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArsRecord {
    /// The episodes, direction by direction (`+` then `−`).
    pub episodes: Vec<EpisodeRecord>,
    /// The change of the weights.
    pub step: Vec<f64>,
}

impl UpdateStats for ArsRecord {
    fn episodes(&self) -> &[EpisodeRecord] {
        &self.episodes
    }
    fn converged(&self) -> bool {
        false
    }
}

/// The ARS learner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ars {
    config: ArsConfig,
}

impl Ars {
    /// A learner; checks the settings.
    pub fn new(config: ArsConfig) -> Result<Self, ConfigError> {
        check_episodes(config.directions, 1).map_err(|e| ConfigError {
            field: "directions",
            ..e
        })?;
        check_setting(config.setting)?;
        check_scale("noise", config.noise)?;
        check_scale("step_size", config.step_size)?;
        if !(config.decay > 0.0 && config.decay <= 1.0) {
            return Err(ConfigError {
                field: "decay",
                value: format!("{:?}", config.decay),
                expected: "a factor in (0, 1]",
            });
        }
        if let Some(b) = config.top
            && !(1..=config.directions).contains(&b)
        {
            return Err(ConfigError {
                field: "top",
                value: b.to_string(),
                expected: "1..=directions",
            });
        }
        Ok(Self { config })
    }
}

impl Learner for Ars {
    type Record = ArsRecord;

    fn update<E: Environment>(
        &self,
        env: &mut E,
        policy: &mut GaussianPolicy,
        id: UpdateId,
        _previous: Option<&ArsRecord>,
        observer: &mut impl Observer<E::Info, ArsRecord>,
    ) -> Result<ArsRecord, LearnError<E::Error>> {
        let c = &self.config;
        let unit = DVector::from_vec(policy.weight_scale());
        let theta = DVector::from_column_slice(policy.weights());
        let mut rng = noise(id);
        let shrink = c.decay.powi(id.update.min(100_000) as i32);
        let (nu, alpha) = (c.noise * shrink, c.step_size * shrink);
        let mut episodes = Vec::new();
        let mut directions = Vec::new();
        for i in 0..c.directions {
            let delta = normal(&mut rng, theta.len());
            let r = mirrored_pair(
                env,
                policy,
                (&theta, &(nu * delta.component_mul(&unit))),
                (id, i, i),
                c.setting,
                (&mut *observer, &mut episodes),
            )?;
            directions.push((delta, r));
        }
        let top = c.top.unwrap_or(c.directions);
        // best first by max(r+, r−); ties by index
        directions.sort_by(|(_, a), (_, b)| b[0].max(b[1]).total_cmp(&a[0].max(a[1])));
        directions.truncate(top);
        let kept: Vec<f64> = directions.iter().flat_map(|(_, r)| *r).collect();
        let spread = mean_std(&kept).1;
        let sigma_r = if spread > 0.0 { spread } else { 1.0 };
        let mut dy = DVector::zeros(theta.len());
        for (delta, [plus, minus]) in &directions {
            dy += delta * (plus - minus);
        }
        let dtheta = (dy * (alpha / (top as f64 * sigma_r))).component_mul(&unit);
        if !dtheta.iter().all(|v| v.is_finite()) {
            return Err(LearnError::NonFinite { update: id.update });
        }
        *policy = policy
            .with_weights((&theta + &dtheta).as_slice())
            .expect("same number of weights");
        Ok(ArsRecord {
            episodes: episodes.into_iter().map(|o| o.record).collect(),
            step: dtheta.iter().copied().collect(),
        })
    }
}
