//! The Gaussian policy (thesis Section 4-2-1-2, Eq. 4-31..4-40).
//!
//! `a ~ N(μ(s), Σ)` with `μ_j(s) = w_jᵀ φ(s)` (one weight vector per action on the shared
//! features, Eq. 4-30) and `Σ = diag(σ_1², …)`. The parameter vector is
//! `ϑ = [w_1; …; w_m; σ_1; …; σ_m]` (Eq. 4-34), the σ part only when `learn_sigma`.
//!
//! **Guard on σ.** The gradient step (Eq. 4-38, 4-39) can push a standard deviation to zero
//! or below, where the policy stops exploring and `∇ log π` divides by zero. After every
//! update each σ is floored at `sigma_floor` (a configuration value; gaitlab uses 10% of the
//! initial σ), so the policy stays a proper, exploring Gaussian.

use nalgebra::DVector;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::FeatureMap;

/// Invalid policy settings or parameters.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PolicyError {
    #[error("expected {expected} {what}, got {got}")]
    /// A vector has the wrong length.
    Dimension {
        /// Which quantity.
        what: &'static str,
        /// Its expected length.
        expected: usize,
        /// The length given.
        got: usize,
    },
    #[error("{what} = {value}: expected a positive, finite standard deviation")]
    /// A standard deviation is not positive and finite.
    Sigma {
        /// Which quantity.
        what: &'static str,
        /// The value given.
        value: f64,
    },
}

/// A linear-in-features Gaussian policy.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianPolicy {
    features: FeatureMap,
    n_actions: usize,
    /// Row-major `n_actions × features.dim()`.
    weights: Vec<f64>,
    sigma: Vec<f64>,
    learn_sigma: bool,
    sigma_floor: f64,
}

/// The serializable parameters of a policy (for checkpoints and results).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyParams {
    /// The mean's weights: the first action's features, then the second's.
    pub weights: Vec<f64>,
    /// The standard deviations, one per action.
    pub sigma: Vec<f64>,
}

impl GaussianPolicy {
    /// A policy for `n_actions` actions with weights zero except the constant feature (index
    /// 0) set to `constants`, standard deviations `sigma`.
    pub fn new(
        features: FeatureMap,
        constants: &[f64],
        sigma: &[f64],
        learn_sigma: bool,
        sigma_floor: f64,
    ) -> Result<Self, PolicyError> {
        let n_actions = constants.len();
        if sigma.len() != n_actions {
            return Err(PolicyError::Dimension {
                what: "standard deviations",
                expected: n_actions,
                got: sigma.len(),
            });
        }
        for &value in sigma {
            if !(value.is_finite() && value > 0.0) {
                return Err(PolicyError::Sigma {
                    what: "sigma",
                    value,
                });
            }
        }
        if !(sigma_floor.is_finite() && sigma_floor > 0.0) {
            return Err(PolicyError::Sigma {
                what: "sigma_floor",
                value: sigma_floor,
            });
        }
        let d = features.dim();
        let mut weights = vec![0.0; n_actions * d];
        if d > 0 {
            for (j, &c) in constants.iter().enumerate() {
                weights[j * d] = c;
            }
        }
        Ok(Self {
            features,
            n_actions,
            weights,
            sigma: sigma.to_vec(),
            learn_sigma,
            sigma_floor,
        })
    }

    /// The feature map.
    pub fn features(&self) -> &FeatureMap {
        &self.features
    }

    /// Number of actions.
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// Number of learned parameters (dim ϑ).
    pub fn n_params(&self) -> usize {
        self.weights.len() + if self.learn_sigma { self.n_actions } else { 0 }
    }

    /// The weights, row-major by action.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The standard deviations σ.
    pub fn sigma(&self) -> &[f64] {
        &self.sigma
    }

    /// The parameters.
    pub fn params(&self) -> PolicyParams {
        PolicyParams {
            weights: self.weights.clone(),
            sigma: self.sigma.clone(),
        }
    }

    /// Restores parameters (from a checkpoint).
    pub fn set_params(&mut self, p: &PolicyParams) -> Result<(), PolicyError> {
        if p.weights.len() != self.weights.len() {
            return Err(PolicyError::Dimension {
                what: "weights",
                expected: self.weights.len(),
                got: p.weights.len(),
            });
        }
        if p.sigma.len() != self.n_actions {
            return Err(PolicyError::Dimension {
                what: "standard deviations",
                expected: self.n_actions,
                got: p.sigma.len(),
            });
        }
        self.weights.clone_from(&p.weights);
        self.sigma.clone_from(&p.sigma);
        Ok(())
    }

    /// The parameters ϑ as one flat vector, in the order of [`Self::grad_log_prob`]: the
    /// weights (row-major by action), then σ where it is learned.
    pub fn theta(&self) -> DVector<f64> {
        let sigma = if self.learn_sigma {
            &self.sigma[..]
        } else {
            &[]
        };
        DVector::from_iterator(self.n_params(), self.weights.iter().chain(sigma).copied())
    }

    /// The same policy with the mean's weights `weights` (a parameter-exploring learner's
    /// candidate); σ is kept.
    pub fn with_weights(&self, weights: &[f64]) -> Result<Self, PolicyError> {
        if weights.len() != self.weights.len() {
            return Err(PolicyError::Dimension {
                what: "weights",
                expected: self.weights.len(),
                got: weights.len(),
            });
        }
        Ok(Self {
            weights: weights.to_vec(),
            ..self.clone()
        })
    }

    /// Each weight's exploration scale: the σ of the action it belongs to, so that a
    /// parameter-space perturbation of one scale unit moves the action as much as the
    /// policy's own noise.
    pub fn weight_scale(&self) -> Vec<f64> {
        let d = self.features.dim();
        (0..self.weights.len()).map(|i| self.sigma[i / d]).collect()
    }

    /// RMS over `states` and actions of the change of the deterministic action per unit step
    /// along `w` (rad per unit, for action-space trust regions).
    pub fn mean_change_rms(&self, states: &[DVector<f64>], w: &DVector<f64>) -> f64 {
        (states
            .iter()
            .map(|s| self.mean_change(s.as_slice(), w).norm_squared())
            .sum::<f64>()
            / (states.len() * self.n_actions).max(1) as f64)
            .sqrt()
    }

    /// The deterministic policy μ(s) (Eq. 4-31).
    pub fn mean(&self, s: &[f64]) -> DVector<f64> {
        let phi = self.features.eval(s);
        self.mean_from(&phi)
    }

    fn mean_from(&self, phi: &[f64]) -> DVector<f64> {
        let d = phi.len();
        DVector::from_fn(self.n_actions, |j, _| {
            self.weights[j * d..(j + 1) * d]
                .iter()
                .zip(phi)
                .map(|(w, f)| w * f)
                .sum()
        })
    }

    /// An action `a = μ(s) + σ ε`, ε standard normal (Eq. 4-32).
    pub fn sample(&self, s: &[f64], rng: &mut impl Rng) -> DVector<f64> {
        let mut a = self.mean(s);
        for (j, x) in a.iter_mut().enumerate() {
            let e: f64 = StandardNormal.sample(rng);
            *x += self.sigma[j] * e;
        }
        a
    }

    /// `log π(a | s)` (Eq. 4-35).
    pub fn log_prob(&self, s: &[f64], a: &DVector<f64>) -> f64 {
        let mu = self.mean(s);
        (0..self.n_actions)
            .map(|j| {
                let z = (a[j] - mu[j]) / self.sigma[j];
                -0.5 * z * z - self.sigma[j].ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
            })
            .sum()
    }

    /// `∇_ϑ log π(a | s)` (Eq. 4-36..4-40), in the order of the parameters.
    pub fn grad_log_prob(&self, s: &[f64], a: &DVector<f64>) -> DVector<f64> {
        let phi = self.features.eval(s);
        let mu = self.mean_from(&phi);
        let d = phi.len();
        let mut g = DVector::zeros(self.n_params());
        for j in 0..self.n_actions {
            let diff = a[j] - mu[j];
            let s2 = self.sigma[j] * self.sigma[j];
            for (k, f) in phi.iter().enumerate() {
                g[j * d + k] = diff / s2 * f;
            }
            if self.learn_sigma {
                g[self.weights.len() + j] =
                    -1.0 / self.sigma[j] + diff * diff / (s2 * self.sigma[j]);
            }
        }
        g
    }

    /// The change of the deterministic action μ(s) per unit step along the parameter
    /// direction `w` (its weight part; μ is linear in the weights).
    pub fn mean_change(&self, s: &[f64], w: &DVector<f64>) -> DVector<f64> {
        let phi = self.features.eval(s);
        let d = phi.len();
        DVector::from_fn(self.n_actions, |j, _| {
            (0..d).map(|k| w[j * d + k] * phi[k]).sum()
        })
    }

    /// `ϑ ← ϑ + α w` (Algorithm 3-3, line 12), then the σ floor.
    pub fn apply_update(&mut self, w: &DVector<f64>, alpha: f64) {
        let nw = self.weights.len();
        for (p, dw) in self.weights.iter_mut().zip(w.iter()) {
            *p += alpha * dw;
        }
        if self.learn_sigma {
            for j in 0..self.n_actions {
                self.sigma[j] = (self.sigma[j] + alpha * w[nw + j]).max(self.sigma_floor);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FeatureConfig;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn policy() -> GaussianPolicy {
        let f = FeatureMap::new(
            FeatureConfig::default(),
            &["x", "v", "a"],
            &[false, false, true],
        );
        let mut p = GaussianPolicy::new(f, &[0.4, -0.4], &[0.02, 0.03], true, 1e-3).unwrap();
        for (k, w) in p.weights.iter_mut().enumerate() {
            *w += 0.01 * (k as f64).sin();
        }
        p
    }

    #[test]
    fn log_likelihood_gradient_matches_finite_differences() {
        let p = policy();
        let s = [0.3, -1.2, 2.0];
        let a = DVector::from_vec(vec![0.43, -0.41]);
        let g = p.grad_log_prob(&s, &a);
        let h = 1e-7;
        for k in 0..p.n_params() {
            let mut plus = p.clone();
            let mut minus = p.clone();
            let mut e = DVector::zeros(p.n_params());
            e[k] = 1.0;
            plus.apply_update(&e, h);
            minus.apply_update(&e, -h);
            let fd = (plus.log_prob(&s, &a) - minus.log_prob(&s, &a)) / (2.0 * h);
            assert!(
                (fd - g[k]).abs() < 1e-4 * (1.0 + g[k].abs()),
                "param {k}: {fd} vs {}",
                g[k]
            );
        }
    }

    #[test]
    fn mean_change_is_the_derivative_of_the_mean() {
        let p = policy();
        let s = [0.3, -1.2, 2.0];
        let w = DVector::from_fn(p.n_params(), |k, _| (k as f64 * 0.7).cos());
        let mut moved = p.clone();
        moved.apply_update(&w, 1e-3);
        let fd = (moved.mean(&s) - p.mean(&s)) / 1e-3;
        assert!((fd - p.mean_change(&s, &w)).norm() < 1e-9);
    }

    #[test]
    fn sigma_is_floored() {
        let mut p = policy();
        let mut w = DVector::zeros(p.n_params());
        let n = p.n_params();
        w[n - 1] = -100.0;
        p.apply_update(&w, 1.0);
        assert_eq!(p.sigma()[1], 1e-3);
        assert!(GaussianPolicy::new(p.features.clone(), &[0.0], &[0.0], true, 1e-3).is_err());
    }

    #[test]
    fn sampling_is_seeded_and_centred() {
        let p = policy();
        let s = [0.1, 0.2, 0.3];
        let mut r1 = ChaCha8Rng::seed_from_u64(5);
        let mut r2 = ChaCha8Rng::seed_from_u64(5);
        assert_eq!(p.sample(&s, &mut r1), p.sample(&s, &mut r2));
        let mu = p.mean(&s);
        let n = 4000;
        let mean: f64 = (0..n).map(|_| p.sample(&s, &mut r1)[0]).sum::<f64>() / n as f64;
        assert!((mean - mu[0]).abs() < 4.0 * 0.02 / (n as f64).sqrt());
    }
}
