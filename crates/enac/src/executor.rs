//! The executor: the loop over parameter updates (Algorithm 3-3 lines 1, 13), with an
//! iteration limit, the return criterion of Algorithm 4-2, observers and named termination
//! reasons (argmin's `Executor` shape).

use serde::{Deserialize, Serialize};

use crate::enac::{EnacError, EpisodeOutcome, UpdateRecord};
use crate::{Enac, Environment, GaussianPolicy};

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
    /// earlier updates' records), calling `observer`. Returns why it stopped.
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
            let baseline = history.last().map_or(0.0, |r| r.mean_reward);
            let record = solver.update(env, policy, run_seed, u, baseline, |e, out| {
                observer.on_episode(u, e, out);
            })?;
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
