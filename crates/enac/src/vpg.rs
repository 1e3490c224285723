//! The vanilla policy gradient: episodic REINFORCE (Williams 1992) with the component-wise
//! optimal baseline `b_h = E[ψ_h² R] / E[ψ_h²]` (Peters and Schaal 2008, "Reinforcement
//! learning of motor skills with policy gradients", Eq. 10), where `ψ = Σ_k ∇_ϑ log π(a_k|s_k)`
//! and `R` is the episode's return. The gradient `g_h = E[ψ_h (R − b_h)]` is the
//! direction; the step is one of the [`StepRule`]s, with the optional [`Safeguard`], as for
//! eNAC, so that the two differ only in the direction (vanilla against natural).

use nalgebra::DVector;
use serde::{Deserialize, Deserializer, Serialize};

use crate::explore::episode;
use crate::learner::{ConfigError, LearnError, Learner, Observer, UpdateId};
use crate::step::{Direction, StepSettings};
use crate::{Environment, GaussianPolicy, Setting, UpdateRecord};

/// REINFORCE's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VpgConfig {
    /// The return setting.
    pub setting: Setting,
    /// Episodes per update. Range 2..=100000.
    pub episodes: usize,
    /// The step along the gradient: `learning_rate` (the fixed rule's α), `step` and the
    /// line search `safeguard`.
    #[serde(flatten, deserialize_with = "vpg_steps")]
    pub steps: StepSettings,
}

impl Default for VpgConfig {
    /// 10 episodes an update, the trust region of δ = 0.1 rad with the safeguard (gaitlab's
    /// eNAC settings).
    fn default() -> Self {
        Self {
            setting: Setting::AverageReward,
            episodes: 10,
            steps: StepSettings::trust_region(),
        }
    }
}

/// The vanilla policy gradient learner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vpg {
    config: VpgConfig,
}

impl Vpg {
    /// A learner; checks the settings.
    pub fn new(config: VpgConfig) -> Result<Self, ConfigError> {
        check_episodes(config.episodes, 2)?;
        check_setting(config.setting)?;
        config.steps.validate(true)?;
        Ok(Self { config })
    }
}

/// The step's fields as given, the others [`VpgConfig`]'s default.
fn vpg_steps<'de, D: Deserializer<'de>>(d: D) -> Result<StepSettings, D::Error> {
    StepSettings::read_over(d, VpgConfig::default().steps)
}

/// Checks an episodes-per-update setting: `least..=100000`.
pub(crate) fn check_episodes(episodes: usize, least: usize) -> Result<(), ConfigError> {
    if (least..=100_000).contains(&episodes) {
        return Ok(());
    }
    Err(ConfigError {
        field: "episodes",
        value: episodes.to_string(),
        expected: if least == 1 {
            "1..=100000 episodes per update"
        } else {
            "2..=100000 episodes per update"
        },
    })
}

/// Checks a discount factor.
pub(crate) fn check_setting(setting: Setting) -> Result<(), ConfigError> {
    match setting {
        Setting::Discounted { gamma } if !(gamma > 0.0 && gamma <= 1.0) => Err(ConfigError {
            field: "setting.gamma",
            value: format!("{gamma:?}"),
            expected: "(0, 1]",
        }),
        _ => Ok(()),
    }
}

impl Learner for Vpg {
    type Record = UpdateRecord;

    fn update<E: Environment>(
        &self,
        env: &mut E,
        policy: &mut GaussianPolicy,
        id: UpdateId,
        previous: Option<&UpdateRecord>,
        observer: &mut impl Observer<E::Info, UpdateRecord>,
    ) -> Result<UpdateRecord, LearnError<E::Error>> {
        let c = &self.config;
        let n = policy.n_params();
        let mut record = UpdateRecord::empty();
        let (mut psis, mut returns, mut visited) = (Vec::new(), Vec::new(), Vec::new());
        let (mut reward_sum, mut steps_taken) = (0.0, 0usize);
        for e in 0..c.episodes {
            let out = episode(env, policy, (id, e, e), (true, c.setting), observer)?;
            reward_sum += out.record.average_reward * out.record.steps as f64;
            steps_taken += out.record.steps;
            returns.push(out.record.target);
            psis.push(out.psi.clone());
            record.episodes.push(out.record);
            visited.extend(out.observations);
        }
        let episodes = c.episodes as f64;
        let baseline = DVector::from_fn(n, |h, _| {
            let den: f64 = psis.iter().map(|p| p[h] * p[h]).sum();
            let num: f64 = psis
                .iter()
                .zip(&returns)
                .map(|(p, r)| p[h] * p[h] * r)
                .sum();
            if den > 0.0 { num / den } else { 0.0 }
        });
        let g = DVector::from_fn(n, |h, _| {
            psis.iter()
                .zip(&returns)
                .map(|(p, r)| p[h] * (r - baseline[h]))
                .sum::<f64>()
                / episodes
        });
        if !g.iter().all(|v| v.is_finite()) {
            return Err(LearnError::NonFinite { update: id.update });
        }
        let direction = Direction {
            kl_quadratic: Some(psis.iter().map(|p| p.dot(&g).powi(2)).sum::<f64>() / episodes),
            action_rms: policy.mean_change_rms(&visited, &g),
            w: g,
        };
        record.gradient = direction.w.iter().copied().collect();
        record.baseline_value = baseline.mean();
        record.mean_reward = reward_sum / steps_taken.max(1) as f64;
        c.steps
            .take(policy, &direction, &mut record, previous, &mut |p| {
                observer.judge(p)
            });
        Ok(record)
    }
}
