//! The seam between a policy-search method and the loop that runs it (argmin's `Solver`
//! shape: the learner's state in — its previous update's record —, the next record out;
//! observers apart). eNAC ([`crate::Enac`]) is the first implementation.

use serde::Serialize;
use serde::de::DeserializeOwned;
use thiserror::Error;

use crate::{Environment, EpisodeOutcome, EpisodeRecord, GaussianPolicy};

/// A policy's judgement for a learner's safeguard: its deterministic return, or why it is
/// unacceptable (`failure`).
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// The deterministic return (NaN where it could not be computed).
    pub value: f64,
    /// Why the policy is unacceptable, if it is.
    pub failure: Option<String>,
}

/// The oracle a learner's safeguard acts on: it judges a trial policy (its deterministic
/// return, or why it is unacceptable). The default accepts every step.
pub trait Judge {
    /// The verdict on `policy`.
    fn judge(&mut self, _policy: &GaussianPolicy) -> Verdict {
        Verdict {
            value: 0.0,
            failure: None,
        }
    }
}

/// Called by the learner and the executor; every method has a default that does nothing.
/// `I` is the environment's step info, `R` the learner's update record. An observer is also
/// the [`Judge`] of the learner's trial steps.
pub trait Observer<I, R>: Judge {
    /// After each episode.
    fn on_episode(&mut self, _update: usize, _episode: usize, _outcome: &EpisodeOutcome<I>) {}
    /// After each parameter update, with the policy after it; return `false` to stop.
    fn on_update(&mut self, _update: usize, _record: &R, _policy: &GaussianPolicy) -> bool {
        true
    }
}

/// What every learner's update record tells: the summaries, the return criterion and the
/// reports read these, whatever the learner.
pub trait UpdateStats {
    /// The update's episodes (the learner's; a safeguard's deterministic trials apart).
    fn episodes(&self) -> &[EpisodeRecord];
    /// The average reward of every episode of the update.
    fn episode_returns(&self) -> Vec<f64> {
        self.episodes().iter().map(|e| e.average_reward).collect()
    }
    /// The environment steps (samples) the episodes took.
    fn steps(&self) -> usize {
        self.episodes().iter().map(|e| e.steps).sum()
    }
    /// Their mean.
    fn mean_return(&self) -> f64 {
        let r = self.episode_returns();
        r.iter().sum::<f64>() / r.len().max(1) as f64
    }
    /// Whether the learner's own stopping criterion for the update was met.
    fn converged(&self) -> bool;
    /// The criterion's value, where it is an angle between gradient estimates (degrees).
    fn angle_deg(&self) -> Option<f64> {
        None
    }
    /// Steps a safeguard tried and rejected in the update.
    fn rejected_steps(&self) -> usize {
        0
    }
}

/// Which update of which run a learner is asked for: the seeds of its episodes derive from
/// these ([`crate::episode_seed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UpdateId {
    /// The run's seed.
    pub run_seed: u64,
    /// Update index, from 0.
    pub update: usize,
}

/// A policy-search method: one parameter update of `policy` on `env`, given the record of
/// the previous update (the learner's state: its baseline, its trust region), returning the
/// new record. The record is saved with the run, so that a resumed run continues
/// identically.
pub trait Learner {
    /// One update's record.
    type Record: UpdateStats + Clone + Serialize + DeserializeOwned;

    /// Runs the update's episodes (reporting each to `observer`, which also judges trial
    /// policies) and changes `policy`.
    fn update<E: Environment>(
        &self,
        env: &mut E,
        policy: &mut GaussianPolicy,
        id: UpdateId,
        previous: Option<&Self::Record>,
        observer: &mut impl Observer<E::Info, Self::Record>,
    ) -> Result<Self::Record, LearnError<E::Error>>;
}

/// Why an update failed.
#[derive(Debug, Error)]
pub enum LearnError<E: std::error::Error + 'static> {
    /// The environment failed (a simulation blew up).
    #[error("episode {episode} of update {update}: {source}")]
    Environment {
        /// Update index, from 0.
        update: usize,
        /// Episode index within the update, from 0.
        episode: usize,
        #[source]
        /// The environment's error.
        source: E,
    },
    /// The estimate is not finite.
    #[error("update {update}: the gradient estimate is not finite")]
    NonFinite {
        /// Update index, from 0.
        update: usize,
    },
    /// The previous update's record is another learner's (a checkpoint of another
    /// configuration).
    #[error("update {update}: the previous update's record is another learner's")]
    OtherLearner {
        /// Update index, from 0.
        update: usize,
    },
    /// The learner's settings do not fit the policy (a search box of another dimension).
    #[error("update {update}: {reason}")]
    Mismatch {
        /// Update index, from 0.
        update: usize,
        /// What does not fit.
        reason: String,
    },
    /// The estimate's linear system has no solution (ridge regression whose matrix is
    /// singular).
    #[error("update {update}: the regression's matrix is singular")]
    Singular {
        /// Update index, from 0.
        update: usize,
    },
}

/// A learner's setting that is out of its range: the field and what was expected.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{field} = {value}: expected {expected}")]
pub struct ConfigError {
    /// The setting's name.
    pub field: &'static str,
    /// The value given.
    pub value: String,
    /// What was expected.
    pub expected: &'static str,
}
