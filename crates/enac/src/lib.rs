//! enac: the episodic Natural Actor-Critic (thesis Chapter 3, Section 4-2; Peters and Schaal
//! 2008), for any episodic environment. It knows nothing of hexapods.
//!
//! - [`Environment`]: `reset(seed)` and `step(action)` returning observation, reward,
//!   `terminated`, `truncated` and a typed info value (the Gymnasium shape).
//! - [`FeatureMap`]: constant, polynomial, Fourier and bilinear features (Eq. 4-24..4-30), with
//!   the periodic states declared.
//! - [`GaussianPolicy`]: `a ~ N(W φ(s), diag σ²)` with learned standard deviations
//!   (Eq. 4-32..4-40).
//! - [`Enac`]: one parameter update of Algorithm 3-3 (Eq. 3-55..3-62) with the stopping
//!   criterion of Algorithm 4-1, for the discounted and the average-reward settings, and its
//!   step rules (the thesis's `α_a w`, a KL-normalized step, a trust region in action space).
//! - [`Learner`]: the seam for a policy-search method — one update from the previous
//!   update's record — with [`UpdateStats`] that every record gives; [`Enac`] implements it,
//!   with the [`Safeguard`]'s backtracking line search.
//! - [`Bayes`]: Bayesian optimisation of the mean weights, Gaussian processes on the return
//!   and on the environment's constraint ([`Environment::constraint`]).
//! - [`Executor`]: the loop over any learner's updates, with iteration limits, the return
//!   criterion of Algorithm 4-2, named termination reasons and observers.
//! - [`lqr`]: the scalar discounted LQR, a problem with a known optimum, and [`lqr::learn`],
//!   the validation that eNAC finds its Riccati gain (`cargo run --release --example lqr`).

mod any;
mod ars;
mod bayes;
mod cmaes;
mod enac;
mod env;
mod executor;
mod explore;
mod fd;
mod features;
mod gp;
mod learner;
pub mod lqr;
mod pgpe;
mod policy;
mod seeds;
mod step;
mod vpg;

pub use any::{AnyLearner, LEARNER_KINDS, LearnerConfig, LearnerRecord};
pub use ars::{Ars, ArsConfig, ArsRecord};
pub use bayes::{Bayes, BayesConfig, BayesRecord, LinearConstraint, Prediction, Sample};
pub use cmaes::{CmaState, Cmaes, CmaesConfig, CmaesRecord};
pub use enac::{
    Baseline, Enac, EnacConfig, EpisodeOutcome, EpisodeRecord, Estimate, Regression, Setting,
    UpdateRecord, run_deterministic, run_episode,
};
pub use env::{Environment, Transition};
pub use executor::{Executor, ReturnCriterion, Termination};
pub use explore::mean_std;
pub use fd::{FdConfig, FiniteDifference};
pub use features::{FeatureConfig, FeatureMap, MAX_FEATURE_ORDER};
pub use learner::{
    ConfigError, Judge, LearnError, Learner, Observer, UpdateId, UpdateStats, Verdict,
};
pub use pgpe::{Pgpe, PgpeConfig, PgpeRecord};
pub use policy::{GaussianPolicy, PolicyError, PolicyParams};
pub use seeds::episode_seed;
pub use step::{Direction, RejectedStep, Safeguard, StepRule, StepSettings};
pub use vpg::{Vpg, VpgConfig};
