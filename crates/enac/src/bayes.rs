//! Bayesian optimisation of the policy's mean weights (beyond the thesis; Lizotte et al.
//! 2007, Calandra et al. 2016 for gait parameters): one deterministic episode per update,
//! from a random start; a Gaussian process on the return of the episodes that kept the
//! environment's constraint and one on the constraint's value (for the hexapod the body's
//! least clearance above the margin, [`crate::Environment::constraint`]); the next point
//! maximises the expected improvement times the probability that it is feasible (Gardner et
//! al. 2014, Gelbart et al. 2014), within a box and known linear constraints (φ_t < φ_l).
//!
//! - **Design.** The first update evaluates the policy's own weights, the next
//!   `initial_points` a space-filling design (each the candidate farthest from the points
//!   before it, of a seeded uniform sample of the feasible box).
//! - **Noise** (the processes: bayes/models.rs). The episodes start from random states: the
//!   processes carry a nugget, and the incumbent of the expected improvement is the best
//!   posterior mean at an evaluated point (a plug-in for noisy observations), not the best
//!   observation; `augmented_improvement` also discounts the points the process knows to
//!   within an episode's noise (Huang et al. 2006).
//! - **Hand-over** (bayes/hand_over.rs). After each update the policy becomes the evaluated
//!   point of the best posterior mean among those the constraint's model predicts feasible
//!   by `hand_over_sigmas` standard deviations (`μ_g ≥ k σ_g`; `exploit_sigmas` from
//!   `exploit_from` on where given): it never hands over a point it predicts infeasible.
//!   With `hand_over_replicates`, once exploiting, only a gait evaluated feasible that many
//!   times and never infeasible (the final phase evaluates its choice again until it is).
//! - **Proposal** (bayes/propose.rs): the acquisition over candidates, optionally refined around
//!   its best (`refinement_rounds`); from `exploit_from` evaluations on, the hand-over's
//!   rule over the candidates instead (a final phase of exploitation).
//! - **Warm start.** Given the evaluations of a related task (`prior`: the nominal robot's,
//!   for a changed one), a process is fitted to them and is the prior mean of the run's
//!   processes, which then model only the difference from it (the residual); the run starts
//!   at the prior's best feasible point instead of the design.
//! - **Settings** (bayes/config.rs): every field's range, checked when the learner is made.
//! - **State.** Every evaluation and the processes' hyperparameters are in the update's
//!   record ([`BayesRecord`]); the next update refits nothing it need not, and a resumed run
//!   continues bit for bit.

mod config;
mod hand_over;
mod models;
mod propose;

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

pub use config::{BayesConfig, LinearConstraint};
use models::{Models, Priors, Process};

use crate::explore::{candidate, noise};
use crate::learner::{ConfigError, LearnError, Learner, Observer, UpdateId, UpdateStats};
use crate::{Environment, EpisodeRecord, GaussianPolicy};

/// One evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// The mean weights.
    pub weights: Vec<f64>,
    /// The episode's return.
    pub value: f64,
    /// The environment's constraint value (≥ 0: kept); none for an environment without one.
    pub constraint: Option<f64>,
    /// The episode's return without the constraint's penalty; none where the environment
    /// has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unpenalized_value: Option<f64>,
}

impl Sample {
    fn feasible(&self) -> bool {
        self.constraint.is_none_or(|g| g >= 0.0)
    }

    /// The value the return's process models: with `unpenalized` the return without the
    /// penalty where known; the return of a feasible sample otherwise; none: not modelled.
    fn modelled_value(&self, unpenalized: bool) -> Option<f64> {
        match (unpenalized, self.unpenalized_value) {
            (true, Some(v)) => Some(v),
            _ => self.feasible().then_some(self.value),
        }
    }
}

/// The models' view of the handed-over point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// Posterior mean and standard deviation of the return.
    pub value: (f64, f64),
    /// Posterior mean and standard deviation of the (clipped) constraint; none without its
    /// model.
    pub constraint: Option<(f64, f64)>,
}

/// One update's record: the episode, every evaluation so far and the models' settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BayesRecord {
    /// The update's episode.
    pub episodes: Vec<EpisodeRecord>,
    /// Every evaluation of the run, this update's last.
    pub samples: Vec<Sample>,
    /// The return's process's hyperparameters after the update (empty: no model yet).
    pub value_theta: Vec<f64>,
    /// The constraint's process's hyperparameters (empty: no model).
    pub constraint_theta: Vec<f64>,
    /// The expected improvement times the probability of feasibility at the evaluated
    /// point (exploiting: the return's posterior mean there); none in the initial design.
    pub acquisition: Option<f64>,
    /// The sample handed over (an index into `samples`).
    pub handed_over: usize,
    /// The models' prediction there; none before the return's model exists.
    pub prediction: Option<Prediction>,
    /// The prior processes' hyperparameters (a warm start; empty: none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub prior_value_theta: Vec<f64>,
    /// The same of the prior constraint's process.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub prior_constraint_theta: Vec<f64>,
}

impl UpdateStats for BayesRecord {
    fn episodes(&self) -> &[EpisodeRecord] {
        &self.episodes
    }
    fn converged(&self) -> bool {
        false
    }
}

/// The Bayesian-optimisation learner.
#[derive(Debug, Clone, PartialEq)]
pub struct Bayes {
    config: BayesConfig,
}

impl Bayes {
    /// A learner; checks the settings.
    pub fn new(config: BayesConfig) -> Result<Self, ConfigError> {
        config.check()?;
        Ok(Self { config })
    }

    /// Whether the final phase of exploitation has begun once `evaluations` points are
    /// evaluated.
    fn exploiting(&self, evaluations: usize) -> bool {
        self.config.exploit_from.is_some_and(|k| evaluations >= k)
    }

    /// The evaluations a gait needs to be handed over once `evaluations` points are
    /// evaluated (none: no such rule).
    fn replicates(&self, evaluations: usize) -> Option<usize> {
        self.config
            .hand_over_replicates
            .filter(|_| self.exploiting(evaluations))
    }

    /// The standard deviations by which a point must be predicted feasible to be handed over
    /// (or exploited) once `evaluations` points are evaluated.
    fn sigmas(&self, evaluations: usize) -> f64 {
        match self.config.exploit_sigmas {
            Some(k) if self.exploiting(evaluations) => k,
            _ => self.config.hand_over_sigmas,
        }
    }

    /// Weights to the unit cube.
    fn unit(&self, w: &[f64]) -> Vec<f64> {
        w.iter()
            .zip(&self.config.bounds)
            .map(|(x, [lo, hi])| (x - lo) / (hi - lo))
            .collect()
    }

    /// The unit cube to weights.
    fn weights(&self, u: &[f64]) -> Vec<f64> {
        u.iter()
            .zip(&self.config.bounds)
            .map(|(x, [lo, hi])| lo + x * (hi - lo))
            .collect()
    }

    fn allowed(&self, u: &[f64]) -> bool {
        let w = self.weights(u);
        self.config.constraints.iter().all(|k| k.holds(&w))
    }

    /// `n` uniform points of the unit cube that keep the known constraints (as many as 100
    /// draws per point find).
    fn uniform(&self, rng: &mut ChaCha8Rng, n: usize) -> Vec<Vec<f64>> {
        let d = self.config.bounds.len();
        (0..100 * n)
            .map(|_| (0..d).map(|_| rng.random::<f64>()).collect::<Vec<f64>>())
            .filter(|u| self.allowed(u))
            .take(n)
            .collect()
    }

    /// The space-filling design after `start` (unit cube): each point the farthest of a
    /// seeded uniform sample from the points before it.
    fn design(&self, run_seed: u64, start: &[f64]) -> Vec<Vec<f64>> {
        let mut rng = noise(UpdateId {
            run_seed,
            update: usize::MAX,
        });
        let pool = self.uniform(&mut rng, 64 * self.config.initial_points.max(1));
        let mut chosen = vec![start.to_vec()];
        for _ in 0..self.config.initial_points {
            let far = pool.iter().max_by(|a, b| {
                let d = |p: &Vec<f64>| {
                    chosen
                        .iter()
                        .map(|c| distance(p, c))
                        .fold(f64::INFINITY, f64::min)
                };
                d(a).total_cmp(&d(b))
            });
            match far {
                Some(p) => chosen.push(p.clone()),
                None => break,
            }
        }
        chosen.split_off(1)
    }

    /// A warm start's first point: the prior's best feasible evaluation within the box and
    /// the known constraints (none without a prior, or without such an evaluation in it).
    fn prior_best(&self) -> Option<Vec<f64>> {
        self.config
            .prior
            .iter()
            .filter(|s| {
                let u = self.unit(&s.weights);
                s.feasible() && self.allowed(&u) && u.iter().all(|x| (0.0..=1.0).contains(x))
            })
            .max_by(|a, b| a.value.total_cmp(&b.value))
            .map(|s| s.weights.clone())
    }
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

impl Bayes {
    /// The point (unit cube) the update evaluates, and its acquisition (none in the design):
    /// the first sample's (the policy's own weights, or a warm start's prior best), the
    /// design's next, or the proposal of the processes fitted to the samples so far (their
    /// hyperparameters kept from the previous record).
    fn next_point(
        &self,
        policy: &GaussianPolicy,
        id: UpdateId,
        previous: Option<&BayesRecord>,
        priors: &Priors,
    ) -> (Vec<f64>, Option<f64>) {
        let first = previous.map_or_else(
            || {
                self.prior_best()
                    .unwrap_or_else(|| policy.weights().to_vec())
            },
            |r| r.samples[0].weights.clone(),
        );
        let start = self.unit(&first);
        let design = match self.config.prior.is_empty() {
            true => self.design(id.run_seed, &start),
            false => Vec::new(),
        };
        let Some(r) = previous else {
            return (start, None);
        };
        match r.samples.len() {
            k if k <= design.len() => (design[k - 1].clone(), None),
            _ => {
                let thetas = (&r.value_theta[..], &r.constraint_theta[..]);
                let models = Models::fit(self, &r.samples, thetas, priors);
                let (u, a) = self.propose(&models, &r.samples, &mut noise(id));
                (u, Some(a))
            }
        }
    }
}

impl Learner for Bayes {
    type Record = BayesRecord;

    fn update<E: Environment>(
        &self,
        env: &mut E,
        policy: &mut GaussianPolicy,
        id: UpdateId,
        previous: Option<&BayesRecord>,
        observer: &mut impl Observer<E::Info, BayesRecord>,
    ) -> Result<BayesRecord, LearnError<E::Error>> {
        if policy.weights().len() != self.config.bounds.len() {
            return Err(LearnError::Mismatch {
                update: id.update,
                reason: format!(
                    "learner.bounds has {} pairs for a policy of {} mean weights",
                    self.config.bounds.len(),
                    policy.weights().len()
                ),
            });
        }
        let mut samples = previous.map_or_else(Vec::new, |r| r.samples.clone());
        let priors = Priors::fit(
            self,
            previous.map_or((&[][..], &[][..]), |r| {
                (&r.prior_value_theta[..], &r.prior_constraint_theta[..])
            }),
        );
        let (u, acquisition) = self.next_point(policy, id, previous, &priors);
        let weights = self.weights(&u);
        let (value, out) = candidate(
            env,
            policy,
            &weights,
            (id, 0, 0),
            self.config.setting,
            observer,
        )?;
        // read after the episode, as its constraint is; kept only where modelled, so that
        // the records without the option are as they were
        let unpenalized_value = self
            .config
            .unpenalized_returns
            .then(|| env.unpenalized_average_reward())
            .flatten();
        samples.push(Sample {
            weights,
            value,
            constraint: out.record.constraint,
            unpenalized_value,
        });
        let models = Models::fit(self, &samples, (&[], &[]), &priors);
        let (handed_over, prediction) = self.hand_over(&models, &samples);
        *policy = policy
            .with_weights(&samples[handed_over].weights)
            .expect("as many weights as bounds");
        let (prior_value_theta, prior_constraint_theta) = priors.thetas();
        Ok(BayesRecord {
            episodes: vec![out.record],
            value_theta: models.value.as_ref().map_or_else(Vec::new, Process::theta),
            constraint_theta: models
                .constraint
                .as_ref()
                .map_or_else(Vec::new, Process::theta),
            samples,
            acquisition,
            handed_over,
            prediction,
            prior_value_theta,
            prior_constraint_theta,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::models::fit_pair;
    use super::*;
    use crate::Setting;

    fn learner() -> Bayes {
        Bayes::new(BayesConfig {
            bounds: vec![[0.0, 2.0], [-1.5, 0.8]],
            constraints: vec![LinearConstraint {
                coefficients: vec![-1.0, 1.0],
                bound: -0.01,
            }],
            ..BayesConfig::default()
        })
        .unwrap()
    }

    #[test]
    fn the_design_fills_the_allowed_box() {
        let b = learner();
        let start = b.unit(&[0.4, -0.4]);
        let design = b.design(3, &start);
        assert_eq!(design.len(), b.config.initial_points);
        assert_eq!(design, b.design(3, &start), "seeded");
        for u in &design {
            assert!(b.allowed(u) && u.iter().all(|x| (0.0..=1.0).contains(x)));
            assert!(distance(u, &start) > 0.2, "{u:?} is far from the start");
        }
    }

    #[test]
    fn settings_are_checked_by_name() {
        let e = Bayes::new(BayesConfig::default()).unwrap_err();
        assert_eq!(e.field, "bounds");
        let e = Bayes::new(BayesConfig {
            bounds: vec![[0.0, 1.0]],
            constraints: vec![LinearConstraint {
                coefficients: vec![1.0, 1.0],
                bound: 0.0,
            }],
            ..BayesConfig::default()
        })
        .unwrap_err();
        assert_eq!(e.field, "constraints");
        let bounds = vec![[0.0, 1.0]];
        let e = Bayes::new(BayesConfig {
            bounds: bounds.clone(),
            refinement_rounds: 11,
            ..BayesConfig::default()
        })
        .unwrap_err();
        assert_eq!((e.field, e.expected), ("refinement_rounds", "0..=10"));
        let e = Bayes::new(BayesConfig {
            bounds,
            exploit_from: Some(0),
            ..BayesConfig::default()
        })
        .unwrap_err();
        assert_eq!(e.field, "exploit_from");
        for (from, k) in [(None, 1.0), (Some(5), 5.5)] {
            let e = Bayes::new(BayesConfig {
                bounds: vec![[0.0, 1.0]],
                exploit_from: from,
                exploit_sigmas: Some(k),
                ..BayesConfig::default()
            })
            .unwrap_err();
            assert_eq!(e.field, "exploit_sigmas");
        }
    }

    /// Six samples on a line, the return rising along it, the last beyond the learned
    /// constraint: its return penalised to −1, 1.2 without the penalty.
    fn line_of_samples() -> Vec<Sample> {
        (0..6)
            .map(|i| {
                let x = 0.2 + 0.3 * f64::from(i);
                let broken = i == 5;
                Sample {
                    weights: vec![x, -1.0],
                    value: if broken { -1.0 } else { 0.5 * x },
                    constraint: Some(if broken { -0.01 } else { 0.02 }),
                    unpenalized_value: Some(if broken { 1.2 } else { 0.5 * x }),
                }
            })
            .collect()
    }

    #[test]
    fn unpenalized_returns_model_the_samples_beyond_the_constraint() {
        let samples = line_of_samples();
        let predicted = |unpenalized_returns: bool| {
            let b = Bayes::new(BayesConfig {
                unpenalized_returns,
                ..learner().config
            })
            .unwrap();
            let (value, _) = fit_pair(&b, &samples, (&[], &[]), (None, None));
            value.unwrap().predict(&[b.unit(&samples[5].weights)])[0].0
        };
        // modelled by its return without the penalty, the broken sample's point is predicted
        // at it; the feasible samples alone know nothing of it
        assert!((predicted(true) - 1.2).abs() < 0.05, "{}", predicted(true));
        assert!((predicted(false) - 1.2).abs() > 0.2, "{}", predicted(false));
        // a sample without the value (a warm start's prior) is modelled only where feasible
        let prior: Vec<Sample> = samples
            .iter()
            .map(|s| Sample {
                unpenalized_value: None,
                ..s.clone()
            })
            .collect();
        assert_eq!(prior[5].modelled_value(true), None);
        assert_eq!(prior[4].modelled_value(true), Some(prior[4].value));
        let e = Bayes::new(BayesConfig {
            unpenalized_returns: true,
            setting: Setting::Discounted { gamma: 0.9 },
            ..learner().config
        })
        .unwrap_err();
        assert_eq!(e.field, "unpenalized_returns");
    }

    #[test]
    fn unit_and_weights_are_inverse() {
        let b = learner();
        let w = [1.3, 0.1];
        let back = b.weights(&b.unit(&w));
        assert!((back[0] - w[0]).abs() < 1e-15 && (back[1] - w[1]).abs() < 1e-15);
        assert!(b.allowed(&b.unit(&[1.0, 0.5])) && !b.allowed(&b.unit(&[0.5, 1.0])));
    }
}
