//! A problem with a known optimum, to validate the learner: the scalar discounted linear-
//! quadratic regulator `x' = x + u`, `r = −(0.9 x² + 0.1 u²)`, `γ = 0.9`, horizon 50, `x_0 = 10`.
//! The optimal linear policy `u = K x` has the Riccati gain `K = −γ P / (R + γ P)`, where `P`
//! solves the discounted Riccati equation `P = Q + γ P − γ² P² / (R + γ P)`.

use nalgebra::DVector;
use serde::Serialize;

use crate::{
    Enac, EnacConfig, Environment, Executor, FeatureConfig, FeatureMap, GaussianPolicy, Observer,
    Safeguard, Setting, StepRule, StepSettings, Transition, UpdateRecord, Verdict, run_episode,
};

/// The regulator (Q = 0.9, R = 0.1, A = B = 1).
#[derive(Debug, Clone, PartialEq)]
pub struct Lqr {
    /// Start state x_0.
    pub x0: f64,
    /// Steps per episode.
    pub horizon: usize,
    x: f64,
    k: usize,
}

impl Default for Lqr {
    fn default() -> Self {
        Self {
            x0: 10.0,
            horizon: 50,
            x: 10.0,
            k: 0,
        }
    }
}

/// State cost Q.
pub const Q: f64 = 0.9;
/// Action cost R.
pub const R: f64 = 0.1;
/// Discount factor γ.
pub const GAMMA: f64 = 0.9;

/// The infinite-horizon discounted Riccati gain (fixed-point iteration on P).
pub fn riccati_gain() -> f64 {
    let mut p = Q;
    for _ in 0..10_000 {
        let next = Q + GAMMA * p - GAMMA * GAMMA * p * p / (R + GAMMA * p);
        if (next - p).abs() < 1e-15 {
            break;
        }
        p = next;
    }
    -GAMMA * p / (R + GAMMA * p)
}

/// The LQR's step cannot fail.
#[derive(Debug, thiserror::Error)]
#[error("the LQR never fails")]
pub struct Never;

impl Environment for Lqr {
    type Info = ();
    type Error = Never;

    fn observation_dim(&self) -> usize {
        1
    }

    fn action_dim(&self) -> usize {
        1
    }

    fn reset(&mut self, _seed: u64) -> Result<DVector<f64>, Never> {
        self.x = self.x0;
        self.k = 0;
        Ok(DVector::from_element(1, self.x))
    }

    fn step(&mut self, action: &DVector<f64>) -> Result<Transition<()>, Never> {
        let u = action[0];
        let reward = -(Q * self.x * self.x + R * u * u);
        self.x += u;
        self.k += 1;
        Ok(Transition {
            observation: DVector::from_element(1, self.x),
            reward,
            terminated: false,
            truncated: self.k >= self.horizon,
            info: (),
        })
    }
}

/// One point of the learning curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GainPoint {
    /// Episodes used so far.
    pub episodes: usize,
    /// The policy's gain after the update.
    pub gain: f64,
}

/// The outcome of [`learn`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LqrResult {
    /// The step rule used.
    pub step: LqrStep,
    /// The optimal gain from the Riccati equation.
    pub riccati_gain: f64,
    /// The gain learned.
    pub learned_gain: f64,
    /// Episodes used.
    pub episodes: usize,
    /// The gain after each update.
    pub history: Vec<GainPoint>,
}

/// How [`learn`] steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LqrStep {
    /// The thesis's `α_a w` with α_a = 0.5, 100 episodes per update (with one parameter the
    /// angle criterion of Algorithm 4-1 cannot discriminate: two scalars are parallel or
    /// opposite, so the episode count sets the estimate's accuracy).
    Thesis,
    /// The trust region in action space (δ = 0.2) with the safeguard (no fall of the
    /// deterministic return accepted), 10 episodes per update.
    TrustRegion,
}

/// The validation's starting policy: `u ~ N(θ x, 0.5²)` (σ fixed), θ = −0.5.
pub fn initial_policy() -> GaussianPolicy {
    let features = FeatureMap::new(
        FeatureConfig {
            constant: false,
            polynomial_order: 1,
            fourier_order: 0,
            bilinear: false,
        },
        &["x"],
        &[false],
    );
    let mut policy =
        GaussianPolicy::new(features, &[0.0], &[0.5], false, 1e-3).expect("valid sigma");
    policy.apply_update(&DVector::from_element(1, -0.5), 1.0);
    policy
}

/// Learns the gain with eNAC from [`initial_policy`], discounted setting γ = 0.9, stepping
/// as `step` says.
pub fn learn(step: LqrStep, updates: usize, seed: u64) -> LqrResult {
    let mut policy = initial_policy();
    let config = match step {
        LqrStep::Thesis => EnacConfig {
            setting: Setting::Discounted { gamma: GAMMA },
            steps: StepSettings {
                learning_rate: 0.5,
                ..StepSettings::THESIS
            },
            min_episodes: Some(100),
            ..EnacConfig::default()
        },
        LqrStep::TrustRegion => EnacConfig {
            setting: Setting::Discounted { gamma: GAMMA },
            min_episodes: Some(10),
            max_episodes: 10,
            steps: StepSettings {
                step: StepRule::TrustRegion { delta_rad: 0.2 },
                safeguard: Some(Safeguard {
                    noise_factor: 0.0,
                    ..Safeguard::default()
                }),
                ..StepSettings::THESIS
            },
            ..EnacConfig::default()
        },
    };
    let solver = Enac::new(config).expect("valid settings");
    struct Curve(Vec<GainPoint>, usize, Setting);
    impl crate::Judge for Curve {
        fn judge(&mut self, p: &GaussianPolicy) -> Verdict {
            let out = run_episode(&mut Lqr::default(), p, 0, false, self.2, 0.0)
                .expect("the LQR never fails");
            Verdict {
                value: out.record.target,
                failure: None,
            }
        }
    }

    impl Observer<(), UpdateRecord> for Curve {
        fn on_update(&mut self, _u: usize, r: &UpdateRecord, p: &GaussianPolicy) -> bool {
            self.1 += r.episodes.len();
            self.0.push(GainPoint {
                episodes: self.1,
                gain: p.weights()[0],
            });
            true
        }
    }
    let mut curve = Curve(Vec::new(), 0, config.setting);
    let executor = Executor {
        max_updates: updates,
        return_criterion: None,
        max_episodes: None,
        max_steps: None,
    };
    executor
        .run(
            &solver,
            &mut Lqr::default(),
            &mut policy,
            seed,
            &mut Vec::new(),
            &mut curve,
        )
        .expect("the LQR never fails");
    LqrResult {
        step,
        riccati_gain: riccati_gain(),
        learned_gain: policy.weights()[0],
        episodes: curve.1,
        history: curve.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn riccati_gain_solves_the_equation() {
        let k = riccati_gain();
        // P from K: K = −γP/(R + γP) ⇒ P = −K R / (γ (1 + K))
        let p = -k * R / (GAMMA * (1.0 + k));
        let residual = Q + GAMMA * p - GAMMA * GAMMA * p * p / (R + GAMMA * p) - p;
        assert!(residual.abs() < 1e-9);
        assert!((k + 0.899).abs() < 0.01, "{k}");
    }
}
