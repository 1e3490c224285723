//! The finite-difference gradient (Peters and Schaal 2008, "Reinforcement learning of motor
//! skills with policy gradients", Section 2.1) with central differences: the deterministic
//! returns of `P` mirrored pairs of weights `θ ± Δθ_i` are measured from the same start
//! (common random numbers), and the gradient is the least-squares fit of
//! `(J(θ + Δθ_i) − J(θ − Δθ_i)) / 2 ≈ Δθ_iᵀ g` (the one-sided fit against `J(θ)` is biased by
//! the curvature: near an optimum it points off by `O(|Δθ|)`). The perturbations are Gaussian,
//! each weight scaled by its action's σ ([`GaussianPolicy::weight_scale`]) times `scale`. The
//! step is one of the [`StepRule`]s with the optional [`Safeguard`], as for eNAC.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Deserializer, Serialize};

use crate::explore::{episode_return, mirrored_pair, noise, normal};
use crate::learner::{ConfigError, LearnError, Learner, Observer, UpdateId};
use crate::step::{Direction, StepSettings};
use crate::vpg::{check_episodes, check_setting};
use crate::{Environment, GaussianPolicy, Setting, UpdateRecord};

/// The finite-difference learner's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FdConfig {
    /// The return setting.
    pub setting: Setting,
    /// Mirrored pairs of perturbed episodes per update (two episodes each). Range
    /// 1..=100000.
    pub perturbations: usize,
    /// Perturbation size in units of the policy's σ. Range (0, 100].
    pub scale: f64,
    /// The step along the gradient: `learning_rate` (the fixed rule's α), `step` and the
    /// line search `safeguard`.
    #[serde(flatten, deserialize_with = "fd_steps")]
    pub steps: StepSettings,
}

impl Default for FdConfig {
    /// Three pairs of one σ, the trust region of δ = 0.1 rad with the safeguard.
    fn default() -> Self {
        Self {
            setting: Setting::AverageReward,
            perturbations: 3,
            scale: 1.0,
            steps: StepSettings::trust_region(),
        }
    }
}

/// The finite-difference learner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiniteDifference {
    config: FdConfig,
}

impl FiniteDifference {
    /// A learner; checks the settings.
    pub fn new(config: FdConfig) -> Result<Self, ConfigError> {
        check_episodes(config.perturbations, 1).map_err(|e| ConfigError {
            field: "perturbations",
            ..e
        })?;
        check_setting(config.setting)?;
        check_scale("scale", config.scale)?;
        config.steps.validate(false)?;
        Ok(Self { config })
    }
}

/// Checks a perturbation size in units of σ: (0, 100].
pub(crate) fn check_scale(field: &'static str, value: f64) -> Result<(), ConfigError> {
    if value > 0.0 && value <= 100.0 {
        return Ok(());
    }
    Err(ConfigError {
        field,
        value: format!("{value:?}"),
        expected: "a size in (0, 100] policy standard deviations",
    })
}

/// The step's fields as given, the others [`FdConfig`]'s default.
fn fd_steps<'de, D: Deserializer<'de>>(d: D) -> Result<StepSettings, D::Error> {
    StepSettings::read_over(d, FdConfig::default().steps)
}

impl Learner for FiniteDifference {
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
        let theta = DVector::from_column_slice(policy.weights());
        let scale = DVector::from_vec(policy.weight_scale()) * c.scale;
        let mut rng = noise(id);
        let mut record = UpdateRecord::empty();
        let mut dtheta = DMatrix::zeros(c.perturbations, theta.len());
        let mut dj = DVector::zeros(c.perturbations);
        let mut episodes = Vec::new();
        for i in 0..c.perturbations {
            let delta = normal(&mut rng, theta.len()).component_mul(&scale);
            let r = mirrored_pair(
                env,
                policy,
                (&theta, &delta),
                (id, i, 0),
                c.setting,
                (&mut *observer, &mut episodes),
            )?;
            dtheta.set_row(i, &delta.transpose());
            dj[i] = 0.5 * (r[0] - r[1]);
        }
        let total: f64 = episodes.iter().map(|o| episode_return(o, c.setting)).sum();
        let visited: Vec<DVector<f64>> = episodes
            .iter()
            .flat_map(|o| o.observations.clone())
            .collect();
        record.episodes = episodes.into_iter().map(|o| o.record).collect();
        let g = dtheta
            .svd(true, true)
            .solve(&dj, 1e-12)
            .expect("U and V were computed");
        if !g.iter().all(|v| v.is_finite()) {
            return Err(LearnError::NonFinite { update: id.update });
        }
        let w = g.resize_vertically(policy.n_params(), 0.0);
        let direction = Direction {
            kl_quadratic: None,
            action_rms: policy.mean_change_rms(&visited, &w),
            w,
        };
        record.gradient = direction.w.iter().copied().collect();
        record.mean_reward = total / (2 * c.perturbations) as f64;
        c.steps
            .take(policy, &direction, &mut record, previous, &mut |p| {
                observer.judge(p)
            });
        Ok(record)
    }
}
