//! Learning experiments (thesis Chapter 5): independent runs of eNAC on the hexapod task, each
//! a series of parameter updates, with per-update records, validity checks, checkpoints and
//! the summary statistics of Section 5-2-2.
//!
//! Hierarchy (Section 5-2-1, footnote 7): episode → parameter update → run → experiment.
//! Every random draw comes from seeds derived from the experiment seed and the run, update and
//! episode indices, so results are the same whatever the number of threads and whether a
//! run was interrupted and resumed.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use enac::{
    AnyLearner, Executor, FeatureConfig, FeatureMap, GaussianPolicy, Learner, Observer,
    PolicyParams, ReturnCriterion, Termination, UpdateStats, Verdict, episode_seed,
};
pub use enac::{LearnerConfig, LearnerRecord};
use hexsim::Integrator;
use serde::{Deserialize, Serialize};

use crate::config::{ConfigSource, ConstantPolicy, Scenario, World};
use crate::reward::RewardConfig;
use crate::share::{ShareReached, median};
use crate::task::{HexapodEnv, PERIODIC, STATE_NAMES, TaskSettings};

/// The task's state names and periodicity, for labelling features.
pub const STATE_FEATURES: ([&str; 8], [bool; 8]) = (STATE_NAMES, PERIODIC);

/// The experiment's size and seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExperimentSection {
    /// A name for reports and the default folder `runs/<name>`: letters, digits, `-`, `_`
    /// and `.`, not starting with `.`.
    pub name: String,
    /// Independent runs (Table 5-4: 30; Table 5-6: 5). Range 1..=10000.
    pub runs: usize,
    /// Parameter updates per run (Section 5-1: 20). Range 1..=10000.
    pub updates: usize,
    /// Seed of the experiment; run r uses `episode_seed(seed, r, u64::MAX)`.
    pub seed: u64,
    /// Re-simulate each valid run's final policy with `reference_integrator` (RK4 at 10 µs
    /// by default, about 4 s per episode) from the nominal start, and from
    /// `reference_starts` seeded random starts, and report whether it holds there: its
    /// return within 1% of the experiment's integrator's, and no body contact. A random
    /// start on which the experiment's own integrator keeps the body `reference_band_m` or
    /// more above the ground is judged by it alone (docs/learning.md, "The reference
    /// check"); the others by the reference.
    pub reference_check: bool,
    /// Random starts of the reference check besides the nominal one, drawn from the
    /// thesis's start distribution (Section 5-1, `episode.start_sigma`). Range 0..=1000.
    pub reference_starts: usize,
    /// The body clearance (m) from which the experiment's own integrator decides a random
    /// start's verdict without the reference: more than the two ever differ over the
    /// benchmark set's verdicts (`gaitlab bench --verdicts`: 7.4 mm without friction, 7.3 mm
    /// with μ = 0.6). 0 sends only the starts the experiment's integrator puts on the ground
    /// to the reference; infinite (`inf`) sends every one. Range [0, ∞].
    pub reference_band_m: f64,
    /// The integrator that judges the final policies (RK4 at 10 µs by default: the
    /// reference of docs/simulator.md, on the configuration's own robot model).
    pub reference_integrator: Integrator,
    /// The safeguard rejects a step whose deterministic episode brings the body closer to the
    /// ground than this (m), not only one that touches: on rough ground the lowest point of
    /// a fast gait differs between integrators by millimetres. Range [0, 0.05].
    pub body_margin_m: f64,
    /// Stop a run early by Algorithm 4-2's return criterion (`{ epsilon, horizon }`); none by
    /// default: the thesis runs a fixed number of updates (Section 5-1). A run that stopped
    /// keeps its last returns in the summary's means over the later updates.
    pub return_criterion: Option<ReturnCriterion>,
    /// A landscape of constant policies (`gaitlab landscape`'s landscape.json, relative to
    /// the configuration's folder): the summary reports the fraction of its best feasible
    /// return reached, and the report draws the runs' paths over it.
    pub landscape: Option<PathBuf>,
    /// The most learner episodes a run may use (the deterministic evaluations apart): no
    /// update starts once they are spent; `gaitlab compare` gives every learner the same.
    /// Range 1..=10000000; none: `updates` alone limits a run.
    pub episode_budget: Option<usize>,
    /// The most simulated time a run's learner episodes may take (s; the deterministic
    /// evaluations apart): `episode.sample_rate_hz` times it is the executor's budget of
    /// samples. Range (0, 10⁹] s; none: no limit.
    pub simulated_budget_s: Option<f64>,
}

impl Default for ExperimentSection {
    fn default() -> Self {
        Self {
            name: "experiment".into(),
            runs: 30,
            updates: 20,
            seed: 1,
            reference_check: false,
            reference_starts: DEFAULT_REFERENCE_STARTS,
            reference_band_m: DEFAULT_REFERENCE_BAND_M,
            reference_integrator: REFERENCE_INTEGRATOR,
            body_margin_m: 0.0,
            return_criterion: None,
            landscape: None,
            episode_budget: None,
            simulated_budget_s: None,
        }
    }
}

/// The policy (Table 5-2, Section 5-1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PolicyConfig {
    /// Feature map of both actions (Table 5-2).
    pub features: FeatureConfig,
    /// The initial constants `phi_l`, `phi_t` (Section 5-1: 0.4, −0.4); all other weights
    /// start at 0.
    #[serde(flatten)]
    pub initial: ConstantPolicy,
    /// Initial standard deviations σ_φl, σ_φt (Table 5-2: 0.02); range (0, 1] rad.
    pub sigma: [f64; 2],
    /// Whether σ is learned (Eq. 4-38, 4-39: yes).
    pub learn_sigma: bool,
    /// Floor of σ after each update (σ must not reach zero: the policy gradient's
    /// `1/σ` terms would blow up); default 10% of 0.02; range (0, min σ].
    pub sigma_floor: f64,
}

impl PolicyConfig {
    /// Checks the angles, the features, σ in (0, 1] rad and the floor in (0, min σ].
    pub fn validate(&self) -> anyhow::Result<()> {
        self.initial.angles()?;
        self.features
            .validate()
            .map_err(|e| anyhow::anyhow!("policy.{e}"))?;
        for s in self.sigma {
            anyhow::ensure!(
                s > 0.0 && s <= 1.0,
                "policy.sigma = {:?}: expected standard deviations in (0, 1] rad",
                self.sigma
            );
        }
        let least = self.sigma[0].min(self.sigma[1]);
        anyhow::ensure!(
            self.sigma_floor > 0.0 && self.sigma_floor <= least,
            "policy.sigma_floor = {:?}: expected a floor in (0, {least}] rad, at most the smallest sigma",
            self.sigma_floor
        );
        Ok(())
    }
}

impl Default for PolicyConfig {
    fn default() -> Self {
        Self {
            features: FeatureConfig::default(),
            initial: ConstantPolicy::default(),
            sigma: [0.02, 0.02],
            learn_sigma: true,
            sigma_floor: 0.002,
        }
    }
}

/// The most simulated time an experiment may ask for (s): about twelve days at 1000 times
/// real time.
pub const MAX_SIMULATED_S: f64 = 1e9;

/// Everything `gaitlab experiment` needs: the scenario, the task (reward, policy) and the
/// learner; `configs/exp1-flat.toml` and `configs/exp2-rough.toml` hold gaitlab's settings,
/// `configs/thesis/` the thesis's.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct ExperimentConfig {
    /// Runs, updates, seed, checks.
    pub experiment: ExperimentSection,
    #[serde(flatten)]
    /// Robot, gait, terrain, episode and integrator.
    pub scenario: Scenario,
    /// The reward (Section 4-1-3).
    pub reward: RewardConfig,
    /// The policy (Table 5-2).
    pub policy: PolicyConfig,
    /// The learner.
    pub learner: LearnerConfig,
    /// The settings of other learners (`[[learners]]` tables, each with its `kind`), for
    /// `gaitlab compare` and `gaitlab experiment --learner KIND`; a kind not listed runs with
    /// its defaults (for eNAC, the thesis's).
    pub learners: Vec<LearnerConfig>,
    /// The thesis's figures for this experiment (docs/learning.md), reported next to ours.
    pub thesis: BTreeMap<String, f64>,
}

impl ExperimentConfig {
    /// Reads a TOML file; relative paths in it are relative to its folder.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        Self::from_source(&ConfigSource::file(path)?)
    }

    /// The configuration of `source`, its relative paths resolved.
    pub fn from_source(source: &ConfigSource) -> anyhow::Result<Self> {
        let mut c: Self = source.parse(&["policy"])?;
        let base = source.base();
        c.scenario.resolve_paths(base);
        if let Some(l) = c.experiment.landscape.as_mut()
            && l.is_relative()
        {
            *l = base.join(&*l);
        }
        Ok(c)
    }

    /// Checks every section.
    pub fn validate(&self) -> anyhow::Result<()> {
        self.scenario.validate()?;
        anyhow::ensure!(
            self.scenario.episode.seed.is_none(),
            "episode.seed: an experiment draws its episodes' start states from experiment.seed; remove episode.seed"
        );
        let name = &self.experiment.name;
        anyhow::ensure!(
            !name.is_empty()
                && !name.starts_with('.')
                && name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)),
            "experiment.name = {name:?}: expected a folder name of letters, digits, '-', '_' and '.', not starting with '.' (it names runs/<name>)"
        );
        anyhow::ensure!(
            (1..=10_000).contains(&self.experiment.runs),
            "experiment.runs = {}: expected 1..=10000 runs",
            self.experiment.runs
        );
        anyhow::ensure!(
            self.experiment.updates <= 10_000,
            "experiment.updates = {}: expected 1..=10000 updates",
            self.experiment.updates
        );
        anyhow::ensure!(
            self.experiment.updates > 0,
            "experiment.updates = 0: expected at least one update"
        );
        anyhow::ensure!(
            (0.0..=0.05).contains(&self.experiment.body_margin_m),
            "experiment.body_margin_m = {}: expected [0, 0.05] m",
            self.experiment.body_margin_m
        );
        anyhow::ensure!(
            self.experiment.reference_starts <= 1000,
            "experiment.reference_starts = {}: expected 0..=1000 random starts",
            self.experiment.reference_starts
        );
        anyhow::ensure!(
            self.experiment.reference_band_m >= 0.0,
            "experiment.reference_band_m = {}: expected a clearance in [0, inf] m",
            self.experiment.reference_band_m
        );
        self.experiment
            .reference_integrator
            .validate()
            .map_err(|e| anyhow::anyhow!("experiment.reference_integrator: {e}"))?;
        if let Some(b) = self.experiment.episode_budget {
            anyhow::ensure!(
                (1..=10_000_000).contains(&b),
                "experiment.episode_budget = {b}: expected 1..=10000000 episodes per run"
            );
        }
        if let Some(b) = self.experiment.simulated_budget_s {
            anyhow::ensure!(
                b > 0.0 && b <= MAX_SIMULATED_S,
                "experiment.simulated_budget_s = {b:?}: expected (0, 1e9] s of simulated time per run"
            );
        }
        if let Some(c) = &self.experiment.return_criterion {
            c.validate()
                .map_err(|e| anyhow::anyhow!("experiment.{e}"))?;
        }
        self.reward.validate()?;
        self.policy.validate()?;
        let (episodes, simulated_s) = self.work();
        anyhow::ensure!(
            simulated_s <= MAX_SIMULATED_S,
            "the experiment asks for up to {episodes:.3e} episodes, {:.3e} s of simulated time (experiment.runs x experiment.updates x learner.max_episodes x episode.duration_s): more than {MAX_SIMULATED_S:e} s, weeks on this machine; make it smaller",
            simulated_s
        );
        AnyLearner::new(self.learner.clone()).map_err(|e| anyhow::anyhow!("learner.{e}"))?;
        self.check_dimension("learner", &self.learner)?;
        let mut kinds = vec![self.learner.kind()];
        for (i, l) in self.learners.iter().enumerate() {
            anyhow::ensure!(
                !kinds.contains(&l.kind()),
                "learners[{i}]: a second {} learner; list each kind once, and not [learner]'s",
                l.kind()
            );
            kinds.push(l.kind());
            AnyLearner::new(l.clone()).map_err(|e| anyhow::anyhow!("learners[{i}].{e}"))?;
            self.check_dimension(&format!("learners[{i}]"), l)?;
        }
        Ok(())
    }

    /// A learner's search box, where it has one, fits the policy's mean weights.
    fn check_dimension(&self, field: &str, learner: &LearnerConfig) -> anyhow::Result<()> {
        let weights = 2 * FeatureMap::new(self.policy.features, &STATE_NAMES, &PERIODIC).dim();
        if let LearnerConfig::Bayes(b) = learner {
            anyhow::ensure!(
                b.bounds.len() == weights,
                "{field}.bounds = {:?}: expected {weights} [low, high] pairs, one per mean weight of the policy (policy.features: {} per action)",
                b.bounds,
                weights / 2
            );
        }
        Ok(())
    }

    /// The most work the experiment can ask for: episodes (the learner's, at most
    /// `max_episodes` per update, and the deterministic evaluations: one per update, the
    /// safeguard's trials, the initial one) and the simulated time they take (s).
    pub fn work(&self) -> (f64, f64) {
        let (learner_episodes, trials) = self.learner_work();
        let updates = self.experiment.updates as f64;
        let runs = self.experiment.runs as f64;
        let episodes = runs * (1.0 + learner_episodes + updates * (1 + trials) as f64);
        (episodes, episodes * self.scenario.episode.duration_s)
    }

    /// The learner's episodes a run takes at most (its updates, or the episode budget and the
    /// update that crosses it), and the trial episodes of its safeguard per update.
    fn learner_work(&self) -> (f64, usize) {
        // (the features are checked before: validate)
        let weights = 2 * FeatureMap::new(self.policy.features, &STATE_NAMES, &PERIODIC).dim();
        let (learner, trials) = self.learner.episodes_per_update(weights);
        let updates = self.experiment.updates as f64;
        let episodes = match self.experiment.episode_budget {
            Some(budget) => (updates * learner as f64).min((budget + learner) as f64),
            None => updates * learner as f64,
        };
        (episodes, trials)
    }

    /// The learner's episodes a run takes at most (what a progress bar counts).
    pub fn learner_episodes_per_run(&self) -> usize {
        self.learner_work().0 as usize
    }

    /// The settings of learner `kind` (one of [`enac::LEARNER_KINDS`]): `[learner]`'s if it
    /// is of that kind, else the `[[learners]]` entry of that kind, else the kind's
    /// defaults.
    pub fn learner_of(&self, kind: &str) -> Option<LearnerConfig> {
        std::iter::once(&self.learner)
            .chain(&self.learners)
            .find(|l| l.kind() == kind)
            .cloned()
            .or_else(|| LearnerConfig::default_of(kind))
    }

    /// The same experiment with learner `kind` ([`Self::learner_of`]), named
    /// `<name>-<kind>` where that is not `[learner]`'s kind; `None` for an unknown kind.
    pub fn with_learner(&self, kind: &str) -> Option<Self> {
        let mut c = self.clone();
        c.learner = self.learner_of(kind)?;
        c.learners.clear();
        if kind != self.learner.kind() {
            c.experiment.name = format!("{}-{kind}", self.experiment.name);
        }
        Some(c)
    }

    /// The learning task's settings.
    pub fn task(&self) -> anyhow::Result<TaskSettings> {
        let e = &self.scenario.episode;
        Ok(TaskSettings {
            gait: self.scenario.gait.plan()?,
            reference: self.scenario.reference.kind,
            impact: self.scenario.impact()?,
            reward: self.reward,
            integrator: self.scenario.integrator,
            episode: e.clone(),
            body_margin_m: self.experiment.body_margin_m,
        })
    }

    /// The initial policy (Section 5-1).
    pub fn initial_policy(&self) -> anyhow::Result<GaussianPolicy> {
        let p = &self.policy;
        let features = FeatureMap::new(p.features, &STATE_NAMES, &PERIODIC);
        GaussianPolicy::new(
            features,
            &[p.initial.phi_l, p.initial.phi_t],
            &p.sigma,
            p.learn_sigma,
            p.sigma_floor,
        )
        .map_err(|e| anyhow::anyhow!("policy: {e}"))
    }

    /// The seed of run `r`.
    pub fn run_seed(&self, r: usize) -> u64 {
        episode_seed(self.experiment.seed, r as u64, u64::MAX)
    }
}

/// What one parameter update left, as reported (Section 5-2-2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UpdateSummary {
    /// Update index from 0.
    pub update: usize,
    /// Average reward of every episode of the update (Figure 5-4's curves).
    pub episode_returns: Vec<f64>,
    /// Their mean.
    pub mean_return: f64,
    /// Return of the deterministic policy after the update, from the nominal start.
    pub deterministic_return: f64,
    /// Mean velocity of that deterministic episode (m/s).
    pub deterministic_velocity: f64,
    /// Episodes used.
    pub episodes: usize,
    /// Angle between the last gradient estimates (degrees).
    pub angle_deg: Option<f64>,
    /// Whether the angle criterion was met.
    pub converged: bool,
    /// Policy weights after the update (φ_l's features, then φ_t's).
    pub weights: Vec<f64>,
    /// Standard deviations after the update.
    pub sigma: Vec<f64>,
    /// Steps the safeguard rejected in this update (each is in the learner's record).
    #[serde(default)]
    pub rejected_steps: usize,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum RunStatus {
    /// All updates done and the deterministic policy keeps φ_t < φ_l.
    Valid,
    /// The deterministic policy violated φ_t < φ_l in the evaluation episode (Section 5-1).
    Discarded {
        /// Why.
        reason: String,
    },
    /// A simulation blew up; the run is not counted.
    Failed {
        /// The error.
        error: String,
    },
    /// Not finished yet (a checkpoint).
    InProgress,
}

/// Evaluation of a deterministic policy from the nominal start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Average reward per sample.
    pub average_return: f64,
    /// Mean forward velocity (m/s).
    pub mean_velocity: f64,
    /// Mean electrical power over the episode and after the first cycle (W).
    #[serde(default)]
    pub mean_power: f64,
    #[serde(default)]
    /// Mean power after the first cycle (W).
    pub steady_power: Option<f64>,
    /// The thesis's specific resistance (time average after the first cycle).
    pub specific_resistance: Option<f64>,
    /// Cost of transport after the first cycle.
    pub cost_of_transport: Option<f64>,
    /// Whether the body touched the ground.
    pub body_touched: bool,
    /// Least clearance between body and ground (m).
    #[serde(default)]
    pub min_body_clearance_m: f64,
    /// Samples at which the action had φ_t ≥ φ_l.
    pub constraint_violations: usize,
    /// The actions (φ_l, φ_t) of the episode.
    pub actions: Vec<[f64; 2]>,
}

/// A run's record; also its checkpoint. `R` is the learner's update record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound(deserialize = "R: serde::de::DeserializeOwned"))]
pub struct RunRecord<R = LearnerRecord> {
    /// Run index, from 0.
    pub run: usize,
    /// Seed of the heights.
    pub seed: u64,
    #[serde(flatten)]
    /// How it ended (or that it is in progress).
    pub status: RunStatus,
    /// The deterministic initial policy's evaluation.
    pub initial: Evaluation,
    /// After the last update (for finished runs).
    pub final_evaluation: Option<Evaluation>,
    /// What each update left.
    pub updates: Vec<UpdateSummary>,
    /// The learner's records (for eNAC: baseline, gradients, trust region), needed to
    /// resume.
    pub learner: Vec<R>,
    /// The policy now.
    pub policy: PolicyParams,
    /// The final policy re-simulated with the reference integrator, when asked for.
    #[serde(default)]
    pub reference_check: Option<ReferenceCheck>,
    /// The run stopped before its last update by `experiment.return_criterion`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub stopped_by_return_criterion: bool,
}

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

impl<R> RunRecord<R> {
    /// Episodes used so far.
    pub fn episodes(&self) -> usize {
        self.updates.iter().map(|u| u.episodes).sum()
    }
}

/// Evaluates the deterministic policy from the nominal start (Table 5-3).
pub fn evaluate(
    config: &ExperimentConfig,
    world: &World,
    policy: &GaussianPolicy,
) -> anyhow::Result<Evaluation> {
    evaluate_from(config, world, policy, None)
}

/// Evaluates the deterministic policy from the nominal start (`start` none) or from the
/// random start of seed `start` (Section 5-1).
pub fn evaluate_from(
    config: &ExperimentConfig,
    world: &World,
    policy: &GaussianPolicy,
    start: Option<u64>,
) -> anyhow::Result<Evaluation> {
    let mut env = HexapodEnv::new(
        Arc::clone(&world.model),
        Arc::clone(&world.terrain),
        config.task()?,
        start.is_some(),
    )?;
    let out = enac::run_deterministic(&mut env, policy, start.unwrap_or(0))?;
    let m = env.measures();
    Ok(Evaluation {
        average_return: out.record.average_reward,
        mean_velocity: m.mean_velocity,
        mean_power: m.mean_power,
        steady_power: m.steady_power,
        specific_resistance: m.specific_resistance,
        cost_of_transport: m.cost_of_transport,
        body_touched: m.body_touched,
        min_body_clearance_m: m.min_body_clearance,
        constraint_violations: out.infos.iter().filter(|i| i.constraint_violated).count(),
        actions: out.actions.iter().map(|a| [a[0], a[1]]).collect(),
    })
}

/// The deterministic evaluations of one run, remembered for the last policy evaluated: the
/// safeguard's accepted trial and the record after the update are the same episode.
struct Evaluator<'a> {
    config: &'a ExperimentConfig,
    world: &'a World,
    last: RefCell<Option<(PolicyParams, Evaluation)>>,
}

impl Evaluator<'_> {
    fn evaluate(&self, policy: &GaussianPolicy) -> anyhow::Result<Evaluation> {
        let params = policy.params();
        if let Some((p, e)) = self.last.borrow().as_ref()
            && *p == params
        {
            return Ok(e.clone());
        }
        let e = evaluate(self.config, self.world, policy)?;
        *self.last.borrow_mut() = Some((params, e.clone()));
        Ok(e)
    }

    /// The safeguard's verdict: the deterministic return, unacceptable where the simulation
    /// blew up, the body touched the ground or the action broke φ_t < φ_l.
    fn verdict(&self, policy: &GaussianPolicy) -> Verdict {
        match self.evaluate(policy) {
            Ok(e) => Verdict {
                value: e.average_return,
                failure: if e.body_touched {
                    Some("the body touched the ground".into())
                } else if e.min_body_clearance_m < self.config.experiment.body_margin_m {
                    Some(format!(
                        "the body came within {:.1} mm of the ground (margin {:.1} mm)",
                        1e3 * e.min_body_clearance_m,
                        1e3 * self.config.experiment.body_margin_m
                    ))
                } else if e.constraint_violations > 0 {
                    Some(format!(
                        "phi_t >= phi_l at {} samples",
                        e.constraint_violations
                    ))
                } else {
                    None
                },
            },
            Err(err) => Verdict {
                value: f64::NAN,
                failure: Some(format!("{err:#}")),
            },
        }
    }
}

/// Observer of one run: evaluation, records, checkpoint, progress.
struct RunObserver<'a, R, F: FnMut(&RunRecord<R>)> {
    evaluator: &'a Evaluator<'a>,
    record: RunRecord<R>,
    on_checkpoint: F,
    error: Option<anyhow::Error>,
}

impl<R: UpdateStats + Clone, F: FnMut(&RunRecord<R>)> Observer<crate::task::StepInfo, R>
    for RunObserver<'_, R, F>
{
    fn judge(&mut self, policy: &GaussianPolicy) -> Verdict {
        self.evaluator.verdict(policy)
    }

    fn on_update(&mut self, update: usize, r: &R, policy: &GaussianPolicy) -> bool {
        let eval = match self.evaluator.evaluate(policy) {
            Ok(e) => e,
            Err(e) => {
                self.error = Some(e);
                return false;
            }
        };
        self.record.updates.push(UpdateSummary {
            update,
            episodes: r.episode_returns().len(),
            episode_returns: r.episode_returns(),
            mean_return: r.mean_return(),
            deterministic_return: eval.average_return,
            deterministic_velocity: eval.mean_velocity,
            angle_deg: r.angle_deg(),
            converged: r.converged(),
            weights: policy.weights().to_vec(),
            sigma: policy.sigma().to_vec(),
            rejected_steps: r.rejected_steps(),
        });
        self.record.learner.push(r.clone());
        self.record.policy = policy.params();
        self.record.final_evaluation = Some(eval);
        (self.on_checkpoint)(&self.record);
        true
    }
}

/// What a run reports as it goes.
pub enum RunEvent<'a, R = LearnerRecord> {
    /// An update finished, or the run ended: the record so far, to checkpoint.
    Checkpoint(&'a RunRecord<R>),
    /// The learning ended and the reference check begins: this many reference episodes
    /// (the nominal start and the random starts).
    ReferenceCheck {
        /// Episodes the check simulates with the reference integrator at most.
        episodes: usize,
    },
}

/// Runs (or, given its checkpoint, continues) run `r`; `on_event` hears of every update
/// (with the record so far) and of the reference check's start.
pub fn run_one(
    config: &ExperimentConfig,
    r: usize,
    checkpoint: Option<RunRecord>,
    on_event: impl FnMut(RunEvent<'_>),
) -> anyhow::Result<RunRecord> {
    let learner =
        AnyLearner::new(config.learner.clone()).map_err(|e| anyhow::anyhow!("learner.{e}"))?;
    run_with(&learner, config, r, checkpoint, on_event)
}

/// [`run_one`] with `learner`.
fn run_with<L: Learner>(
    learner: &L,
    config: &ExperimentConfig,
    r: usize,
    checkpoint: Option<RunRecord<L::Record>>,
    mut on_event: impl FnMut(RunEvent<'_, L::Record>),
) -> anyhow::Result<RunRecord<L::Record>> {
    let world = config.scenario.world()?;
    let mut policy = config.initial_policy()?;
    let seed = config.run_seed(r);
    let evaluator = Evaluator {
        config,
        world: &world,
        last: RefCell::new(None),
    };
    let record = match checkpoint {
        // A failed run stays failed; a finished one is only continued to more updates.
        Some(c) if matches!(c.status, RunStatus::Failed { .. }) => return Ok(c),
        Some(c)
            if c.updates.len() >= config.experiment.updates
                && !matches!(c.status, RunStatus::InProgress) =>
        {
            return Ok(c);
        }
        Some(mut c) => {
            policy
                .set_params(&c.policy)
                .map_err(|e| anyhow::anyhow!("checkpoint of run {r}: {e}"))?;
            c.status = RunStatus::InProgress;
            c
        }
        None => RunRecord {
            run: r,
            seed,
            status: RunStatus::InProgress,
            initial: evaluator
                .evaluate(&policy)
                .with_context(|| format!("run {r}: the initial policy's deterministic episode"))?,
            final_evaluation: None,
            updates: Vec::new(),
            learner: Vec::new(),
            policy: policy.params(),
            reference_check: None,
            stopped_by_return_criterion: false,
        },
    };
    let executor = Executor {
        max_updates: config.experiment.updates,
        return_criterion: config.experiment.return_criterion,
        max_episodes: config.experiment.episode_budget,
        max_steps: config
            .experiment
            .simulated_budget_s
            .map(|s| (s * config.scenario.episode.sample_rate_hz).ceil() as usize),
    };
    let mut env = HexapodEnv::new(
        Arc::clone(&world.model),
        Arc::clone(&world.terrain),
        config.task()?,
        true,
    )?;
    let mut history = record.learner.clone();
    let mut observer = RunObserver {
        evaluator: &evaluator,
        record,
        on_checkpoint: |rec: &RunRecord<L::Record>| on_event(RunEvent::Checkpoint(rec)),
        error: None,
    };
    let outcome = executor.run(
        learner,
        &mut env,
        &mut policy,
        seed,
        &mut history,
        &mut observer,
    );
    let mut record = observer.record;
    record.stopped_by_return_criterion = matches!(outcome, Ok(Termination::ReturnConverged))
        && record.updates.len() < config.experiment.updates;
    record.status = match (outcome, observer.error) {
        (Err(e), _) => RunStatus::Failed {
            error: e.to_string(),
        },
        (Ok(_), Some(e)) => RunStatus::Failed {
            error: format!("{e:#}"),
        },
        (Ok(_), None) => match &record.final_evaluation {
            Some(e) if e.constraint_violations > 0 => RunStatus::Discarded {
                reason: format!(
                    "the deterministic policy had phi_t >= phi_l at {} of {} samples",
                    e.constraint_violations,
                    e.actions.len()
                ),
            },
            _ => RunStatus::Valid,
        },
    };
    if config.experiment.reference_check && record.status == RunStatus::Valid {
        on_event(RunEvent::ReferenceCheck {
            episodes: 1 + config.experiment.reference_starts,
        });
        record.reference_check = Some(reference_check(config, &world, &policy, seed)?);
    }
    on_event(RunEvent::Checkpoint(&record));
    Ok(record)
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

/// Mean and standard deviation of the returns after each update over the valid runs, and the
/// other figures of Section 5-2-2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Runs in all.
    pub runs: usize,
    /// Runs that finished with φ_t < φ_l.
    pub valid: usize,
    /// Runs discarded for φ_t ≥ φ_l (Section 5-1).
    pub discarded: usize,
    /// Runs stopped by a failed simulation.
    pub failed: usize,
    /// Deterministic return of the initial policy from the nominal start (thesis Exp. 1:
    /// 0.2285); `null` without runs.
    pub initial_return: Option<f64>,
    /// Its mean velocity (m/s) and specific resistance.
    pub initial_velocity: Option<f64>,
    /// The initial policy's specific resistance (thesis Exp. 1: 3.63).
    pub initial_specific_resistance: Option<f64>,
    /// Mean over valid runs of each update's mean episode return (Figure 5-3).
    pub mean_return: Vec<f64>,
    /// Their standard deviation.
    pub std_return: Vec<f64>,
    /// Same for the deterministic returns after each update.
    pub mean_deterministic_return: Vec<f64>,
    /// (final − first) / first of the mean returns, over valid runs; `null` without any.
    pub mean_improvement: Option<f64>,
    /// The best valid run's relative improvement of its mean return, and its index.
    pub best_improvement: Option<f64>,
    /// The best run's index.
    pub best_run: Option<usize>,
    /// Mean episodes per valid run (the learner's; the deterministic evaluations apart).
    pub episodes_per_run: f64,
    /// Mean over valid runs of the deterministic return after the last update.
    pub final_deterministic_return: Option<f64>,
    /// Its improvement over the initial deterministic return.
    pub deterministic_improvement: Option<f64>,
    /// The landscape's best feasible constant policy's return, if one was given, and the
    /// share of it the valid runs' final deterministic returns reach on average.
    pub landscape_best_return: Option<f64>,
    /// The share of the landscape's best the final deterministic return reaches: final /
    /// best for a positive best, best / final for a negative one (a cost such as the cost of
    /// transport), so that 1 is the optimum and less is worse either way.
    pub fraction_of_optimum: Option<f64>,
    /// The same share, the median over the valid runs (beyond the thesis: the mean hides
    /// the runs that fail).
    #[serde(default)]
    pub median_fraction_of_optimum: Option<f64>,
    /// The worst valid run's share.
    #[serde(default)]
    pub worst_fraction_of_optimum: Option<f64>,
    /// The worst valid run.
    #[serde(default)]
    pub worst_run: Option<usize>,
    /// For each of [`SHARES`] of a positive landscape best: the learner episodes until a
    /// valid run's deterministic return first reached it (median over the valid runs).
    #[serde(default)]
    pub episodes_to_share: Vec<ShareReached>,
    /// Mean over the valid runs of the final policy's steady cost of transport, velocity
    /// (m/s) and steady power (W), and the same of the initial policy.
    #[serde(default)]
    pub final_cost_of_transport: Option<f64>,
    /// The final mean velocity (m/s).
    #[serde(default)]
    pub final_velocity: Option<f64>,
    /// The final steady power (W).
    #[serde(default)]
    pub final_steady_power: Option<f64>,
    /// The initial policy's steady cost of transport.
    #[serde(default)]
    pub initial_cost_of_transport: Option<f64>,
    /// The initial policy's steady power (W).
    #[serde(default)]
    pub initial_steady_power: Option<f64>,
    /// Learner episodes until a run's deterministic return first reached the thesis's final
    /// mean return (`thesis.final_mean_return`), mean over the valid runs that reached it,
    /// and how many did.
    pub episodes_to_thesis_final: Option<f64>,
    /// Valid runs that reached it.
    pub runs_reaching_thesis_final: usize,
    /// Steps the safeguard rejected, over all valid runs.
    pub rejected_steps: usize,
    /// Valid runs re-simulated with the reference integrator.
    pub reference_checked: usize,
    /// Those that hold from the nominal start: the return within 1% of the reference's,
    /// no body contact with the reference.
    pub reference_agreeing: usize,
    /// The largest relative return error from the nominal start.
    pub max_reference_return_error: Option<f64>,
    /// The reference integrator.
    #[serde(default)]
    pub reference_integrator: Option<Integrator>,
    /// Random starts per checked run.
    #[serde(default)]
    pub reference_starts: usize,
    /// Of all checked runs' random starts, those the reference judged (the others: the
    /// experiment's integrator, with the body clear by `experiment.reference_band_m`).
    #[serde(default)]
    pub reference_judged_starts: usize,
    /// Checked runs that hold from the nominal start and from every random start.
    #[serde(default)]
    pub reference_robust: usize,
    /// The least body clearance with the reference over every checked run and start (m).
    #[serde(default)]
    pub min_reference_clearance_m: Option<f64>,
    /// The largest spread of a checked run's reference returns over its starts,
    /// (max − min) / |nominal|.
    #[serde(default)]
    pub max_reference_return_spread: Option<f64>,
}

/// `results.json`: the summary, the thesis's figures and every run's record; the report
/// reads it back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// The experiment's name.
    pub experiment: String,
    /// The summary of the runs.
    pub summary: Summary,
    /// The thesis's figures for this experiment (from the configuration), for comparison.
    pub thesis: BTreeMap<String, f64>,
    /// Every run's record.
    pub runs: Vec<RunRecord>,
}

/// What the summary compares the runs with: the thesis's final mean return and the
/// landscape's best feasible return.
#[derive(Debug, Clone, Copy, Default)]
pub struct Targets {
    /// The thesis's final mean return.
    pub thesis_final_return: Option<f64>,
    /// The landscape's best feasible return.
    pub landscape_best_return: Option<f64>,
}

/// A return within this share of the reference's counts as agreeing.
pub const REFERENCE_RETURN_TOLERANCE: f64 = 0.01;

/// The shares of the landscape's best whose first passing the summary counts.
pub const SHARES: [f64; 3] = [0.9, 0.95, 0.99];

/// The summary of finished runs.
pub fn summarize(records: &[RunRecord], targets: Targets) -> Summary {
    let valid: Vec<&RunRecord> = records
        .iter()
        .filter(|r| matches!(r.status, RunStatus::Valid))
        .collect();
    // a run that the return criterion stopped early keeps its last update's figures
    let updates = valid.iter().map(|r| r.updates.len()).max().unwrap_or(0);
    let column = |u: usize, f: &dyn Fn(&UpdateSummary) -> f64| -> Vec<f64> {
        valid
            .iter()
            .filter_map(|r| r.updates.get(u).or(r.updates.last()))
            .map(f)
            .collect()
    };
    let (mut mean_return, mut std_return, mut mean_det) = (Vec::new(), Vec::new(), Vec::new());
    for u in 0..updates {
        let (m, s) = enac::mean_std(&column(u, &|x| x.mean_return));
        mean_return.push(m);
        std_return.push(s);
        mean_det.push(enac::mean_std(&column(u, &|x| x.deterministic_return)).0);
    }
    let improvement = |first: f64, last: f64| (last - first) / first.abs();
    let mean_improvement = match (mean_return.first(), mean_return.last()) {
        (Some(&a), Some(&b)) => Some(improvement(a, b)),
        _ => None,
    };
    let best = valid
        .iter()
        .filter(|r| !r.updates.is_empty())
        .map(|r| {
            (
                r.run,
                improvement(
                    r.updates[0].mean_return,
                    r.updates[r.updates.len() - 1].mean_return,
                ),
            )
        })
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let initial = records.first().map(|r| &r.initial);
    let initial_return = initial.map(|e| e.average_return);
    let final_det = mean_det.last().copied();
    let reached: Vec<f64> = targets
        .thesis_final_return
        .map(|goal| {
            valid
                .iter()
                .filter_map(|r| {
                    let mut episodes = 0;
                    r.updates.iter().find_map(|u| {
                        episodes += u.episodes;
                        (u.deterministic_return >= goal).then_some(episodes as f64)
                    })
                })
                .collect()
        })
        .unwrap_or_default();
    // a mean over the valid runs' final evaluations, none if any lacks the figure
    let final_mean = |f: &dyn Fn(&Evaluation) -> Option<f64>| -> Option<f64> {
        let v: Option<Vec<f64>> = valid
            .iter()
            .map(|r| r.final_evaluation.as_ref().and_then(f))
            .collect();
        v.filter(|v| !v.is_empty())
            .map(|v| v.iter().sum::<f64>() / v.len() as f64)
    };
    let checks: Vec<&ReferenceCheck> = valid
        .iter()
        .filter_map(|r| r.reference_check.as_ref())
        .collect();
    let share_of = |(b, f): (f64, f64)| if b < 0.0 { b / f } else { f / b };
    // each valid run's (index, share of the optimum), worst first
    let mut per_run: Vec<(usize, f64)> = targets
        .landscape_best_return
        .map(|b| {
            valid
                .iter()
                .filter_map(|r| {
                    Some((r.run, share_of((b, r.updates.last()?.deterministic_return))))
                })
                .collect()
        })
        .unwrap_or_default();
    per_run.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let curves: Vec<Vec<(f64, f64)>> = valid
        .iter()
        .map(|r| {
            let mut episodes = 0;
            r.updates
                .iter()
                .map(|u| {
                    episodes += u.episodes;
                    (episodes as f64, u.deterministic_return)
                })
                .collect()
        })
        .collect();
    Summary {
        runs: records.len(),
        valid: valid.len(),
        discarded: records
            .iter()
            .filter(|r| matches!(r.status, RunStatus::Discarded { .. }))
            .count(),
        failed: records
            .iter()
            .filter(|r| matches!(r.status, RunStatus::Failed { .. }))
            .count(),
        initial_return,
        initial_velocity: initial.map(|e| e.mean_velocity),
        initial_specific_resistance: initial.and_then(|e| e.specific_resistance),
        mean_return,
        std_return,
        mean_deterministic_return: mean_det.clone(),
        mean_improvement,
        best_improvement: best.map(|b| b.1),
        best_run: best.map(|b| b.0),
        episodes_per_run: valid.iter().map(|r| r.episodes() as f64).sum::<f64>()
            / valid.len().max(1) as f64,
        final_deterministic_return: final_det,
        deterministic_improvement: initial_return
            .zip(final_det)
            .map(|(a, b)| improvement(a, b)),
        landscape_best_return: targets.landscape_best_return,
        fraction_of_optimum: targets.landscape_best_return.zip(final_det).map(share_of),
        median_fraction_of_optimum: median(&per_run.iter().map(|r| r.1).collect::<Vec<_>>()),
        worst_fraction_of_optimum: per_run.first().map(|r| r.1),
        worst_run: per_run.first().map(|r| r.0),
        episodes_to_share: targets
            .landscape_best_return
            .filter(|&b| b > 0.0)
            .map(|b| {
                SHARES
                    .iter()
                    .map(|&s| ShareReached::of(s, b, &curves))
                    .collect()
            })
            .unwrap_or_default(),
        final_cost_of_transport: final_mean(&|e| e.cost_of_transport),
        final_velocity: final_mean(&|e| Some(e.mean_velocity)),
        final_steady_power: final_mean(&|e| e.steady_power),
        initial_cost_of_transport: initial.and_then(|e| e.cost_of_transport),
        initial_steady_power: initial.and_then(|e| e.steady_power),
        episodes_to_thesis_final: (!reached.is_empty())
            .then(|| reached.iter().sum::<f64>() / reached.len() as f64),
        runs_reaching_thesis_final: reached.len(),
        rejected_steps: valid
            .iter()
            .flat_map(|r| &r.updates)
            .map(|u| u.rejected_steps)
            .sum(),
        reference_checked: checks.len(),
        reference_agreeing: checks.iter().filter(|c| c.holds()).count(),
        max_reference_return_error: checks
            .iter()
            .map(|c| c.return_rel_error)
            .max_by(f64::total_cmp),
        reference_integrator: checks.first().map(|c| c.integrator),
        reference_starts: checks.iter().map(|c| c.starts.len()).max().unwrap_or(0),
        reference_judged_starts: checks
            .iter()
            .flat_map(|c| &c.starts)
            .filter(|s| s.by_reference)
            .count(),
        reference_robust: checks.iter().filter(|c| c.holds_robustly()).count(),
        min_reference_clearance_m: checks
            .iter()
            .map(|c| c.min_clearance_m())
            .min_by(f64::total_cmp),
        max_reference_return_spread: checks
            .iter()
            .map(|c| c.return_spread())
            .max_by(f64::total_cmp),
    }
}

/// An episode of a deterministic policy from the nominal start, recorded: the trajectory
/// (`trajectory.csv` columns, every 20 ms) and the samples (time, actions, reward, the eight
/// observed states).
pub fn record_episode(
    config: &ExperimentConfig,
    policy: &GaussianPolicy,
) -> anyhow::Result<(String, String)> {
    let world = config.scenario.world()?;
    let mut env =
        HexapodEnv::new(world.model, world.terrain, config.task()?, false)?.recording(0.02);
    let out = enac::run_deterministic(&mut env, policy, 0)?;
    let mut samples = format!("t,phi_l,phi_t,reward,{}\n", STATE_NAMES.join(","));
    for (k, (s, a)) in out.observations.iter().zip(&out.actions).enumerate() {
        let t = k.checked_sub(1).map_or(0.0, |j| out.infos[j].t_s);
        let states: Vec<String> = s.iter().map(|x| format!("{x:.6}")).collect();
        samples.push_str(&format!(
            "{t:.4},{:.6},{:.6},{:.6},{}\n",
            a[0],
            a[1],
            out.rewards[k],
            states.join(",")
        ));
    }
    Ok((env.take_trajectory().expect("recording"), samples))
}

/// The runs shown before and after optimisation (Section 5-2-2): the valid run whose final
/// mean return is closest to the mean over runs, and the best run.
pub fn chosen_runs(records: &[RunRecord], summary: &Summary) -> Vec<usize> {
    let Some(&mean) = summary.mean_return.last() else {
        return Vec::new();
    };
    let closest = records
        .iter()
        .filter(|r| matches!(r.status, RunStatus::Valid) && !r.updates.is_empty())
        .min_by(|a, b| {
            let d = |r: &RunRecord| (r.updates[r.updates.len() - 1].mean_return - mean).abs();
            d(a).total_cmp(&d(b))
        })
        .map(|r| r.run);
    let mut runs: Vec<usize> = closest.into_iter().chain(summary.best_run).collect();
    runs.dedup();
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evaluation(average_return: f64) -> Evaluation {
        Evaluation {
            average_return,
            mean_velocity: 2.0 * average_return,
            mean_power: 100.0,
            steady_power: Some(90.0),
            specific_resistance: Some(3.0),
            cost_of_transport: Some(2.5),
            body_touched: false,
            min_body_clearance_m: 0.05,
            constraint_violations: 0,
            actions: Vec::new(),
        }
    }

    /// A run whose updates have these mean returns (the deterministic ones 0.01 higher),
    /// 10 episodes each.
    fn run(r: usize, status: RunStatus, returns: &[f64]) -> RunRecord {
        RunRecord {
            run: r,
            seed: r as u64,
            status,
            initial: evaluation(0.2),
            final_evaluation: None,
            updates: returns
                .iter()
                .enumerate()
                .map(|(u, &m)| UpdateSummary {
                    update: u,
                    episode_returns: vec![m; 10],
                    mean_return: m,
                    deterministic_return: m + 0.01,
                    deterministic_velocity: 0.0,
                    episodes: 10,
                    angle_deg: None,
                    converged: true,
                    weights: vec![0.4, -0.4],
                    sigma: vec![0.1, 0.1],
                    rejected_steps: u,
                })
                .collect(),
            learner: Vec::new(),
            policy: PolicyParams {
                weights: vec![0.4, -0.4],
                sigma: vec![0.1, 0.1],
            },
            reference_check: None,
            stopped_by_return_criterion: false,
        }
    }

    #[test]
    fn the_summary_counts_only_valid_runs() {
        let records = [
            run(0, RunStatus::Valid, &[0.2, 0.3]),
            run(1, RunStatus::Valid, &[0.2, 0.5]),
            run(
                2,
                RunStatus::Failed {
                    error: "blew up".into(),
                },
                &[0.9],
            ),
        ];
        let s = summarize(
            &records,
            Targets {
                thesis_final_return: Some(0.3),
                landscape_best_return: Some(0.82),
            },
        );
        assert_eq!((s.runs, s.valid, s.failed, s.discarded), (3, 2, 1, 0));
        assert_eq!(s.mean_return, vec![0.2, 0.4]);
        assert!((s.std_return[1] - 0.02f64.sqrt()).abs() < 1e-15);
        assert!((s.mean_improvement.unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(s.best_run, Some(1));
        assert!((s.best_improvement.unwrap() - 1.5).abs() < 1e-12);
        assert_eq!(s.episodes_per_run, 20.0);
        assert!((s.final_deterministic_return.unwrap() - 0.41).abs() < 1e-12);
        assert!((s.fraction_of_optimum.unwrap() - 0.5).abs() < 1e-12);
        // the worst run ends at 0.31 of 0.82, the median of two at 0.41
        assert_eq!(s.worst_run, Some(0));
        assert!((s.worst_fraction_of_optimum.unwrap() - 0.31 / 0.82).abs() < 1e-12);
        assert!((s.median_fraction_of_optimum.unwrap() - 0.41 / 0.82).abs() < 1e-12);
        // neither reaches 90% of 0.82: the median is "never", no run counted
        let shares: Vec<(f64, Option<f64>, usize)> = s
            .episodes_to_share
            .iter()
            .map(|r| (r.share, r.median, r.runs))
            .collect();
        assert_eq!(shares, [(0.9, None, 0), (0.95, None, 0), (0.99, None, 0)]);
        // run 0 reaches 0.3 (deterministic 0.31) after 20 episodes, run 1 too
        assert_eq!(s.episodes_to_thesis_final, Some(20.0));
        assert_eq!(s.runs_reaching_thesis_final, 2);
        assert_eq!(
            s.rejected_steps, 2,
            "one in the second update of each valid run"
        );
        assert_eq!(s.initial_return, Some(0.2));
    }

    #[test]
    fn a_run_stopped_early_keeps_its_last_returns_in_the_means() {
        let mut short = run(1, RunStatus::Valid, &[0.3]);
        short.stopped_by_return_criterion = true;
        let records = [run(0, RunStatus::Valid, &[0.2, 0.4, 0.6]), short];
        let s = summarize(&records, Targets::default());
        assert_eq!(s.mean_return.len(), 3);
        assert!((s.mean_return[0] - 0.25).abs() < 1e-12);
        assert!((s.mean_return[2] - 0.45).abs() < 1e-12);
        assert_eq!(s.episodes_per_run, 20.0);
    }

    #[test]
    fn a_summary_without_valid_runs_has_no_figures_instead_of_nan() {
        let failed = RunStatus::Failed {
            error: "blew up".into(),
        };
        let s = summarize(&[run(0, failed, &[0.2])], Targets::default());
        assert_eq!((s.runs, s.valid), (1, 0));
        assert!(s.mean_return.is_empty());
        assert_eq!(s.mean_improvement, None);
        assert_eq!(s.best_improvement, None);
        assert_eq!(s.final_deterministic_return, None);
        assert_eq!(s.deterministic_improvement, None);
        assert_eq!(s.episodes_per_run, 0.0);
        let none = summarize(&[], Targets::default());
        assert_eq!((none.initial_return, none.initial_velocity), (None, None));
    }
}
