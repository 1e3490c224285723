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
//! - **Noise.** The episodes start from random states: the processes carry a nugget, and the
//!   incumbent of the expected improvement is the best posterior mean at an evaluated point
//!   (a plug-in for noisy observations), not the best observation; `augmented_improvement`
//!   also discounts the points the process knows to within an episode's noise (Huang et al.
//!   2006).
//! - **Hand-over.** After each update the policy becomes the evaluated point of the best
//!   posterior mean among those the constraint's model predicts feasible by
//!   `hand_over_sigmas` standard deviations (`μ_g ≥ k σ_g`; `exploit_sigmas` from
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
//! - **State.** Every evaluation and the processes' hyperparameters are in the update's
//!   record ([`BayesRecord`]); the next update refits nothing it need not, and a resumed run
//!   continues bit for bit.

mod propose;

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::explore::{candidate, noise};
use crate::gp::Gp;
use crate::learner::{ConfigError, LearnError, Learner, Observer, UpdateId, UpdateStats};
use crate::vpg::check_setting;
use crate::{Environment, EpisodeRecord, GaussianPolicy, Setting};

/// A known linear constraint on the mean weights: `coefficients · w ≤ bound`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearConstraint {
    /// One coefficient per mean weight.
    pub coefficients: Vec<f64>,
    /// The bound.
    pub bound: f64,
}

impl LinearConstraint {
    fn holds(&self, w: &[f64]) -> bool {
        self.coefficients
            .iter()
            .zip(w)
            .map(|(a, x)| a * x)
            .sum::<f64>()
            <= self.bound
    }
}

/// Bayesian optimisation's settings (`[learner] kind = "bayes"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BayesConfig {
    /// The return setting.
    pub setting: Setting,
    /// The search box: `[low, high]` for each mean weight, in the policy's order (φ_l's
    /// features, then φ_t's). One pair per weight, low < high.
    pub bounds: Vec<[f64; 2]>,
    /// Known constraints on the mean weights; no point that breaks one is evaluated.
    pub constraints: Vec<LinearConstraint>,
    /// Space-filling points after the policy's own weights, before the models choose.
    /// Range 0..=100.
    pub initial_points: usize,
    /// Uniform candidates per update for the acquisition (and as many again around the best
    /// points). Range 16..=100000.
    pub candidates: usize,
    /// The return's process's nugget: the observation noise's share of its variance (the
    /// random starts' spread of a gait's return). Range [1e-10, 1].
    pub value_nugget: f64,
    /// The constraint's process's nugget (a gait's body clearance spreads over the random
    /// starts by millimetres near the cliff). Range [1e-10, 1].
    pub constraint_nugget: f64,
    /// The constraint's values are clipped to ± this before they are modelled, so that the
    /// process spends its flexibility near the boundary (units of the environment's
    /// constraint: m for the hexapod). Range (0, 1e6].
    pub constraint_clip: f64,
    /// A point is handed over only where the constraint's model predicts it feasible by
    /// this many standard deviations. Range [0, 5].
    pub hand_over_sigmas: f64,
    /// Rounds of local refinement of the acquisition's maximum: each adds 100 Gaussian steps
    /// around each of the 8 best candidates so far, of 2% of the box in the first round and
    /// half the previous round's after. Range 0..=10 (0: none).
    pub refinement_rounds: usize,
    /// From this many evaluations on, the next point is the hand-over's choice over the
    /// candidates and the evaluated points instead of the expected improvement's: the best
    /// posterior mean among those the constraint's model predicts feasible by
    /// `hand_over_sigmas` (a final phase of exploitation, which evaluates the gait it would
    /// hand over where the constraint's model is unsure). None: never. Range 1..=100000.
    pub exploit_from: Option<usize>,
    /// From `exploit_from` evaluations on, the exploitation's points and the hand-over must be
    /// predicted feasible by this many standard deviations instead of `hand_over_sigmas` (a
    /// final phase surer of the constraint than the search before it). None: `hand_over_sigmas`
    /// throughout. Range [0, 5]; only with `exploit_from`.
    pub exploit_sigmas: Option<f64>,
    /// From `exploit_from` evaluations on, a gait is handed over only once it has been
    /// evaluated this many times (from as many random starts), every time feasible: the
    /// final phase evaluates its choice again until it is, and never chooses a gait one of
    /// whose evaluations broke the constraint (where none qualifies, the gaits evaluated
    /// feasible every time qualify). None: the hand-over's rule alone. Range 1..=10; only
    /// with `exploit_from`.
    pub hand_over_replicates: Option<usize>,
    /// The augmented expected improvement (Huang et al. 2006): the expected improvement
    /// times `1 − σ_n / √(σ² + σ_n²)`, σ_n the return's noise (its process's nugget share of
    /// its variance), so that a point the process knows to within the noise of an episode is
    /// not proposed again and again (false: the expected improvement itself).
    pub augmented_improvement: bool,
    /// The return's process models every evaluation, each by its return without the
    /// constraint's penalty (the environment's
    /// [`crate::Environment::unpenalized_average_reward`]), instead of the feasible
    /// evaluations' returns alone: the return is smooth across the learned constraint's
    /// edge, where the optimum lies, so the process knows both sides of it (Gardner et al.
    /// 2014 model the objective at every evaluation). An evaluation without that value (a
    /// warm start's prior) is modelled only where feasible. Only with `setting =
    /// average_reward` (false: the feasible evaluations' returns).
    pub unpenalized_returns: bool,
    /// Evaluations of a related task whose processes are the prior mean of the run's (a warm
    /// start); empty: none. Set by the caller (gaittask's `[experiment.warm_start]`), not a
    /// configuration key. At most 1000.
    #[serde(skip)]
    pub prior: Vec<Sample>,
}

impl Default for BayesConfig {
    /// No box (a configuration must give one), eight initial points, 2,000 candidates,
    /// nuggets of 1e-4 (return) and 1e-2 (constraint), the constraint clipped at ±0.05,
    /// hand-over at one standard deviation, no refinement, no exploitation.
    fn default() -> Self {
        Self {
            setting: Setting::AverageReward,
            bounds: Vec::new(),
            constraints: Vec::new(),
            initial_points: 8,
            candidates: 2000,
            value_nugget: 1e-4,
            constraint_nugget: 1e-2,
            constraint_clip: 0.05,
            hand_over_sigmas: 1.0,
            refinement_rounds: 0,
            exploit_from: None,
            exploit_sigmas: None,
            hand_over_replicates: None,
            augmented_improvement: false,
            unpenalized_returns: false,
            prior: Vec::new(),
        }
    }
}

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

fn bad(field: &'static str, value: impl std::fmt::Debug, expected: &'static str) -> ConfigError {
    ConfigError {
        field,
        value: format!("{value:?}"),
        expected,
    }
}

impl Bayes {
    /// A learner; checks the settings.
    pub fn new(config: BayesConfig) -> Result<Self, ConfigError> {
        let c = &config;
        check_setting(c.setting)?;
        if c.bounds.is_empty()
            || c.bounds
                .iter()
                .any(|[lo, hi]| !(lo < hi && lo.is_finite() && hi.is_finite()))
        {
            return Err(bad(
                "bounds",
                &c.bounds,
                "a [low, high] pair for each mean weight, low < high, finite",
            ));
        }
        if let Some(k) = c.constraints.iter().find(|k| {
            k.coefficients.len() != c.bounds.len()
                || !k.bound.is_finite()
                || k.coefficients.iter().any(|a| !a.is_finite())
        }) {
            return Err(bad(
                "constraints",
                k,
                "one finite coefficient per weight (as many as bounds) and a finite bound",
            ));
        }
        if c.initial_points > 100 {
            return Err(bad("initial_points", c.initial_points, "0..=100"));
        }
        if !(16..=100_000).contains(&c.candidates) {
            return Err(bad("candidates", c.candidates, "16..=100000"));
        }
        for (field, nugget) in [
            ("value_nugget", c.value_nugget),
            ("constraint_nugget", c.constraint_nugget),
        ] {
            if !(1e-10..=1.0).contains(&nugget) {
                return Err(bad(field, nugget, "a variance share in [1e-10, 1]"));
            }
        }
        if !(c.constraint_clip > 0.0 && c.constraint_clip <= 1e6) {
            return Err(bad("constraint_clip", c.constraint_clip, "(0, 1e6]"));
        }
        if c.prior.len() > 1000
            || c.prior.iter().any(|s| {
                s.weights.len() != c.bounds.len()
                    || !s.value.is_finite()
                    || s.constraint.is_some_and(|g| !g.is_finite())
            })
        {
            return Err(bad(
                "prior",
                c.prior.len(),
                "at most 1000 finite evaluations, each of as many weights as bounds",
            ));
        }
        if !(0.0..=5.0).contains(&c.hand_over_sigmas) {
            return Err(bad(
                "hand_over_sigmas",
                c.hand_over_sigmas,
                "[0, 5] standard deviations",
            ));
        }
        if c.refinement_rounds > 10 {
            return Err(bad("refinement_rounds", c.refinement_rounds, "0..=10"));
        }
        if c.exploit_from.is_some_and(|k| !(1..=100_000).contains(&k)) {
            return Err(bad(
                "exploit_from",
                c.exploit_from,
                "1..=100000 evaluations",
            ));
        }
        if c.unpenalized_returns && c.setting != Setting::AverageReward {
            return Err(bad(
                "unpenalized_returns",
                c.unpenalized_returns,
                "false, or setting = average_reward (the environment's unpenalized return is an average reward)",
            ));
        }
        if let Some(k) = c
            .exploit_sigmas
            .filter(|k| !(0.0..=5.0).contains(k) || c.exploit_from.is_none())
        {
            return Err(bad(
                "exploit_sigmas",
                k,
                "[0, 5] standard deviations, with exploit_from",
            ));
        }
        if let Some(n) = c
            .hand_over_replicates
            .filter(|n| !(1..=10).contains(n) || c.exploit_from.is_none())
        {
            return Err(bad("hand_over_replicates", n, "1..=10, with exploit_from"));
        }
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
}

impl Bayes {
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

/// The standard normal density and distribution function.
fn normal_pdf_cdf(z: f64) -> (f64, f64) {
    (
        (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt(),
        0.5 * libm::erfc(-z / std::f64::consts::SQRT_2),
    )
}

/// A process on the values, or, with a prior process, on their differences from its mean.
struct Process<'a> {
    prior: Option<&'a Gp>,
    residual: Option<Gp>,
}

impl Process<'_> {
    /// The posterior mean and standard deviation at each point: the prior's mean plus the
    /// residual's, the residual's deviation (the prior's alone before the residual has a
    /// model).
    fn predict(&self, u: &[Vec<f64>]) -> Vec<(f64, f64)> {
        match (self.prior, &self.residual) {
            (Some(p), Some(r)) => p
                .predict(u)
                .into_iter()
                .zip(r.predict(u))
                .map(|((pm, _), (rm, rs))| (pm + rm, rs))
                .collect(),
            (Some(p), None) => p.predict(u),
            (None, Some(r)) => r.predict(u),
            (None, None) => vec![(f64::NAN, f64::INFINITY); u.len()],
        }
    }

    /// The residual's hyperparameters (empty: no residual model).
    fn theta(&self) -> Vec<f64> {
        self.residual.as_ref().map_or_else(Vec::new, Gp::theta)
    }

    /// The observations' noise (standard deviation) as the residual models it (0 without
    /// one).
    fn noise_std(&self) -> f64 {
        self.residual.as_ref().map_or(0.0, Gp::noise_std)
    }
}

/// The processes on the return (of the feasible samples, or of all by their unpenalized
/// returns: `unpenalized_returns`) and on the clipped constraint (of all) of `samples`, each
/// on the differences from `prior`'s means where given, with the hyperparameters `thetas`
/// kept where given.
fn fit_pair(
    learner: &Bayes,
    samples: &[Sample],
    thetas: (&[f64], &[f64]),
    prior: (Option<&Gp>, Option<&Gp>),
) -> (Option<Gp>, Option<Gp>) {
    let keep = |t: &[f64]| (!t.is_empty()).then(|| t.to_vec());
    let c = &learner.config;
    let offset = |gp: Option<&Gp>, x: &[Vec<f64>]| {
        gp.map_or_else(
            || vec![0.0; x.len()],
            |p| p.predict(x).iter().map(|m| m.0).collect(),
        )
    };
    let modelled: Vec<(&Sample, f64)> = samples
        .iter()
        .filter_map(|s| Some((s, s.modelled_value(c.unpenalized_returns)?)))
        .collect();
    let x: Vec<Vec<f64>> = modelled
        .iter()
        .map(|(s, _)| learner.unit(&s.weights))
        .collect();
    let value = (modelled.len() >= 3)
        .then(|| {
            let y: Vec<f64> = modelled
                .iter()
                .zip(offset(prior.0, &x))
                .map(|((_, v), m)| v - m)
                .collect();
            Gp::fit(&x, &y, c.value_nugget, keep(thetas.0).as_deref())
        })
        .flatten();
    let x: Vec<Vec<f64>> = samples.iter().map(|s| learner.unit(&s.weights)).collect();
    let clip = c.constraint_clip;
    let g: Option<Vec<f64>> = samples
        .iter()
        .zip(offset(prior.1, &x))
        .map(|(s, m)| s.constraint.map(|g| g.clamp(-clip, clip) - m))
        .collect();
    let constraint = g
        .filter(|g| g.len() >= 3)
        .and_then(|g| Gp::fit(&x, &g, c.constraint_nugget, keep(thetas.1).as_deref()));
    (value, constraint)
}

/// A warm start's prior processes, over the prior's evaluations (none without a prior).
struct Priors {
    value: Option<Gp>,
    constraint: Option<Gp>,
}

impl Priors {
    /// Fitted to the learner's prior, with the hyperparameters `thetas` kept where given.
    fn fit(learner: &Bayes, thetas: (&[f64], &[f64])) -> Self {
        let (value, constraint) = match learner.config.prior.is_empty() {
            true => (None, None),
            false => fit_pair(learner, &learner.config.prior, thetas, (None, None)),
        };
        Self { value, constraint }
    }

    /// Their hyperparameters, for the record.
    fn thetas(&self) -> (Vec<f64>, Vec<f64>) {
        let theta = |gp: &Option<Gp>| gp.as_ref().map_or_else(Vec::new, Gp::theta);
        (theta(&self.value), theta(&self.constraint))
    }
}

/// The two processes over the run's samples (unit-cube inputs).
struct Models<'a> {
    value: Option<Process<'a>>,
    constraint: Option<Process<'a>>,
}

impl<'a> Models<'a> {
    /// Fitted to `samples` (on the differences from `priors`' means), with the
    /// hyperparameters `thetas` kept where given.
    fn fit(
        learner: &Bayes,
        samples: &[Sample],
        thetas: (&[f64], &[f64]),
        priors: &'a Priors,
    ) -> Self {
        let prior = (priors.value.as_ref(), priors.constraint.as_ref());
        let (value, constraint) = fit_pair(learner, samples, thetas, prior);
        let process = |prior: Option<&'a Gp>, residual: Option<Gp>| {
            (prior.is_some() || residual.is_some()).then_some(Process { prior, residual })
        };
        Self {
            value: process(prior.0, value),
            constraint: process(prior.1, constraint),
        }
    }

    /// The probability that each point keeps the constraint, and its (mean, std).
    fn feasibility(&self, u: &[Vec<f64>]) -> Vec<(f64, Option<(f64, f64)>)> {
        match &self.constraint {
            None => vec![(1.0, None); u.len()],
            Some(gp) => gp
                .predict(u)
                .into_iter()
                .map(|(m, s)| {
                    let p = if s > 0.0 {
                        normal_pdf_cdf(m / s).1
                    } else {
                        f64::from(u8::from(m >= 0.0))
                    };
                    (p, Some((m, s)))
                })
                .collect(),
        }
    }
}

impl Bayes {
    /// The sample to hand over: the best posterior mean (else the best value) among the
    /// samples predicted feasible by `hand_over_sigmas` (`exploit_sigmas` once exploiting;
    /// else observed feasible) and evaluated feasible `hand_over_replicates` times where
    /// asked (else every time); the first sample if none is.
    fn hand_over(&self, models: &Models, samples: &[Sample]) -> (usize, Option<Prediction>) {
        let u: Vec<Vec<f64>> = samples.iter().map(|s| self.unit(&s.weights)).collect();
        let values = models.value.as_ref().map(|gp| gp.predict(&u));
        let feasibility = models.feasibility(&u);
        let best = match self.replicates(samples.len()) {
            Some(n) => self
                .best_sure(samples, &values, &feasibility, n)
                .or_else(|| self.best_sure(samples, &values, &feasibility, 1)),
            None => self.best_sure(samples, &values, &feasibility, 0),
        }
        .unwrap_or(0);
        let prediction = values.map(|p| Prediction {
            value: p[best],
            constraint: feasibility[best].1,
        });
        (best, prediction)
    }

    /// The sample of the best posterior mean (else the best value) among those predicted
    /// feasible by the hand-over's standard deviations (else observed feasible) whose gait
    /// was evaluated feasible at least `replicates` times and never infeasible (0: any).
    fn best_sure(
        &self,
        samples: &[Sample],
        values: &Option<Vec<(f64, f64)>>,
        feasibility: &[(f64, Option<(f64, f64)>)],
        replicates: usize,
    ) -> Option<usize> {
        let k = self.sigmas(samples.len());
        (0..samples.len())
            .filter(|&i| match feasibility[i].1 {
                Some((m, s)) => m >= k * s,
                None => samples[i].feasible(),
            })
            .filter(|&i| replicates == 0 || replicated(samples, i) >= replicates)
            .max_by(|&i, &j| {
                let v = |i: usize| values.as_ref().map_or(samples[i].value, |p| p[i].0);
                v(i).total_cmp(&v(j)).then(j.cmp(&i))
            })
    }
}

/// How often the gait of sample `i` was evaluated, where every evaluation was feasible (0
/// where one was not). A gait evaluated again has its weights through the unit cube and
/// back, which may move their last bits: weights within 1e-9 are the same gait.
fn replicated(samples: &[Sample], i: usize) -> usize {
    let same_gait = |s: &Sample| {
        s.weights
            .iter()
            .zip(&samples[i].weights)
            .all(|(a, b)| (a - b).abs() <= 1e-9)
    };
    let same: Vec<&Sample> = samples.iter().filter(|s| same_gait(s)).collect();
    match same.iter().all(|s| s.feasible()) {
        true => same.len(),
        false => 0,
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
        let thetas = previous.map_or((&[][..], &[][..]), |r| {
            (&r.value_theta[..], &r.constraint_theta[..])
        });
        let priors = Priors::fit(
            self,
            previous.map_or((&[][..], &[][..]), |r| {
                (&r.prior_value_theta[..], &r.prior_constraint_theta[..])
            }),
        );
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
        let mut rng = noise(id);
        let (u, acquisition) = match samples.len() {
            0 => (start, None),
            k if k <= design.len() => (design[k - 1].clone(), None),
            _ => {
                let models = Models::fit(self, &samples, thetas, &priors);
                let (u, a) = self.propose(&models, &samples, &mut rng);
                (u, Some(a))
            }
        };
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
    use super::*;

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
