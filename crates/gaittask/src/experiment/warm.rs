//! A warm start's prior (beyond the thesis; `[experiment.warm_start]`): the related task's
//! landscape as evaluations for Bayesian optimisation's prior processes — the return of each
//! grid point, and its body clearance above this experiment's margin as the constraint.

use crate::experiment::config::ExperimentConfig;
use crate::experiment::config::PRIOR_POINTS;

use anyhow::Context;
use enac::AnyLearner;
use enac::LearnerConfig;

use crate::landscape::Landscape;

/// The evaluations of `landscape` that a prior takes: its grid coarsened by the smallest
/// stride that leaves at most [`PRIOR_POINTS`] points, and its best; points whose
/// simulation failed or that break φ_t < φ_l are left out. The constraint is the body's
/// clearance above `margin_m` (m).
pub fn prior_samples(landscape: &Landscape, margin_m: f64) -> Vec<enac::Sample> {
    let (nl, nt) = (landscape.phi_l.n, landscape.phi_t.n);
    let stride = (1..)
        .find(|s| nl.div_ceil(*s) * nt.div_ceil(*s) <= PRIOR_POINTS)
        .expect("a stride as large as the grid leaves one point");
    let grid = landscape
        .points
        .iter()
        .enumerate()
        .filter(|(k, _)| (k / nt) % stride == 0 && (k % nt) % stride == 0)
        .map(|(_, p)| p);
    grid.chain(landscape.best.iter())
        .filter(|p| p.phi_t < p.phi_l)
        .filter_map(|p| {
            Some(enac::Sample {
                weights: vec![p.phi_l, p.phi_t],
                value: p.average_return?,
                constraint: Some(p.min_body_clearance_m? - margin_m),
                unpenalized_value: None,
            })
        })
        .collect()
}

impl ExperimentConfig {
    /// The learner of a run: the configuration's, with a warm start's prior filled in.
    pub fn run_learner(&self) -> anyhow::Result<AnyLearner> {
        let mut learner = self.learner.clone();
        if let (Some(w), LearnerConfig::Bayes(b)) = (&self.experiment.warm_start, &mut learner) {
            let landscape = Landscape::load(&w.landscape).context("experiment.warm_start")?;
            b.prior = prior_samples(&landscape, self.experiment.body_margin_m);
        }
        AnyLearner::new(learner).map_err(|e| anyhow::anyhow!("learner.{e}"))
    }
}
