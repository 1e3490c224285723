//! The learners behind one configuration: `[learner] kind = "enac" | "vpg" | "fd" | "pgpe" |
//! "cmaes" | "ars" | "bayes"` with each one's settings ([`LearnerConfig`]), one record type for all
//! ([`LearnerRecord`], tagged by the same `kind`), and [`AnyLearner`], which runs whichever
//! was chosen behind the [`Learner`] trait.

use serde::{Deserialize, Serialize};

use crate::ars::{Ars, ArsConfig, ArsRecord};
use crate::bayes::{Bayes, BayesConfig, BayesRecord};
use crate::cmaes::{Cmaes, CmaesConfig, CmaesRecord};
use crate::fd::{FdConfig, FiniteDifference};
use crate::learner::{
    ConfigError, Judge, LearnError, Learner, Observer, UpdateId, UpdateStats, Verdict,
};
use crate::pgpe::{Pgpe, PgpeConfig, PgpeRecord};
use crate::vpg::{Vpg, VpgConfig};
use crate::{Enac, EnacConfig, Environment, EpisodeOutcome, GaussianPolicy, UpdateRecord};

/// A learner and its settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LearnerConfig {
    /// The episodic Natural Actor-Critic (thesis Chapter 3).
    Enac(EnacConfig),
    /// The vanilla policy gradient (REINFORCE with the optimal baseline).
    Vpg(VpgConfig),
    /// The finite-difference gradient.
    Fd(FdConfig),
    /// Parameter-exploring policy gradients.
    Pgpe(PgpeConfig),
    /// The covariance matrix adaptation evolution strategy.
    Cmaes(CmaesConfig),
    /// Augmented random search.
    Ars(ArsConfig),
    /// Bayesian optimisation.
    Bayes(BayesConfig),
}

/// The kinds [`LearnerConfig`] offers, as written in a configuration.
pub const LEARNER_KINDS: [&str; 7] = ["enac", "vpg", "fd", "pgpe", "cmaes", "ars", "bayes"];

impl Default for LearnerConfig {
    fn default() -> Self {
        Self::Enac(EnacConfig::default())
    }
}

impl LearnerConfig {
    /// The learner `kind` (one of [`LEARNER_KINDS`]) with its default settings.
    pub fn default_of(kind: &str) -> Option<Self> {
        Some(match kind {
            "enac" => Self::Enac(EnacConfig::default()),
            "vpg" => Self::Vpg(VpgConfig::default()),
            "fd" => Self::Fd(FdConfig::default()),
            "pgpe" => Self::Pgpe(PgpeConfig::default()),
            "cmaes" => Self::Cmaes(CmaesConfig::default()),
            "ars" => Self::Ars(ArsConfig::default()),
            "bayes" => Self::Bayes(BayesConfig::default()),
            _ => return None,
        })
    }

    /// Its kind, as written in a configuration.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Enac(_) => "enac",
            Self::Vpg(_) => "vpg",
            Self::Fd(_) => "fd",
            Self::Pgpe(_) => "pgpe",
            Self::Cmaes(_) => "cmaes",
            Self::Ars(_) => "ars",
            Self::Bayes(_) => "bayes",
        }
    }

    /// The most episodes one update may use (the learner's; the safeguard's deterministic
    /// evaluations apart) for a policy of `n_weights` mean weights, and the most
    /// deterministic evaluations a safeguard adds to it.
    pub fn episodes_per_update(&self, n_weights: usize) -> (usize, usize) {
        let trials = |g: Option<crate::Safeguard>| g.map_or(0, |g| g.max_backtracks + 1);
        match self {
            Self::Enac(c) => (c.max_episodes, trials(c.steps.safeguard)),
            Self::Vpg(c) => (c.episodes, trials(c.steps.safeguard)),
            Self::Fd(c) => (c.perturbations + 1, trials(c.steps.safeguard)),
            Self::Pgpe(c) => (2 * c.pairs, 0),
            Self::Cmaes(c) => (c.population(n_weights), 0),
            Self::Ars(c) => (2 * c.directions, 0),
            Self::Bayes(_) => (1, 0),
        }
    }
}

/// One update's record, whichever the learner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LearnerRecord {
    /// eNAC's.
    Enac(UpdateRecord),
    /// The vanilla gradient's (eNAC's fields; no angle criterion).
    Vpg(UpdateRecord),
    /// The finite-difference gradient's.
    Fd(UpdateRecord),
    /// PGPE's.
    Pgpe(PgpeRecord),
    /// CMA-ES's.
    Cmaes(CmaesRecord),
    /// ARS's.
    Ars(ArsRecord),
    /// Bayesian optimisation's.
    Bayes(BayesRecord),
}

impl LearnerRecord {
    /// The steps a safeguard rejected (none for the learners without one).
    pub fn rejected(&self) -> &[crate::RejectedStep] {
        match self {
            Self::Enac(r) | Self::Vpg(r) | Self::Fd(r) => &r.rejected,
            _ => &[],
        }
    }

    fn stats(&self) -> &dyn UpdateStats {
        match self {
            Self::Enac(r) | Self::Vpg(r) | Self::Fd(r) => r,
            Self::Pgpe(r) => r,
            Self::Cmaes(r) => r,
            Self::Ars(r) => r,
            Self::Bayes(r) => r,
        }
    }
}

impl UpdateStats for LearnerRecord {
    fn episodes(&self) -> &[crate::EpisodeRecord] {
        self.stats().episodes()
    }
    fn converged(&self) -> bool {
        self.stats().converged()
    }
    fn angle_deg(&self) -> Option<f64> {
        self.stats().angle_deg()
    }
    fn rejected_steps(&self) -> usize {
        self.stats().rejected_steps()
    }
}

/// The learner a [`LearnerConfig`] chose, its settings checked.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyLearner {
    /// eNAC.
    Enac(Enac),
    /// The vanilla gradient.
    Vpg(Vpg),
    /// The finite-difference gradient.
    Fd(FiniteDifference),
    /// PGPE.
    Pgpe(Pgpe),
    /// CMA-ES.
    Cmaes(Cmaes),
    /// ARS.
    Ars(Ars),
    /// Bayesian optimisation.
    Bayes(Bayes),
}

impl AnyLearner {
    /// Checks the settings and builds the learner.
    pub fn new(config: LearnerConfig) -> Result<Self, ConfigError> {
        Ok(match config {
            LearnerConfig::Enac(c) => Self::Enac(Enac::new(c)?),
            LearnerConfig::Vpg(c) => Self::Vpg(Vpg::new(c)?),
            LearnerConfig::Fd(c) => Self::Fd(FiniteDifference::new(c)?),
            LearnerConfig::Pgpe(c) => Self::Pgpe(Pgpe::new(c)?),
            LearnerConfig::Cmaes(c) => Self::Cmaes(Cmaes::new(c)?),
            LearnerConfig::Ars(c) => Self::Ars(Ars::new(c)?),
            LearnerConfig::Bayes(c) => Self::Bayes(Bayes::new(c)?),
        })
    }
}

/// An observer of [`LearnerRecord`]s seen by a learner of its own record type: the learner
/// only reports episodes and asks for verdicts; the executor reports the updates.
struct Inner<'a, O>(&'a mut O);

impl<O: Judge> Judge for Inner<'_, O> {
    fn judge(&mut self, policy: &GaussianPolicy) -> Verdict {
        self.0.judge(policy)
    }
}

impl<I, R, O: Observer<I, LearnerRecord>> Observer<I, R> for Inner<'_, O> {
    fn on_episode(&mut self, update: usize, episode: usize, outcome: &EpisodeOutcome<I>) {
        self.0.on_episode(update, episode, outcome);
    }
}

/// Runs `learner`'s update with the previous record of its own kind.
fn run<L: Learner, E: Environment>(
    learner: &L,
    (env, policy, id): (&mut E, &mut GaussianPolicy, UpdateId),
    previous: Result<Option<&L::Record>, ()>,
    observer: &mut impl Observer<E::Info, LearnerRecord>,
    wrap: fn(L::Record) -> LearnerRecord,
) -> Result<LearnerRecord, LearnError<E::Error>> {
    let previous = previous.map_err(|()| LearnError::OtherLearner { update: id.update })?;
    learner
        .update(env, policy, id, previous, &mut Inner(observer))
        .map(wrap)
}

impl Learner for AnyLearner {
    type Record = LearnerRecord;

    fn update<E: Environment>(
        &self,
        env: &mut E,
        policy: &mut GaussianPolicy,
        id: UpdateId,
        previous: Option<&LearnerRecord>,
        observer: &mut impl Observer<E::Info, LearnerRecord>,
    ) -> Result<LearnerRecord, LearnError<E::Error>> {
        use LearnerRecord as R;
        let ctx = (env, policy, id);
        // the previous record, if it is of this learner's kind
        macro_rules! prev {
            ($variant:path) => {
                match previous {
                    None => Ok(None),
                    Some($variant(r)) => Ok(Some(r)),
                    Some(_) => Err(()),
                }
            };
        }
        match self {
            Self::Enac(l) => run(l, ctx, prev!(R::Enac), observer, R::Enac),
            Self::Vpg(l) => run(l, ctx, prev!(R::Vpg), observer, R::Vpg),
            Self::Fd(l) => run(l, ctx, prev!(R::Fd), observer, R::Fd),
            Self::Pgpe(l) => run(l, ctx, prev!(R::Pgpe), observer, R::Pgpe),
            Self::Cmaes(l) => run(l, ctx, prev!(R::Cmaes), observer, R::Cmaes),
            Self::Ars(l) => run(l, ctx, prev!(R::Ars), observer, R::Ars),
            Self::Bayes(l) => run(l, ctx, prev!(R::Bayes), observer, R::Bayes),
        }
    }
}
