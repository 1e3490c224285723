//! The executor: the loop over parameter updates (Algorithm 3-3 lines 1, 13) of any
//! [`Learner`], with an iteration limit, the return criterion of Algorithm 4-2, observers
//! and named termination reasons (argmin's `Executor` shape).

use serde::{Deserialize, Serialize};

use crate::learner::{LearnError, Learner, Observer, Step, UpdateStats};
use crate::{Environment, GaussianPolicy};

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
    /// Runs updates `first..max_updates` of `learner` (`first > 0` resumes; `history` then
    /// holds the earlier updates' records), calling `observer` (which also judges the
    /// learner's trial steps). Returns why the loop stopped.
    pub fn run<L: Learner, E: Environment>(
        &self,
        learner: &L,
        env: &mut E,
        policy: &mut GaussianPolicy,
        run_seed: u64,
        history: &mut Vec<L::Record>,
        observer: &mut impl Observer<E::Info, L::Record>,
    ) -> Result<Termination, LearnError<E::Error>> {
        for update in history.len()..self.max_updates {
            let step = Step { run_seed, update };
            let record = learner.update(env, policy, step, history.last(), observer)?;
            let keep_going = observer.on_update(update, &record, policy);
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
