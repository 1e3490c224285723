//! The executor: the loop over parameter updates (Algorithm 3-3 lines 1, 13) of any
//! [`Learner`], with an iteration limit, the return criterion of Algorithm 4-2, observers
//! and named termination reasons (argmin's `Executor` shape).

use serde::{Deserialize, Serialize};

use crate::learner::{LearnError, Learner, Observer, UpdateId, UpdateStats};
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
    /// The run's episode budget was spent.
    EpisodeBudgetSpent,
    /// The run's budget of environment steps (simulated time) was spent.
    StepBudgetSpent,
}

/// Algorithm 4-2's criterion: stop once the mean return of the last update differs from the
/// one `horizon` updates before by less than `epsilon`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReturnCriterion {
    /// ε_J: the change of the mean return that counts as none. Range (0, 1].
    pub epsilon: f64,
    /// τ_J: how many updates back it compares with. Range 1..=100.
    pub horizon: usize,
}

impl ReturnCriterion {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), crate::ConfigError> {
        if !(self.epsilon > 0.0 && self.epsilon <= 1.0) {
            return Err(crate::ConfigError {
                field: "return_criterion.epsilon",
                value: format!("{:?}", self.epsilon),
                expected: "a change of the mean return in (0, 1]",
            });
        }
        if !(1..=100).contains(&self.horizon) {
            return Err(crate::ConfigError {
                field: "return_criterion.horizon",
                value: self.horizon.to_string(),
                expected: "1..=100 updates",
            });
        }
        Ok(())
    }

    /// Whether `history` meets it.
    pub fn met<R: UpdateStats>(&self, history: &[R]) -> bool {
        let n = history.len();
        n > self.horizon
            && (history[n - 1 - self.horizon].mean_return() - history[n - 1].mean_return()).abs()
                < self.epsilon
    }
}

/// The update loop's limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Executor {
    /// Number of parameter updates (Section 5-1: 20).
    pub max_updates: usize,
    /// Optional return criterion of Algorithm 4-2 on the updates' mean returns; the thesis
    /// fixes the number of updates instead (Section 5-1).
    pub return_criterion: Option<ReturnCriterion>,
    /// The most learner episodes a run may use (the safeguard's deterministic evaluations
    /// apart): no update starts once they are used, so that learners of different episodes
    /// per update can be given the same budget. None: no limit.
    pub max_episodes: Option<usize>,
    /// The most environment steps (samples) the learner's episodes may take, a budget of
    /// simulated time for a task of a fixed sample rate; counted as `max_episodes`. None: no
    /// limit.
    pub max_steps: Option<usize>,
}

impl Default for Executor {
    fn default() -> Self {
        Self {
            max_updates: 20,
            return_criterion: None,
            max_episodes: None,
            max_steps: None,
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
        let converged =
            |history: &[L::Record]| self.return_criterion.is_some_and(|c| c.met(history));
        let spent = |history: &[L::Record]| {
            let used = |count: fn(&L::Record) -> usize| history.iter().map(count).sum::<usize>();
            if self
                .max_episodes
                .is_some_and(|b| used(|r| r.episodes().len()) >= b)
            {
                Some(Termination::EpisodeBudgetSpent)
            } else if self.max_steps.is_some_and(|b| used(|r| r.steps()) >= b) {
                Some(Termination::StepBudgetSpent)
            } else {
                None
            }
        };
        for update in history.len()..self.max_updates {
            // (checked before the update too, so that a resumed run stops where it stopped)
            if converged(history) {
                return Ok(Termination::ReturnConverged);
            }
            if let Some(reason) = spent(history) {
                return Ok(reason);
            }
            let id = UpdateId { run_seed, update };
            let record = learner.update(env, policy, id, history.last(), observer)?;
            let keep_going = observer.on_update(update, &record, policy);
            history.push(record);
            if !keep_going {
                return Ok(Termination::StoppedByObserver);
            }
        }
        if converged(history) {
            return Ok(Termination::ReturnConverged);
        }
        Ok(Termination::MaxUpdatesReached)
    }
}
