//! The executor: the loop over parameter updates (Algorithm 3-3 lines 1, 13), with an
//! iteration limit, the return criterion of Algorithm 4-2, observers and named termination
//! reasons (argmin's `Executor` shape).

use serde::{Deserialize, Serialize};

use crate::enac::{EnacError, EpisodeOutcome, EpisodeRecord, RejectedStep, UpdateRecord, Verdict};
use crate::{Enac, Environment, GaussianPolicy, Safeguard};

/// Why the loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// The update limit was reached (the thesis: 20 updates).
    MaxUpdatesReached,
    /// `|J_{u−τ_J} − J_u| < ε_J` (Algorithm 4-2).
    ReturnConverged,
    /// An observer asked to stop.
    StoppedByObserver,
}

/// Called by the executor; every method has a default that does nothing.
pub trait Observer<I> {
    /// After each episode.
    fn on_episode(&mut self, _update: usize, _episode: usize, _outcome: &EpisodeOutcome<I>) {}
    /// Judges a policy for the [`Safeguard`]: its deterministic return, or why it is
    /// unacceptable. Called only when the solver has a safeguard; the default accepts every
    /// step.
    fn judge(&mut self, _policy: &GaussianPolicy) -> Verdict {
        Verdict {
            value: 0.0,
            failure: None,
        }
    }
    /// After each parameter update, with the policy after it; return `false` to stop.
    fn on_update(
        &mut self,
        _update: usize,
        _record: &UpdateRecord,
        _policy: &GaussianPolicy,
    ) -> bool {
        true
    }
}

/// The update loop's limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Executor {
    /// Number of parameter updates (Section 5-1: 20).
    pub max_updates: usize,
    /// Optional return criterion `(ε_J, τ_J)` of Algorithm 4-2 on the updates' mean returns;
    /// the thesis fixes the number of updates instead (Section 5-1).
    pub return_criterion: Option<(f64, usize)>,
}

impl Default for Executor {
    fn default() -> Self {
        Self {
            max_updates: 20,
            return_criterion: None,
        }
    }
}

impl Executor {
    /// Runs updates `first..max_updates` (`first > 0` resumes; `history` then holds the
    /// earlier updates' records), calling `observer` (which also judges the safeguard's
    /// trial steps). Returns why the loop stopped.
    pub fn run<E: Environment>(
        &self,
        solver: &Enac,
        env: &mut E,
        policy: &mut GaussianPolicy,
        run_seed: u64,
        history: &mut Vec<UpdateRecord>,
        observer: &mut impl Observer<E::Info>,
    ) -> Result<Termination, EnacError<E::Error>> {
        for u in history.len()..self.max_updates {
            let last = history.last();
            let baseline = last.map_or(0.0, |r| r.mean_reward);
            let delta = last.map_or(solver.initial_delta(), |r| r.next_delta_rad);
            let current = last.and_then(|r| r.evaluation);
            let mut estimate = solver.estimate(env, policy, run_seed, u, baseline, |e, out| {
                observer.on_episode(u, e, out);
            })?;
            let full = solver.step_size(&estimate, delta.unwrap_or(0.0));
            let mut record = std::mem::replace(&mut estimate.record, empty_record());
            record.delta_rad = delta;
            match solver.config.safeguard {
                None => {
                    policy.apply_update(&estimate.w, full);
                    record.step_size = full;
                    record.next_delta_rad = delta;
                }
                Some(guard) => {
                    let current = current.unwrap_or_else(|| observer.judge(policy).value);
                    line_search(
                        guard,
                        policy,
                        &estimate.w,
                        (full, delta, current),
                        &mut record,
                        &mut |p| observer.judge(p),
                    );
                }
            }
            let keep_going = observer.on_update(u, &record, policy);
            history.push(record);
            if let Some((eps, tau)) = self.return_criterion
                && history.len() > tau
            {
                let j = history[history.len() - 1].mean_return();
                let earlier = history[history.len() - 1 - tau].mean_return();
                if (earlier - j).abs() < eps {
                    return Ok(Termination::ReturnConverged);
                }
            }
            if !keep_going {
                return Ok(Termination::StoppedByObserver);
            }
        }
        Ok(Termination::MaxUpdatesReached)
    }
}

fn empty_record() -> UpdateRecord {
    UpdateRecord {
        episodes: Vec::new(),
        converged: false,
        angle_deg: None,
        gradient: Vec::new(),
        baseline_value: 0.0,
        step_size: 0.0,
        mean_reward: 0.0,
        delta_rad: None,
        next_delta_rad: None,
        rejected: Vec::new(),
        evaluation: None,
    }
}

/// Standard error of the mean of the episodes' average rewards.
fn standard_error(episodes: &[EpisodeRecord]) -> f64 {
    let n = episodes.len() as f64;
    if n < 2.0 {
        return 0.0;
    }
    let mean = episodes.iter().map(|e| e.average_reward).sum::<f64>() / n;
    let var = episodes
        .iter()
        .map(|e| (e.average_reward - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0);
    (var / n).sqrt()
}

/// The safeguard's backtracking line search along `w` from the step `full` (trust region
/// δ `delta`), the policy's current deterministic return being `current`: the first step
/// whose evaluation is acceptable and does not fall by more than the noise is taken, each
/// rejected one halved and recorded; none acceptable leaves the policy as it was.
fn line_search(
    guard: Safeguard,
    policy: &mut GaussianPolicy,
    w: &nalgebra::DVector<f64>,
    (full, delta, current): (f64, Option<f64>, f64),
    record: &mut UpdateRecord,
    evaluate: &mut impl FnMut(&GaussianPolicy) -> Verdict,
) {
    let noise = guard.noise_factor * standard_error(&record.episodes);
    let mut size = full;
    for halvings in 0..=guard.max_backtracks {
        let mut trial = policy.clone();
        trial.apply_update(w, size);
        let verdict = evaluate(&trial);
        let reason = verdict.failure.or_else(|| {
            (verdict.value < current - noise).then(|| {
                format!(
                    "the return fell from {current:.4} to {:.4}, by more than the noise {noise:.4}",
                    verdict.value
                )
            })
        });
        match reason {
            None => {
                *policy = trial;
                record.step_size = size;
                record.evaluation = Some(verdict.value);
                record.next_delta_rad = delta.map(|d| {
                    if halvings == 0 {
                        (d * guard.grow).min(guard.max_delta_rad.unwrap_or(f64::INFINITY))
                    } else {
                        d * 0.5f64.powi(halvings as i32)
                    }
                });
                return;
            }
            Some(reason) => record.rejected.push(RejectedStep {
                step_size: size,
                value: verdict.value.is_finite().then_some(verdict.value),
                reason,
            }),
        }
        size *= 0.5;
    }
    record.step_size = 0.0;
    record.evaluation = Some(current);
    record.next_delta_rad = delta.map(|d| 0.5 * d);
}
