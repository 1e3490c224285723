//! Bayesian optimisation's settings ([`super::Bayes`], `[learner] kind = "bayes"`; beyond the
//! thesis): the search box, the known linear constraints on the mean weights (φ_t < φ_l), the
//! processes' settings, the hand-over's and the final exploitation's rules, and the checks
//! that name a field and its range.

use serde::{Deserialize, Serialize};

use super::Sample;
use crate::Setting;
use crate::learner::ConfigError;
use crate::vpg::check_setting;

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
    pub(super) fn holds(&self, w: &[f64]) -> bool {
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

impl BayesConfig {
    /// Checks every setting's range (the first out of range is the error, naming its field).
    pub(super) fn check(&self) -> Result<(), ConfigError> {
        self.check_search()?;
        self.check_models()?;
        self.check_hand_over()
    }

    /// The return setting, the box, the known constraints, the design and the candidates.
    fn check_search(&self) -> Result<(), ConfigError> {
        let c = self;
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
        Ok(())
    }

    /// The processes' settings and the warm start's prior.
    fn check_models(&self) -> Result<(), ConfigError> {
        let c = self;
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
        if c.unpenalized_returns && c.setting != Setting::AverageReward {
            return Err(bad(
                "unpenalized_returns",
                c.unpenalized_returns,
                "false, or setting = average_reward (the environment's unpenalized return is an average reward)",
            ));
        }
        Ok(())
    }

    /// The hand-over's, the refinement's and the final exploitation's rules.
    fn check_hand_over(&self) -> Result<(), ConfigError> {
        let c = self;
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
        Ok(())
    }
}

fn bad(field: &'static str, value: impl std::fmt::Debug, expected: &'static str) -> ConfigError {
    ConfigError {
        field,
        value: format!("{value:?}"),
        expected,
    }
}
