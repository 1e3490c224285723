//! Bayesian optimisation's hand-over ([`super::Bayes`]; beyond the thesis): the evaluated
//! point that becomes the policy after an update, the best posterior mean among those the
//! constraint's process predicts feasible (never one it predicts infeasible), and, once
//! exploiting with `hand_over_replicates`, only a gait evaluated feasible that many times.

use super::models::Models;
use super::{Bayes, Prediction, Sample};

impl Bayes {
    /// The sample to hand over: the best posterior mean (else the best value) among the
    /// samples predicted feasible by `hand_over_sigmas` (`exploit_sigmas` once exploiting;
    /// else observed feasible) and evaluated feasible `hand_over_replicates` times where
    /// asked (else every time); the first sample if none is.
    pub(super) fn hand_over(
        &self,
        models: &Models,
        samples: &[Sample],
    ) -> (usize, Option<Prediction>) {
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
    pub(super) fn best_sure(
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
pub(super) fn replicated(samples: &[Sample], i: usize) -> usize {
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
