//! Policy gradients with parameter-based exploration (PGPE; Sehnke et al. 2010, "Parameter-
//! exploring policy gradients", Neural Networks 23, with symmetric sampling): the weights are
//! drawn once per episode, `θ ~ N(μ, diag s²)`, and the deterministic policy acts. Per
//! update `N` mirrored pairs `μ ± ε_i` are run from one start each; with `r_i^±` their
//! returns, `b` the previous update's mean return and `ρ` the standard deviation of the
//! update's returns (the reward normalisation),
//!
//! `μ ← μ + α_μ/N Σ ε_i (r_i⁺ − r_i⁻) / (2ρ)`,
//! `s ← s + α_s/N Σ ((r_i⁺ + r_i⁻)/2 − b) (ε_i² − s²)/s / ρ`.
//!
//! `s` starts at the policy's σ of each weight's action times `scale`, and is kept in
//! [`PgpeRecord`] between updates (floored at a tenth of its start).

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use crate::explore::{mean_std, mirrored_pair, noise, normal};
use crate::fd::check_scale;
use crate::learner::{ConfigError, LearnError, Learner, Observer, UpdateId, UpdateStats};
use crate::vpg::{check_episodes, check_setting};
use crate::{Environment, EpisodeRecord, GaussianPolicy, Setting};

/// PGPE's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PgpeConfig {
    /// The return setting.
    pub setting: Setting,
    /// Mirrored pairs per update (two episodes each). Range 1..=100000.
    pub pairs: usize,
    /// Initial exploration `s` in units of the policy's σ. Range (0, 100].
    pub scale: f64,
    /// α_μ. Range (0, 100].
    pub mean_rate: f64,
    /// α_s. Range [0, 1].
    pub sigma_rate: f64,
}

impl Default for PgpeConfig {
    /// Five pairs, `s` = 3σ, α_μ = 1 (picked on Experiment 1, docs/learning.md), α_s = 0.2
    /// (Sehnke et al. use α_s ≈ 0.1–0.2).
    fn default() -> Self {
        Self {
            setting: Setting::AverageReward,
            pairs: 5,
            scale: 3.0,
            mean_rate: 1.0,
            sigma_rate: 0.2,
        }
    }
}

/// One PGPE update: its episodes and the search distribution after it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PgpeRecord {
    /// The episodes, pair by pair (`+` then `−`).
    pub episodes: Vec<EpisodeRecord>,
    /// The change of the mean weights.
    pub step: Vec<f64>,
    /// The exploration `s` of each weight after the update.
    pub sigma: Vec<f64>,
    /// The mean return of the update's episodes (`b` of the next).
    pub baseline: f64,
}

impl UpdateStats for PgpeRecord {
    fn episodes(&self) -> &[EpisodeRecord] {
        &self.episodes
    }
    fn converged(&self) -> bool {
        false
    }
}

/// The PGPE learner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pgpe {
    config: PgpeConfig,
}

impl Pgpe {
    /// A learner; checks the settings.
    pub fn new(config: PgpeConfig) -> Result<Self, ConfigError> {
        check_episodes(config.pairs, 1).map_err(|e| ConfigError {
            field: "pairs",
            ..e
        })?;
        check_setting(config.setting)?;
        check_scale("scale", config.scale)?;
        check_scale("mean_rate", config.mean_rate)?;
        if !(0.0..=1.0).contains(&config.sigma_rate) {
            return Err(ConfigError {
                field: "sigma_rate",
                value: format!("{:?}", config.sigma_rate),
                expected: "a rate in [0, 1]",
            });
        }
        Ok(Self { config })
    }
}

impl Learner for Pgpe {
    type Record = PgpeRecord;

    fn update<E: Environment>(
        &self,
        env: &mut E,
        policy: &mut GaussianPolicy,
        id: UpdateId,
        previous: Option<&PgpeRecord>,
        observer: &mut impl Observer<E::Info, PgpeRecord>,
    ) -> Result<PgpeRecord, LearnError<E::Error>> {
        let c = &self.config;
        let start = DVector::from_vec(policy.weight_scale()) * c.scale;
        let s = previous.map_or(start.clone(), |r| DVector::from_column_slice(&r.sigma));
        let mu = DVector::from_column_slice(policy.weights());
        let mut rng = noise(id);
        let mut episodes = Vec::new();
        let mut pairs = Vec::new();
        for i in 0..c.pairs {
            let eps = normal(&mut rng, mu.len()).component_mul(&s);
            let r = mirrored_pair(
                env,
                policy,
                (&mu, &eps),
                (id, i, i),
                c.setting,
                (&mut *observer, &mut episodes),
            )?;
            pairs.push((eps, r));
        }
        let all: Vec<f64> = pairs.iter().flat_map(|(_, r)| *r).collect();
        let (mean, spread) = mean_std(&all);
        let rho = if spread > 0.0 { spread } else { 1.0 };
        let b = previous.map_or(mean, |r| r.baseline);
        let n = c.pairs as f64;
        let mut dmu = DVector::zeros(mu.len());
        let mut ds = DVector::zeros(mu.len());
        for (eps, [plus, minus]) in &pairs {
            dmu += eps * ((plus - minus) / (2.0 * rho));
            let centred = ((plus + minus) / 2.0 - b) / rho;
            ds += (eps.component_mul(eps) - s.component_mul(&s)).component_div(&s) * centred;
        }
        let dmu = dmu * (c.mean_rate / n);
        let s_next = DVector::from_fn(mu.len(), |h, _| {
            (s[h] + c.sigma_rate / n * ds[h]).max(0.1 * start[h])
        });
        if !(dmu.iter().chain(s_next.iter()).all(|v| v.is_finite())) {
            return Err(LearnError::NonFinite { update: id.update });
        }
        *policy = policy
            .with_weights((&mu + &dmu).as_slice())
            .expect("same number of weights");
        Ok(PgpeRecord {
            episodes: episodes.into_iter().map(|o| o.record).collect(),
            step: dmu.iter().copied().collect(),
            sigma: s_next.iter().copied().collect(),
            baseline: mean,
        })
    }
}
