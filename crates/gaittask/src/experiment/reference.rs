//! The reference check: every final policy re-simulated on the thesis's model with the
//! reference integrator from the nominal start and judged from seeded random starts.

use crate::experiment::compiled::Compiled;
use crate::experiment::config::ExperimentConfig;
use crate::experiment::evaluate::evaluate;
use crate::experiment::evaluate::evaluate_from;
use crate::experiment::record::{ReferenceCheck, StartCheck};

use anyhow::Context;
use enac::{GaussianPolicy, episode_seed};

use crate::task::TaskSettings;

/// The seed of random start `k` of the reference check of the run of seed `run_seed` (a
/// stream of its own: no update of the run draws it).
pub fn reference_start_seed(run_seed: u64, k: usize) -> u64 {
    episode_seed(run_seed, u64::MAX, k as u64)
}

/// Re-simulates `policy` with the reference integrator from the nominal start, and judges
/// it from `experiment.reference_starts` random starts of the run of seed `run_seed`: by
/// the experiment's integrator where that keeps the body `experiment.reference_band_m`
/// above the ground, else by the reference, against the experiment's integrator from the
/// same start. Both judge the thesis's task: the learner's body margin
/// (`experiment.body_margin_m`) is no part of the verdict. `compiled` is `config`'s.
pub fn reference_check(
    config: &ExperimentConfig,
    compiled: &Compiled,
    policy: &GaussianPolicy,
    run_seed: u64,
) -> anyhow::Result<ReferenceCheck> {
    let task = Compiled {
        world: compiled.world.clone(),
        task: TaskSettings {
            body_margin_m: 0.0,
            ..compiled.task.clone()
        },
    };
    let integrator = config.experiment.reference_integrator;
    let mut reference = config.clone();
    reference.experiment.body_margin_m = 0.0;
    reference.scenario.integrator = integrator;
    // the reference is the thesis's model: a configured release gap (a deviation) stays out
    reference.scenario.robot.contact.release_gap_m = 0.0;
    let reference = Compiled::new(&reference)?;
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    let ours = evaluate(&task, policy)?;
    let e = evaluate(&reference, policy).context("reference check")?;
    let starts = (0..config.experiment.reference_starts)
        .map(|k| {
            let seed = reference_start_seed(run_seed, k);
            let own = evaluate_from(&task, policy, Some(seed))?;
            if own.min_body_clearance_m >= config.experiment.reference_band_m {
                return Ok(StartCheck {
                    seed,
                    by_reference: false,
                    average_return: own.average_return,
                    return_rel_error: 0.0,
                    body_touched: own.body_touched,
                    min_body_clearance_m: own.min_body_clearance_m,
                });
            }
            let r = evaluate_from(&reference, policy, Some(seed))
                .with_context(|| format!("reference check from random start {k}"))?;
            Ok(StartCheck {
                seed,
                by_reference: true,
                average_return: r.average_return,
                return_rel_error: rel(own.average_return, r.average_return),
                body_touched: r.body_touched,
                min_body_clearance_m: r.min_body_clearance_m,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(ReferenceCheck {
        integrator,
        average_return: e.average_return,
        body_touched: e.body_touched,
        return_rel_error: rel(ours.average_return, e.average_return),
        body_verdict_agrees: ours.body_touched == e.body_touched,
        min_body_clearance_m: e.min_body_clearance_m,
        starts,
    })
}
