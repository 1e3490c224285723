//! CMA-ES, the (μ/μ_w, λ) covariance matrix adaptation evolution strategy (Hansen 2016, "The
//! CMA Evolution Strategy: A Tutorial", arXiv:1604.00772, Table 1 and Eq. 9-47 with the
//! default constants of its Appendix A), maximising the deterministic policy's return over
//! the mean weights. The search runs in weights scaled by [`GaussianPolicy::weight_scale`]
//! (one unit: one σ of the weight's action), from step size `sigma0`. One generation is one
//! update: λ candidates, one episode each, all from the generation's one start (common
//! random numbers: the ranking compares the policies, not the starts).
//!
//! Written here rather than taken from the `cmaes` crate: a run is checkpointed after every
//! update and must resume bit for bit, so the whole search state (mean, step size, paths,
//! covariance, generation) is part of the update's record ([`CmaState`]), and the candidates
//! are drawn from the run's seeded stream; the crate keeps its state and generator inside its
//! optimiser.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::{Deserialize, Serialize};

use crate::explore::{candidate, noise, normal};
use crate::fd::check_scale;
use crate::learner::{ConfigError, LearnError, Learner, Observer, UpdateId, UpdateStats};
use crate::vpg::check_setting;
use crate::{Environment, EpisodeRecord, GaussianPolicy, Setting};

/// CMA-ES's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CmaesConfig {
    /// The return setting.
    pub setting: Setting,
    /// λ, candidates per generation; `None`: `4 + ⌊3 ln n⌋` (at least 4). Range 2..=10000.
    pub population: Option<usize>,
    /// The initial step size in units of the policy's σ. Range (0, 100].
    pub sigma0: f64,
}

impl Default for CmaesConfig {
    /// Hansen's population size, σ₀ of one policy σ.
    fn default() -> Self {
        Self {
            setting: Setting::AverageReward,
            population: None,
            sigma0: 1.0,
        }
    }
}

/// The search state after a generation (scaled weights).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CmaState {
    /// The mean m.
    pub mean: Vec<f64>,
    /// The step size σ.
    pub sigma: f64,
    /// The covariance C, row-major.
    pub covariance: Vec<f64>,
    /// The evolution path of σ, p_σ.
    pub path_sigma: Vec<f64>,
    /// The evolution path of C, p_c.
    pub path_c: Vec<f64>,
    /// Generations so far.
    pub generation: usize,
}

/// One generation's record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CmaesRecord {
    /// The candidates' episodes.
    pub episodes: Vec<EpisodeRecord>,
    /// The search state after the generation.
    pub state: CmaState,
}

impl UpdateStats for CmaesRecord {
    fn episodes(&self) -> &[EpisodeRecord] {
        &self.episodes
    }
    fn converged(&self) -> bool {
        false
    }
}

/// The CMA-ES learner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cmaes {
    config: CmaesConfig,
}

impl Cmaes {
    /// A learner; checks the settings.
    pub fn new(config: CmaesConfig) -> Result<Self, ConfigError> {
        check_setting(config.setting)?;
        check_scale("sigma0", config.sigma0)?;
        if let Some(l) = config.population
            && !(2..=10_000).contains(&l)
        {
            return Err(ConfigError {
                field: "population",
                value: l.to_string(),
                expected: "2..=10000 candidates per generation",
            });
        }
        Ok(Self { config })
    }
}

impl CmaesConfig {
    /// λ for `n` weights.
    pub fn population(&self, n: usize) -> usize {
        self.population
            .unwrap_or_else(|| (4 + (3.0 * (n as f64).ln()).floor() as usize).max(4))
    }
}

/// The strategy's constants for dimension `n` and population `lambda` (Hansen 2016, Appendix A).
struct Constants {
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
}

impl Constants {
    fn new(n: usize, lambda: usize) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (0..mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln())
            .collect();
        let total: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / total).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        Self {
            c_sigma,
            d_sigma: 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma,
            c_c: (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf),
            c_1,
            c_mu: (1.0 - c_1)
                .min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff)),
            chi_n: nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf)),
            weights,
            mu_eff,
        }
    }
}

impl CmaState {
    fn start(mean: DVector<f64>, sigma: f64) -> Self {
        let n = mean.len();
        Self {
            mean: mean.iter().copied().collect(),
            sigma,
            covariance: DMatrix::<f64>::identity(n, n).iter().copied().collect(),
            path_sigma: vec![0.0; n],
            path_c: vec![0.0; n],
            generation: 0,
        }
    }
}

impl Learner for Cmaes {
    type Record = CmaesRecord;

    fn update<E: Environment>(
        &self,
        env: &mut E,
        policy: &mut GaussianPolicy,
        id: UpdateId,
        previous: Option<&CmaesRecord>,
        observer: &mut impl Observer<E::Info, CmaesRecord>,
    ) -> Result<CmaesRecord, LearnError<E::Error>> {
        let unit = DVector::from_vec(policy.weight_scale());
        let state = previous.map_or_else(
            || {
                let m = DVector::from_column_slice(policy.weights()).component_div(&unit);
                CmaState::start(m, self.config.sigma0)
            },
            |r| r.state.clone(),
        );
        let n = state.mean.len();
        let lambda = self.config.population(n);
        let k = Constants::new(n, lambda);
        let m = DVector::from_column_slice(&state.mean);
        let c = DMatrix::from_row_slice(n, n, &state.covariance);
        let eigen = SymmetricEigen::new(c.clone());
        let d = eigen.eigenvalues.map(|v| v.max(0.0).sqrt());
        let b = &eigen.eigenvectors;
        let mut rng = noise(id);
        let mut candidates = Vec::new();
        let mut episodes = Vec::new();
        for e in 0..lambda {
            let y = b * normal(&mut rng, n).component_mul(&d);
            let x = &m + state.sigma * &y;
            let (j, out) = candidate(
                env,
                policy,
                x.component_mul(&unit).as_slice(),
                (id, e, 0),
                self.config.setting,
                observer,
            )?;
            episodes.push(out.record);
            candidates.push((j, y));
        }
        // best first; NaN returns (none from a valid episode) last, ties by index
        let mut order: Vec<usize> = (0..lambda).collect();
        order.sort_by(|&i, &j| candidates[j].0.total_cmp(&candidates[i].0));
        let mut y_w = DVector::zeros(n);
        for (w, &i) in k.weights.iter().zip(&order) {
            y_w += *w * &candidates[i].1;
        }
        let next = self.adapt(&state, &k, (&c, &eigen), &y_w, &order, &candidates);
        if !(next.mean.iter().all(|v| v.is_finite()) && next.sigma.is_finite()) {
            return Err(LearnError::NonFinite { update: id.update });
        }
        let weights = DVector::from_column_slice(&next.mean).component_mul(&unit);
        *policy = policy
            .with_weights(weights.as_slice())
            .expect("same number of weights");
        Ok(CmaesRecord {
            episodes,
            state: next,
        })
    }
}

impl Cmaes {
    /// The new mean, paths, step size and covariance (Hansen 2016, Eq. 41-47 with c_m = 1).
    fn adapt(
        &self,
        state: &CmaState,
        k: &Constants,
        (c, eigen): (&DMatrix<f64>, &SymmetricEigen<f64, nalgebra::Dyn>),
        y_w: &DVector<f64>,
        order: &[usize],
        candidates: &[(f64, DVector<f64>)],
    ) -> CmaState {
        let n = y_w.len();
        let nf = n as f64;
        let m = DVector::from_column_slice(&state.mean) + state.sigma * y_w;
        let inv_sqrt = DMatrix::from_diagonal(
            &eigen
                .eigenvalues
                .map(|v| if v > 0.0 { 1.0 / v.sqrt() } else { 0.0 }),
        );
        let c_inv_sqrt = &eigen.eigenvectors * inv_sqrt * eigen.eigenvectors.transpose();
        let p_sigma = DVector::from_column_slice(&state.path_sigma) * (1.0 - k.c_sigma)
            + (k.c_sigma * (2.0 - k.c_sigma) * k.mu_eff).sqrt() * (c_inv_sqrt * y_w);
        let sigma =
            state.sigma * ((k.c_sigma / k.d_sigma) * (p_sigma.norm() / k.chi_n - 1.0)).exp();
        let generation = state.generation + 1;
        let h_sigma = p_sigma.norm() / (1.0 - (1.0 - k.c_sigma).powi(2 * generation as i32)).sqrt()
            < (1.4 + 2.0 / (nf + 1.0)) * k.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        let p_c = DVector::from_column_slice(&state.path_c) * (1.0 - k.c_c)
            + h * (k.c_c * (2.0 - k.c_c) * k.mu_eff).sqrt() * y_w;
        let mut rank_mu = DMatrix::zeros(n, n);
        for (w, &i) in k.weights.iter().zip(order) {
            let y = &candidates[i].1;
            rank_mu += *w * y * y.transpose();
        }
        let delta_h = (1.0 - h) * k.c_c * (2.0 - k.c_c);
        let c_next = c * (1.0 - k.c_1 - k.c_mu)
            + k.c_1 * (&p_c * p_c.transpose() + delta_h * c)
            + k.c_mu * rank_mu;
        // keep C exactly symmetric against rounding
        let c_next = (&c_next + c_next.transpose()) * 0.5;
        CmaState {
            mean: m.iter().copied().collect(),
            sigma,
            covariance: c_next.transpose().iter().copied().collect(),
            path_sigma: p_sigma.iter().copied().collect(),
            path_c: p_c.iter().copied().collect(),
            generation,
        }
    }
}
