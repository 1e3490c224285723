//! The reference check: every final policy re-simulated on the thesis's model with the
//! reference integrator from the nominal start and judged from seeded random starts.

use super::*;

/// The final deterministic policy of a run re-simulated with the reference integrator
/// (RK4 at 10 µs by default) from the nominal start and from seeded random starts: does the
/// learned gait rely on integration error, or on the one start it was judged from?
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceCheck {
    /// The reference integrator.
    pub integrator: Integrator,
    /// The return with it, from the nominal start.
    pub average_return: f64,
    /// Whether the body touched the ground with it, from the nominal start.
    pub body_touched: bool,
    /// |return − reference| / |reference|, from the nominal start.
    pub return_rel_error: f64,
    /// The body-contact verdicts agree, from the nominal start.
    pub body_verdict_agrees: bool,
    /// The body's least clearance with the reference, from the nominal start (m).
    #[serde(default)]
    pub min_body_clearance_m: f64,
    /// The same from each random start.
    #[serde(default)]
    pub starts: Vec<StartCheck>,
}

/// The reference check of a final policy from one random start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartCheck {
    /// The start's seed (the thesis's start distribution, Section 5-1).
    pub seed: u64,
    /// Whether the reference integrator judged this start (the experiment's own kept the
    /// body less than `experiment.reference_band_m` above the ground); else its own did.
    pub by_reference: bool,
    /// The return with the integrator that judged it.
    pub average_return: f64,
    /// |return of the experiment's integrator − reference| / |reference| from this start;
    /// 0 where the experiment's integrator judged it alone.
    pub return_rel_error: f64,
    /// Whether the body touched the ground.
    pub body_touched: bool,
    /// The body's least clearance (m).
    pub min_body_clearance_m: f64,
}

impl StartCheck {
    /// The gait holds from this start: its return within [`REFERENCE_RETURN_TOLERANCE`] of
    /// the reference's, and no body contact there.
    pub fn holds(&self) -> bool {
        self.return_rel_error <= REFERENCE_RETURN_TOLERANCE && !self.body_touched
    }
}

impl ReferenceCheck {
    /// The gait holds from the nominal start (as [`StartCheck::holds`]).
    pub fn holds(&self) -> bool {
        self.return_rel_error <= REFERENCE_RETURN_TOLERANCE && !self.body_touched
    }

    /// It holds from the nominal start and from every random start.
    pub fn holds_robustly(&self) -> bool {
        self.holds() && self.starts.iter().all(StartCheck::holds)
    }

    /// The least body clearance over the nominal and the random starts (m).
    pub fn min_clearance_m(&self) -> f64 {
        self.starts
            .iter()
            .map(|s| s.min_body_clearance_m)
            .fold(self.min_body_clearance_m, f64::min)
    }

    /// The spread of the reference's returns over the starts, (max − min) / |nominal|.
    pub fn return_spread(&self) -> f64 {
        let returns = self.starts.iter().map(|s| s.average_return);
        let (lo, hi) = returns.fold((self.average_return, self.average_return), |(a, b), r| {
            (a.min(r), b.max(r))
        });
        (hi - lo) / self.average_return.abs()
    }
}

/// The default reference integrator of [`ReferenceCheck`]: RK4 at 10 µs.
pub const REFERENCE_INTEGRATOR: Integrator = Integrator::Rk4 { dt_s: 1e-5 };

/// The default number of random starts of [`ReferenceCheck`].
pub const DEFAULT_REFERENCE_STARTS: usize = 10;

/// The default `experiment.reference_band_m` (m).
pub const DEFAULT_REFERENCE_BAND_M: f64 = 0.008;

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
/// (`experiment.body_margin_m`) is no part of the verdict.
pub fn reference_check(
    config: &ExperimentConfig,
    world: &World,
    policy: &GaussianPolicy,
    run_seed: u64,
) -> anyhow::Result<ReferenceCheck> {
    let mut task = config.clone();
    task.experiment.body_margin_m = 0.0;
    let integrator = config.experiment.reference_integrator;
    let mut reference = task.clone();
    reference.scenario.integrator = integrator;
    // the reference is the thesis's model: a configured release gap (a deviation) stays out
    reference.scenario.robot.contact.release_gap_m = 0.0;
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    let ours = evaluate(&task, world, policy)?;
    let e = evaluate(&reference, world, policy).context("reference check")?;
    let starts = (0..config.experiment.reference_starts)
        .map(|k| {
            let seed = reference_start_seed(run_seed, k);
            let own = evaluate_from(&task, world, policy, Some(seed))?;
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
            let r = evaluate_from(&reference, world, policy, Some(seed))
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

/// A return within this share of the reference's counts as agreeing.
pub const REFERENCE_RETURN_TOLERANCE: f64 = 0.01;
