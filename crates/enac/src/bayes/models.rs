//! The Gaussian processes of Bayesian optimisation ([`super::Bayes`]; beyond the thesis): one
//! on the return and one on the learned constraint's clipped value, each fitted to the run's
//! samples in the unit cube, or, with a warm start's prior processes, to their differences from
//! the prior's means; and the probability of feasibility the constraint's process predicts.

use super::{Bayes, Sample};
use crate::gp::Gp;

/// The standard normal density and distribution function.
pub(super) fn normal_pdf_cdf(z: f64) -> (f64, f64) {
    (
        (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt(),
        0.5 * libm::erfc(-z / std::f64::consts::SQRT_2),
    )
}

/// A process on the values, or, with a prior process, on their differences from its mean.
pub(super) struct Process<'a> {
    prior: Option<&'a Gp>,
    residual: Option<Gp>,
}

impl Process<'_> {
    /// The posterior mean and standard deviation at each point: the prior's mean plus the
    /// residual's, the residual's deviation (the prior's alone before the residual has a
    /// model).
    pub(super) fn predict(&self, u: &[Vec<f64>]) -> Vec<(f64, f64)> {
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
    pub(super) fn theta(&self) -> Vec<f64> {
        self.residual.as_ref().map_or_else(Vec::new, Gp::theta)
    }

    /// The observations' noise (standard deviation) as the residual models it (0 without
    /// one).
    pub(super) fn noise_std(&self) -> f64 {
        self.residual.as_ref().map_or(0.0, Gp::noise_std)
    }
}

/// The processes on the return (of the feasible samples, or of all by their unpenalized
/// returns: `unpenalized_returns`) and on the clipped constraint (of all) of `samples`, each
/// on the differences from `prior`'s means where given, with the hyperparameters `thetas`
/// kept where given.
pub(super) fn fit_pair(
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
pub(super) struct Priors {
    pub(super) value: Option<Gp>,
    pub(super) constraint: Option<Gp>,
}

impl Priors {
    /// Fitted to the learner's prior, with the hyperparameters `thetas` kept where given.
    pub(super) fn fit(learner: &Bayes, thetas: (&[f64], &[f64])) -> Self {
        let (value, constraint) = match learner.config.prior.is_empty() {
            true => (None, None),
            false => fit_pair(learner, &learner.config.prior, thetas, (None, None)),
        };
        Self { value, constraint }
    }

    /// Their hyperparameters, for the record.
    pub(super) fn thetas(&self) -> (Vec<f64>, Vec<f64>) {
        let theta = |gp: &Option<Gp>| gp.as_ref().map_or_else(Vec::new, Gp::theta);
        (theta(&self.value), theta(&self.constraint))
    }
}

/// The two processes over the run's samples (unit-cube inputs).
pub(super) struct Models<'a> {
    pub(super) value: Option<Process<'a>>,
    pub(super) constraint: Option<Process<'a>>,
}

impl<'a> Models<'a> {
    /// Fitted to `samples` (on the differences from `priors`' means), with the
    /// hyperparameters `thetas` kept where given.
    pub(super) fn fit(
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
    pub(super) fn feasibility(&self, u: &[Vec<f64>]) -> Vec<(f64, Option<(f64, f64)>)> {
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
