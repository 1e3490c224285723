//! How a gradient learner moves the policy along its direction `w` (eNAC's natural gradient,
//! the vanilla or finite-difference gradient): the step rules ([`StepRule`]) and the
//! [`Safeguard`]'s backtracking line search, shared so that these learners differ only in
//! the direction they estimate (docs/learning.md).

use nalgebra::DVector;
use serde::{Deserialize, Deserializer, Serialize};

use crate::learner::{ConfigError, Verdict};
use crate::{EpisodeRecord, GaussianPolicy, UpdateRecord};

/// How far the policy moves along a learner's direction `w` (eNAC: the natural gradient).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum StepRule {
    /// `ϑ ← ϑ + α_a w` (Algorithm 3-3, line 12): the thesis.
    Fixed,
    /// `ϑ ← ϑ + √(2κ / wᵀF̂w) · w`: a step of (approximately) `κ` in the KL divergence between
    /// the old and new distributions of an episode, `F̂ = M_ww / E` being the regression's
    /// estimate of the trajectory Fisher matrix. The step no longer depends on the reward's
    /// scale or on σ (with σ = 0.02 the thesis's fixed α_a moves the policy by
    /// `O(α_a σ² ∂Q/∂a)`, a few milliradians in 20 updates; docs/deviations.md).
    NormalizedKl {
        /// The divergence per update.
        kl: f64,
    },
    /// A trust region in action space: `w` is scaled so that the deterministic action moves
    /// by an RMS of `delta_rad` (radians, over the update's visited states and the actions),
    /// measured with the exact metric of the policy's mean on those states,
    /// `(1/(N m)) Σ_k Σ_j (∇_ϑ μ_j(s_k) · w)²`. The step no longer depends on σ or on the
    /// reward's scale; with a [`Safeguard`] δ adapts.
    TrustRegion {
        /// RMS change of the mean action per update (rad), in (0, 1].
        delta_rad: f64,
    },
}

/// A check of every step: after the update the deterministic policy is evaluated; if its
/// return falls by more than the noise, or the evaluation fails (the simulation blew up, the
/// body touched the ground), the step is halved and tried again (TRPO's backtracking line
/// search), at most `max_backtracks` times, else the update is undone. With the trust region
/// δ is halved with each backtrack and with an undone update, and grows by `grow` after a
/// step accepted at once, up to `max_delta_rad`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Safeguard {
    /// "The noise": this many standard errors of the mean of the update's episode returns.
    /// Range [0, 10].
    pub noise_factor: f64,
    /// Halvings of a rejected step before the update is undone. Range 0..=10.
    pub max_backtracks: usize,
    /// Growth of δ after a step accepted at once. Range [1, 4].
    pub grow: f64,
    /// Largest δ (rad); `None`: twice the configured one.
    pub max_delta_rad: Option<f64>,
}

impl Default for Safeguard {
    fn default() -> Self {
        Self {
            noise_factor: 1.0,
            max_backtracks: 3,
            grow: 1.5,
            max_delta_rad: None,
        }
    }
}

/// A step the safeguard rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RejectedStep {
    /// The factor the gradient was tried with.
    pub step_size: f64,
    /// The deterministic return it gave (none where the evaluation failed).
    pub value: Option<f64>,
    /// Why it was rejected.
    pub reason: String,
}

/// A direction estimated by a gradient learner and the two measures of a step along it that
/// the step rules use.
#[derive(Debug, Clone)]
pub struct Direction {
    /// The direction in parameter space (ϑ's order, [`GaussianPolicy::theta`]).
    pub w: DVector<f64>,
    /// `wᵀ F̂ w` per episode, where the learner has a Fisher estimate `F̂` (eNAC, the vanilla
    /// gradient); `None` otherwise.
    pub kl_quadratic: Option<f64>,
    /// RMS change of the deterministic action per unit step along `w` over the visited
    /// states (rad).
    pub action_rms: f64,
}

/// The settings of a gradient learner's step: the rule, the fixed rule's learning rate and
/// the optional safeguard. Each gradient learner's settings embed it flattened (its three
/// fields are the learner's own in a configuration) and read it with [`Self::read_over`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepSettings {
    /// The fixed rule's factor α (Table 5-4: α_a = 0.025). Positive.
    pub learning_rate: f64,
    /// The rule.
    pub step: StepRule,
    /// The line search, if any.
    pub safeguard: Option<Safeguard>,
}

/// The fields of [`StepSettings`] a configuration gives.
#[derive(Deserialize)]
struct GivenSteps {
    learning_rate: Option<f64>,
    step: Option<StepRule>,
    safeguard: Option<Safeguard>,
}

impl StepSettings {
    /// The thesis's step: the fixed rule of α_a = 0.025 (Table 5-4), no safeguard.
    pub const THESIS: Self = Self {
        learning_rate: 0.025,
        step: StepRule::Fixed,
        safeguard: None,
    };

    /// gaitlab's step: the trust region of δ = 0.1 rad with the default safeguard.
    pub fn trust_region() -> Self {
        Self {
            step: StepRule::TrustRegion { delta_rad: 0.1 },
            safeguard: Some(Safeguard::default()),
            ..Self::THESIS
        }
    }

    /// Reads the fields a configuration gives and takes the others from `default`: a
    /// learner's settings embed the step as `#[serde(flatten, deserialize_with = …)]`, since
    /// serde fills a flattened field from its own type's default, not the container's, and a
    /// learner's default step is its own.
    pub fn read_over<'de, D: Deserializer<'de>>(
        deserializer: D,
        default: Self,
    ) -> Result<Self, D::Error> {
        let given = GivenSteps::deserialize(deserializer)?;
        Ok(Self {
            learning_rate: given.learning_rate.unwrap_or(default.learning_rate),
            step: given.step.unwrap_or(default.step),
            safeguard: given.safeguard.or(default.safeguard),
        })
    }

    /// Checks the ranges; `has_fisher` says whether the learner can take the KL-normalized
    /// step.
    pub fn validate(&self, has_fisher: bool) -> Result<(), ConfigError> {
        let bad = |field, value: &dyn std::fmt::Debug, expected| {
            Err(ConfigError {
                field,
                value: format!("{value:?}"),
                expected,
            })
        };
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return bad("learning_rate", &self.learning_rate, "a positive number");
        }
        match self.step {
            StepRule::NormalizedKl { .. } if !has_fisher => {
                return bad(
                    "step.kind",
                    &"normalized_kl",
                    "fixed or trust_region (this learner has no Fisher estimate)",
                );
            }
            StepRule::NormalizedKl { kl } if !(kl.is_finite() && kl > 0.0) => {
                return bad("step.kl", &kl, "a positive divergence");
            }
            StepRule::TrustRegion { delta_rad }
                if !(delta_rad.is_finite() && delta_rad > 0.0 && delta_rad <= 1.0) =>
            {
                return bad(
                    "step.delta_rad",
                    &delta_rad,
                    "an RMS action change in (0, 1] rad",
                );
            }
            _ => {}
        }
        if let Some(g) = self.safeguard {
            if !(0.0..=10.0).contains(&g.noise_factor) {
                return bad("safeguard.noise_factor", &g.noise_factor, "[0, 10]");
            }
            if g.max_backtracks > 10 {
                return bad("safeguard.max_backtracks", &g.max_backtracks, "0..=10");
            }
            if !(1.0..=4.0).contains(&g.grow) {
                return bad("safeguard.grow", &g.grow, "[1, 4]");
            }
            if let Some(d) = g.max_delta_rad
                && !(d.is_finite() && d > 0.0 && d <= 1.0)
            {
                return bad("safeguard.max_delta_rad", &d, "(0, 1] rad");
            }
        }
        Ok(())
    }

    /// The trust region's configured δ (rad), if the rule has one.
    pub fn initial_delta(&self) -> Option<f64> {
        match self.step {
            StepRule::TrustRegion { delta_rad } => Some(delta_rad),
            _ => None,
        }
    }

    /// The factor of the step along `direction` by the rule; `delta_rad` is the trust
    /// region's current δ. Zero where the direction gives none.
    pub fn step_size(&self, direction: &Direction, delta_rad: f64) -> f64 {
        let ratio = |num: f64, den: f64| if den > 0.0 { num / den } else { 0.0 };
        match self.step {
            StepRule::Fixed => self.learning_rate,
            StepRule::NormalizedKl { kl } => {
                ratio(2.0 * kl, direction.kl_quadratic.unwrap_or(0.0)).sqrt()
            }
            StepRule::TrustRegion { .. } => ratio(delta_rad, direction.action_rms),
        }
    }

    /// Takes the step along `direction` and completes `record` (its episodes filled in):
    /// the rule's step, and with a safeguard the line search that takes the first
    /// acceptable one (`judge` evaluates a trial policy). The trust region's δ and the
    /// policy's deterministic return are carried from `previous`.
    pub fn take(
        &self,
        policy: &mut GaussianPolicy,
        direction: &Direction,
        record: &mut UpdateRecord,
        previous: Option<&UpdateRecord>,
        judge: &mut impl FnMut(&GaussianPolicy) -> Verdict,
    ) {
        let delta = previous.map_or(self.initial_delta(), |r| r.next_delta_rad);
        let full = self.step_size(direction, delta.unwrap_or(0.0));
        record.delta_rad = delta;
        match self.safeguard {
            None => {
                policy.apply_update(&direction.w, full);
                record.step_size = full;
                record.next_delta_rad = delta;
            }
            Some(guard) => {
                let current = previous
                    .and_then(|r| r.evaluation)
                    .unwrap_or_else(|| judge(policy).value);
                line_search(
                    guard,
                    policy,
                    &direction.w,
                    (full, delta, current),
                    record,
                    judge,
                );
            }
        }
    }
}

/// Standard error of the mean of the episodes' average rewards.
fn standard_error(episodes: &[EpisodeRecord]) -> f64 {
    let n = episodes.len() as f64;
    if n < 2.0 {
        return 0.0;
    }
    let mean = episodes.iter().map(|e| e.average_reward).sum::<f64>() / n;
    let var = episodes
        .iter()
        .map(|e| (e.average_reward - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0);
    (var / n).sqrt()
}

/// The safeguard's backtracking line search along `w` from the step `full` (trust region
/// δ `delta`), the policy's current deterministic return being `current`: the first step
/// whose evaluation is acceptable and does not fall by more than the noise is taken, each
/// rejected one halved and recorded; none acceptable leaves the policy as it was.
fn line_search(
    guard: Safeguard,
    policy: &mut GaussianPolicy,
    w: &DVector<f64>,
    (full, delta, current): (f64, Option<f64>, f64),
    record: &mut UpdateRecord,
    evaluate: &mut impl FnMut(&GaussianPolicy) -> Verdict,
) {
    let noise = guard.noise_factor * standard_error(&record.episodes);
    let mut size = full;
    for halvings in 0..=guard.max_backtracks {
        let mut trial = policy.clone();
        trial.apply_update(w, size);
        let verdict = evaluate(&trial);
        let reason = verdict.failure.or_else(|| {
            (verdict.value < current - noise).then(|| {
                format!(
                    "the return fell from {current:.4} to {:.4}, by more than the noise {noise:.4}",
                    verdict.value
                )
            })
        });
        match reason {
            None => {
                *policy = trial;
                record.step_size = size;
                record.evaluation = Some(verdict.value);
                record.next_delta_rad = delta.map(|d| {
                    if halvings == 0 {
                        (d * guard.grow).min(guard.max_delta_rad.unwrap_or(f64::INFINITY))
                    } else {
                        d * 0.5f64.powi(halvings as i32)
                    }
                });
                return;
            }
            Some(reason) => record.rejected.push(RejectedStep {
                step_size: size,
                value: verdict.value.is_finite().then_some(verdict.value),
                reason,
            }),
        }
        size *= 0.5;
    }
    record.step_size = 0.0;
    record.evaluation = Some(current);
    record.next_delta_rad = delta.map(|d| 0.5 * d);
}

#[cfg(test)]
mod tests {
    use crate::{EnacConfig, FdConfig, LearnerConfig, Safeguard, StepRule, StepSettings};

    fn read(json: &str) -> Result<LearnerConfig, serde_json::Error> {
        serde_json::from_str(json)
    }

    #[test]
    fn each_learner_keeps_its_own_default_step() {
        let LearnerConfig::Enac(e) = read(r#"{"kind": "enac"}"#).unwrap() else {
            panic!("enac")
        };
        assert_eq!(e.steps, StepSettings::THESIS);
        let LearnerConfig::Vpg(v) = read(r#"{"kind": "vpg"}"#).unwrap() else {
            panic!("vpg")
        };
        assert_eq!(v.steps, StepSettings::trust_region());
    }

    #[test]
    fn given_step_fields_replace_only_themselves() {
        let c = read(r#"{"kind": "fd", "learning_rate": 0.5, "scale": 2.0}"#).unwrap();
        let LearnerConfig::Fd(f) = c else {
            panic!("fd")
        };
        assert_eq!(f.steps.learning_rate, 0.5);
        assert_eq!(f.steps.step, FdConfig::default().steps.step);
        assert_eq!(f.scale, 2.0);
        let c = read(r#"{"kind": "enac", "safeguard": {"grow": 2.0}}"#).unwrap();
        let LearnerConfig::Enac(e) = c else {
            panic!("enac")
        };
        assert_eq!(e.steps.step, StepRule::Fixed);
        let grow = Safeguard {
            grow: 2.0,
            ..Safeguard::default()
        };
        assert_eq!(e.steps.safeguard, Some(grow));
    }

    #[test]
    fn unknown_fields_are_still_refused() {
        let e = read(r#"{"kind": "vpg", "learning_rat": 0.5}"#).unwrap_err();
        assert!(e.to_string().contains("learning_rat"), "{e}");
        let e = read(r#"{"kind": "enac", "step": {"kind": "trust_region", "delta": 1}}"#);
        let e = e.unwrap_err();
        assert!(e.to_string().contains("delta"), "{e}");
    }

    #[test]
    fn written_settings_read_back_the_same() {
        let c = EnacConfig {
            steps: StepSettings::trust_region(),
            ..EnacConfig::default()
        };
        let text = serde_json::to_string(&LearnerConfig::Enac(c)).unwrap();
        assert!(text.contains(r#""learning_rate":0.025"#), "{text}");
        assert_eq!(read(&text).unwrap(), LearnerConfig::Enac(c));
    }
}
