//! One parameter update of the episodic Natural Actor-Critic (Algorithm 3-3, Eq. 3-55..3-62)
//! with the stopping criterion of Algorithm 4-1.
//!
//! Per episode `e`: `Ψ_e = [Σ_k γ^k ∇_ϑ log π(a_k|s_k); 1]` and `R_e = Σ_k γ^k r_k` (discounted,
//! Eq. 3-59) or `R_e = Σ_k (r_k − Ĵ)` (average reward, Ĵ the average reward per step of the
//! previous update's episodes, 0 at first); `M_e = Σ Ψ Ψᵀ`, `b_e = Σ Ψ R` (Eq. 3-61); and
//! `[w_e; v_e]` solves `M_e x = b_e` (Eq. 3-62). The update is taken when the angle between
//! `w_e` and `w_{e−τ_w}` is below `ε_w` (Eq. 4-41, Algorithm 4-1), at the earliest after
//! `min_episodes` episodes and at the latest after `max_episodes`: `ϑ ← ϑ + α_a w_e`.
//!
//! **The regression.** With fewer episodes than parameters `M_e` is singular, and the thesis's
//! plain inverse (or an unguarded pseudo-inverse) returns garbage there. gaitlab solves by
//! a singular value decomposition that drops singular values below `1e-10 σ_max` (the
//! minimum-norm least-squares solution, always defined), or, as an option, by ridge
//! regression `(M + λ I_w) x = b` (λ on the gradient part only), which the thesis's Chapter 6
//! asks for. By default the angle criterion is only consulted once there are more episodes
//! than unknowns, so that `w` is a determined estimate.
//!
//! **The step.** [`StepRule::Fixed`] is the thesis's `α_a w`; [`StepRule::NormalizedKl`]
//! scales `w` to a fixed divergence between successive policies; [`StepRule::TrustRegion`]
//! to a fixed RMS change of the deterministic action on the visited states (docs/learning.md
//! says why the thesis's step does not move the policy). A [`Safeguard`] checks every step
//! (a backtracking line search in [`Enac`]'s update).
//!
//! [`StepRule::Fixed`]: crate::StepRule::Fixed
//! [`StepRule::NormalizedKl`]: crate::StepRule::NormalizedKl
//! [`StepRule::TrustRegion`]: crate::StepRule::TrustRegion
//! [`Safeguard`]: crate::Safeguard
//!
//! **The thesis's estimator** (its listing): [`Baseline::RunningMean`], the pseudo-inverse
//! with Matlab's tolerance ([`Regression::MatlabPinv`]) and `min_episodes` at the angle
//! criterion's horizon.

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Deserializer, Serialize};

use crate::learner::{ConfigError, LearnError, Learner, Observer, UpdateId, UpdateStats};
use crate::step::{Direction, RejectedStep, StepSettings};
use crate::{Environment, GaussianPolicy, episode_seed};

/// The return setting (Section 3-1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Setting {
    /// Discounted return with factor γ.
    Discounted {
        /// Discount factor γ, in (0, 1].
        gamma: f64,
    },
    /// Average reward (the thesis's experiments, Section 5-1).
    AverageReward,
}

/// How `M x = b` is solved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Regression {
    /// Minimum-norm least squares by SVD (default).
    PseudoInverse,
    /// Ridge regression with `λ` on the gradient part.
    Ridge {
        /// Ridge parameter λ > 0, added to the gradient part of M.
        lambda: f64,
    },
    /// The pseudo-inverse with Matlab's default tolerance, `max(n) · ε · σ_max` (the
    /// thesis's listing uses `pinv`).
    MatlabPinv,
}

/// The baseline `Ĵ` of the average-reward setting, `R_e = Σ_k (r_k − Ĵ)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Baseline {
    /// The average reward per step of the previous update's episodes (0 at first).
    #[default]
    PreviousUpdate,
    /// The running mean of the average rewards of this update's episodes so far, the
    /// current one included (the thesis's listing).
    RunningMean,
}

/// eNAC settings; the defaults are the thesis's (Table 5-2, 5-4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnacConfig {
    /// The return setting.
    pub setting: Setting,
    /// Threshold ε_w on the angle between gradient estimates (degrees; Table 5-2: 10°).
    pub angle_threshold_deg: f64,
    /// Horizon τ_w of the angle criterion (episodes; Table 5-2: 4).
    pub angle_horizon: usize,
    /// Episodes before the angle criterion is consulted; `None`: one more than the number
    /// of unknowns (dim ϑ + 1), so that the regression is determined.
    pub min_episodes: Option<usize>,
    /// Cap on episodes per update (the update is then taken with the last estimate).
    pub max_episodes: usize,
    /// The regression.
    pub regression: Regression,
    /// The baseline of the average-reward setting.
    pub baseline: Baseline,
    /// The step along `w`: `learning_rate` (the actor's α_a, Table 5-4: 0.025), `step` (the
    /// thesis: the fixed rule) and the check of every step `safeguard` (none: the thesis).
    #[serde(flatten, deserialize_with = "enac_steps")]
    pub steps: StepSettings,
}

impl Default for EnacConfig {
    fn default() -> Self {
        Self {
            setting: Setting::AverageReward,
            angle_threshold_deg: 10.0,
            angle_horizon: 4,
            min_episodes: None,
            max_episodes: 200,
            regression: Regression::PseudoInverse,
            baseline: Baseline::PreviousUpdate,
            steps: StepSettings::THESIS,
        }
    }
}

/// The step's fields as given, the others [`EnacConfig`]'s default.
fn enac_steps<'de, D: Deserializer<'de>>(d: D) -> Result<StepSettings, D::Error> {
    StepSettings::read_over(d, EnacConfig::default().steps)
}

/// One episode's summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// The seed the environment was reset with (and the exploration noise drawn from).
    pub seed: u64,
    /// Average reward per step, the thesis's "return" in the average setting.
    pub average_reward: f64,
    /// The regression target R_e.
    pub target: f64,
    /// Steps (samples).
    pub steps: usize,
    /// The environment's constraint value at the episode's end
    /// ([`crate::Environment::constraint`]); none without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constraint: Option<f64>,
}

/// What an episode produced.
#[derive(Debug, Clone)]
pub struct EpisodeOutcome<I> {
    /// The episode's record.
    pub record: EpisodeRecord,
    /// `Σ_k γ^k ∇ log π` (zero without exploration).
    pub psi: DVector<f64>,
    /// Observations s_0 … s_{N−1} at which the actions were taken.
    pub observations: Vec<DVector<f64>>,
    /// The actions.
    pub actions: Vec<DVector<f64>>,
    /// The rewards.
    pub rewards: Vec<f64>,
    /// The step infos.
    pub infos: Vec<I>,
}

/// One parameter update's record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UpdateRecord {
    /// The episodes used.
    pub episodes: Vec<EpisodeRecord>,
    /// Whether the angle criterion was met (else the episode cap was reached).
    pub converged: bool,
    /// The last angle between `w_e` and `w_{e−τ_w}` (degrees), if computed.
    pub angle_deg: Option<f64>,
    /// The natural gradient `w` applied.
    pub gradient: Vec<f64>,
    /// The critic's constant `v`.
    pub baseline_value: f64,
    /// The factor the gradient was applied with (α_a, or the normalized step's).
    pub step_size: f64,
    /// The average reward per step over the update's episodes (Ĵ of the next update).
    pub mean_reward: f64,
    /// The trust region's δ (rad) this update used, if the step rule has one.
    #[serde(default)]
    pub delta_rad: Option<f64>,
    /// The δ of the next update (the safeguard adapts it).
    #[serde(default)]
    pub next_delta_rad: Option<f64>,
    /// Steps the safeguard rejected, in the order tried.
    #[serde(default)]
    pub rejected: Vec<RejectedStep>,
    /// The deterministic return after the update, when the safeguard evaluated it.
    #[serde(default)]
    pub evaluation: Option<f64>,
}

impl UpdateStats for UpdateRecord {
    fn episodes(&self) -> &[EpisodeRecord] {
        &self.episodes
    }
    fn converged(&self) -> bool {
        self.converged
    }
    fn angle_deg(&self) -> Option<f64> {
        self.angle_deg
    }
    fn rejected_steps(&self) -> usize {
        self.rejected.len()
    }
}

/// The deterministic policy's episode from `env.reset(seed)`: the mean action at every
/// step, nothing explored (its average reward does not depend on the return setting).
pub fn run_deterministic<E: Environment>(
    env: &mut E,
    policy: &GaussianPolicy,
    seed: u64,
) -> Result<EpisodeOutcome<E::Info>, E::Error> {
    run_episode(env, policy, seed, false, Setting::AverageReward, 0.0)
}

/// Runs one episode from `env.reset(seed)`; with `explore`, actions are drawn from the
/// policy (noise seeded by `seed` too) and `Σ ∇ log π` accumulated, otherwise the
/// deterministic policy acts. `baseline` is Ĵ (average-reward setting).
pub fn run_episode<E: Environment>(
    env: &mut E,
    policy: &GaussianPolicy,
    seed: u64,
    explore: bool,
    setting: Setting,
    baseline: f64,
) -> Result<EpisodeOutcome<E::Info>, E::Error> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x005E_ED0F_E01A_C710);
    let mut s = env.reset(seed)?;
    let mut psi = DVector::zeros(policy.n_params());
    let (mut target, mut discount, mut total) = (0.0, 1.0, 0.0);
    let mut out = EpisodeOutcome {
        record: EpisodeRecord {
            seed,
            average_reward: 0.0,
            target: 0.0,
            steps: 0,
            constraint: None,
        },
        psi: DVector::zeros(0),
        observations: Vec::new(),
        actions: Vec::new(),
        rewards: Vec::new(),
        infos: Vec::new(),
    };
    loop {
        let a = if explore {
            policy.sample(s.as_slice(), &mut rng)
        } else {
            policy.mean(s.as_slice())
        };
        if explore {
            psi += discount * policy.grad_log_prob(s.as_slice(), &a);
        }
        let t = env.step(&a)?;
        total += t.reward;
        target += match setting {
            Setting::Discounted { .. } => discount * t.reward,
            Setting::AverageReward => t.reward - baseline,
        };
        if let Setting::Discounted { gamma } = setting {
            discount *= gamma;
        }
        out.observations
            .push(std::mem::replace(&mut s, t.observation));
        out.actions.push(a);
        out.rewards.push(t.reward);
        out.infos.push(t.info);
        if t.terminated || t.truncated {
            break;
        }
    }
    let n = out.rewards.len();
    out.record.average_reward = total / n as f64;
    out.record.target = target;
    out.record.steps = n;
    out.record.constraint = env.constraint();
    out.psi = psi;
    Ok(out)
}

/// What [`Enac::estimate`] found: the update's record (its step not yet chosen) and the
/// natural gradient `w` with the measures of a step along it.
#[derive(Debug, Clone)]
pub struct Estimate {
    /// The update's record, its step not yet taken.
    pub record: UpdateRecord,
    /// The natural gradient w (Eq. 3-62), `wᵀ F̂ w` per episode (`F̂ = M_ww`, the
    /// regression's trajectory Fisher estimate) and the RMS action change per unit step.
    pub direction: Direction,
}

/// The eNAC solver: its settings only; [`Enac::estimate`] reads the policy and returns the
/// update's estimate, the executor applies it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Enac {
    config: EnacConfig,
}

impl Enac {
    /// A solver; checks the settings.
    pub fn new(config: EnacConfig) -> Result<Self, ConfigError> {
        let c = &config;
        let bad = |field, value: &dyn std::fmt::Debug, expected| {
            Err(ConfigError {
                field,
                value: format!("{value:?}"),
                expected,
            })
        };
        if !(c.angle_threshold_deg > 0.0 && c.angle_threshold_deg <= 180.0) {
            return bad(
                "angle_threshold_deg",
                &c.angle_threshold_deg,
                "(0, 180] degrees",
            );
        }
        if c.angle_horizon == 0 {
            return bad("angle_horizon", &c.angle_horizon, "at least 1");
        }
        if !(1..=100_000).contains(&c.max_episodes) {
            return bad(
                "max_episodes",
                &c.max_episodes,
                "1..=100000 episodes per update",
            );
        }
        if let Setting::Discounted { gamma } = c.setting
            && !(gamma > 0.0 && gamma <= 1.0)
        {
            return bad("setting.gamma", &gamma, "(0, 1]");
        }
        c.steps.validate(true)?;
        if let Regression::Ridge { lambda } = c.regression
            && !(lambda.is_finite() && lambda > 0.0)
        {
            return bad("regression.lambda", &lambda, "a positive number");
        }
        Ok(Self { config })
    }

    /// The settings.
    pub fn config(&self) -> &EnacConfig {
        &self.config
    }

    fn solve(&self, m: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
        match self.config.regression {
            Regression::PseudoInverse | Regression::MatlabPinv => {
                let svd = m.clone().svd(true, true);
                let scale = match self.config.regression {
                    Regression::MatlabPinv => m.nrows() as f64 * f64::EPSILON,
                    _ => 1e-10,
                };
                let tol = scale * svd.singular_values.max();
                Some(svd.solve(b, tol).expect("U and V were computed"))
            }
            Regression::Ridge { lambda } => {
                let mut a = m.clone();
                let n = a.nrows();
                for i in 0..n - 1 {
                    a[(i, i)] += lambda;
                }
                match a.clone().cholesky() {
                    Some(c) => Some(c.solve(b)),
                    None => a.lu().solve(b),
                }
            }
        }
    }

    /// The episodes and the gradient of one parameter update (Algorithm 3-3 lines 2-11):
    /// episodes with seeds `episode_seed(run_seed, update, e)`, the regression after each,
    /// the angle criterion. `baseline` is Ĵ of [`Baseline::PreviousUpdate`].
    /// `on_episode(e, outcome)` is called after every episode. The policy is not changed:
    /// [`StepSettings::step_size`] and [`GaussianPolicy::apply_update`] (or the executor's
    /// safeguard) take the step.
    pub fn estimate<E: Environment>(
        &self,
        env: &mut E,
        policy: &GaussianPolicy,
        run_seed: u64,
        update: usize,
        baseline: f64,
        mut on_episode: impl FnMut(usize, &EpisodeOutcome<E::Info>),
    ) -> Result<Estimate, LearnError<E::Error>> {
        let c = &self.config;
        let n = policy.n_params();
        let min_episodes = c.min_episodes.unwrap_or(n + 2).max(c.angle_horizon + 1);
        let mut m = DMatrix::zeros(n + 1, n + 1);
        let mut b = DVector::zeros(n + 1);
        let mut history: Vec<DVector<f64>> = Vec::new();
        let mut episodes = Vec::new();
        let mut visited = Vec::new();
        let (mut reward_sum, mut steps) = (0.0, 0usize);
        let mut angle_deg = None;
        let mut converged = false;
        let mut x = DVector::zeros(n + 1);
        for e in 0..c.max_episodes {
            let seed = episode_seed(run_seed, update as u64, e as u64);
            let mut out =
                run_episode(env, policy, seed, true, c.setting, baseline).map_err(|source| {
                    LearnError::Environment {
                        update,
                        episode: e,
                        source,
                    }
                })?;
            if c.baseline == Baseline::RunningMean && c.setting == Setting::AverageReward {
                let running = (episodes
                    .iter()
                    .map(|r: &EpisodeRecord| r.average_reward)
                    .sum::<f64>()
                    + out.record.average_reward)
                    / (episodes.len() + 1) as f64;
                out.record.target = out.rewards.iter().map(|r| r - running).sum();
            }
            on_episode(e, &out);
            let mut psi = out.psi.clone().resize_vertically(n + 1, 0.0);
            psi[n] = 1.0;
            m.ger(1.0, &psi, &psi, 1.0);
            b.axpy(out.record.target, &psi, 1.0);
            reward_sum += out.record.average_reward * out.record.steps as f64;
            steps += out.record.steps;
            episodes.push(out.record);
            visited.extend(out.observations);
            x = self.solve(&m, &b).ok_or(LearnError::Singular { update })?;
            let w = x.rows(0, n).into_owned();
            if e + 1 > c.angle_horizon {
                let old = &history[e - c.angle_horizon];
                let cos = w.dot(old) / (w.norm() * old.norm());
                let angle = cos.clamp(-1.0, 1.0).acos().to_degrees();
                if angle.is_finite() {
                    angle_deg = Some(angle);
                    if e + 1 >= min_episodes && angle < c.angle_threshold_deg {
                        converged = true;
                        history.push(w);
                        break;
                    }
                }
            }
            history.push(w);
        }
        let w = history.last().expect("at least one episode").clone();
        if !w.iter().all(|v| v.is_finite()) {
            return Err(LearnError::NonFinite { update });
        }
        let fisher = m.view((0, 0), (n, n));
        let direction = Direction {
            kl_quadratic: Some(w.dot(&(fisher * &w)) / episodes.len() as f64),
            action_rms: policy.mean_change_rms(&visited, &w),
            w: w.clone(),
        };
        Ok(Estimate {
            record: UpdateRecord {
                episodes,
                converged,
                angle_deg,
                gradient: w.iter().copied().collect(),
                baseline_value: x[n],
                step_size: 0.0,
                mean_reward: reward_sum / steps.max(1) as f64,
                delta_rad: None,
                next_delta_rad: None,
                rejected: Vec::new(),
                evaluation: None,
            },
            direction,
        })
    }
}

impl Learner for Enac {
    type Record = UpdateRecord;

    /// One eNAC update: the estimate (the baseline is the previous update's average reward
    /// per step), the step rule's step along `w`, and, with a [`crate::Safeguard`], the line
    /// search that takes the first acceptable step (the trust region's δ carried in the
    /// records).
    fn update<E: Environment>(
        &self,
        env: &mut E,
        policy: &mut GaussianPolicy,
        id: UpdateId,
        previous: Option<&UpdateRecord>,
        observer: &mut impl Observer<E::Info, UpdateRecord>,
    ) -> Result<UpdateRecord, LearnError<E::Error>> {
        let baseline = previous.map_or(0.0, |r| r.mean_reward);
        let UpdateId { run_seed, update } = id;
        let estimate = self.estimate(env, policy, run_seed, update, baseline, |e, out| {
            observer.on_episode(update, e, out);
        })?;
        let mut record = estimate.record;
        self.config.steps.take(
            policy,
            &estimate.direction,
            &mut record,
            previous,
            &mut |p| observer.judge(p),
        );
        Ok(record)
    }
}

impl UpdateRecord {
    /// A record with no episodes and no step yet.
    pub(crate) fn empty() -> Self {
        Self {
            episodes: Vec::new(),
            converged: false,
            angle_deg: None,
            gradient: Vec::new(),
            baseline_value: 0.0,
            step_size: 0.0,
            mean_reward: 0.0,
            delta_rad: None,
            next_delta_rad: None,
            rejected: Vec::new(),
            evaluation: None,
        }
    }
}
