//! An experiment's configuration: `[experiment]` (runs, updates, budgets, seed, checks),
//! the scenario, `[reward]`, `[policy]`, `[learner]`, `[[learners]]` and `[thesis]`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use enac::LearnerConfig;
use enac::{AnyLearner, FeatureConfig, FeatureMap, GaussianPolicy, ReturnCriterion, episode_seed};
use hexsim::Integrator;
use serde::{Deserialize, Serialize};

use crate::config::{ConfigSource, ConstantPolicy, Scenario};
use crate::reward::RewardConfig;
use crate::task::{PERIODIC, STATE_NAMES, TaskSettings};
use crate::thesis::ThesisFigures;

/// The default reference integrator of `ReferenceCheck`: RK4 at 10 µs.
pub const REFERENCE_INTEGRATOR: Integrator = Integrator::Rk4 { dt_s: 1e-5 };

/// The default number of random starts of `ReferenceCheck`.
pub const DEFAULT_REFERENCE_STARTS: usize = 10;

/// The default `experiment.reference_band_m` (m).
pub const DEFAULT_REFERENCE_BAND_M: f64 = 0.008;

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
    /// The best feasible return known for a task no landscape covers (the 4-D timing task:
    /// docs/learning.md), counted as the optimum instead of a landscape's; range (0, 1e6],
    /// not beside `landscape`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_return: Option<f64>,
    /// A warm start of Bayesian optimisation from a related task's landscape (the nominal
    /// robot's, for a changed one; beyond the thesis): docs/learning.md, "Warm start".
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warm_start: Option<WarmStart>,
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
            best_return: None,
            warm_start: None,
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
    /// The gait's timing learned too (beyond the thesis, whose Section 4-1 fixes it): the
    /// policy's third and fourth actions are τ_f and τ_Δ, starting at `[gait]`'s; none: the
    /// thesis's two actions.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing: Option<TimingPolicy>,
}

/// `[experiment.warm_start]`: Bayesian optimisation starts from the evaluations of a related
/// task's landscape, whose processes are the prior mean of the run's
/// ([`enac::BayesConfig::prior`]); the points of a grid coarsened to at most
/// [`PRIOR_POINTS`] and the landscape's best.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WarmStart {
    /// The related task's landscape (`gaitlab landscape`'s landscape.json, relative to the
    /// configuration's folder), of the same two angles and body margin.
    pub landscape: PathBuf,
    /// Also run the same experiment cold (without the prior) into the folder's `cold/`, and
    /// print both.
    #[serde(default = "yes")]
    pub against_cold: bool,
}

fn yes() -> bool {
    true
}

/// The most grid points a warm start's prior takes from its landscape (a process over more
/// would cost the learner more than the episodes it saves).
pub const PRIOR_POINTS: usize = 150;

/// The policy's timing actions (`[policy.timing]`): each episode's first action sets the
/// flight time τ_f and the double stance time τ_Δ of the whole episode (the gait is
/// scheduled from it), so that a constant policy has one timing; the later actions' timing
/// is not used. A timing the gait cannot have (τ_f ≤ 0, no ground time) counts as a
/// forbidden action, as φ_t ≥ φ_l does, and the episode keeps `[gait]`'s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimingPolicy {
    /// Standard deviations σ_τf, σ_τΔ of the timing actions; range (0, 1] s.
    pub sigma: [f64; 2],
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
        if let Some(t) = &self.timing {
            anyhow::ensure!(
                t.sigma.iter().all(|&s| s > 0.0 && s <= 1.0),
                "policy.timing.sigma = {:?}: expected two standard deviations in (0, 1] s",
                t.sigma
            );
        }
        let least = self
            .sigma
            .iter()
            .chain(self.timing.iter().flat_map(|t| &t.sigma))
            .fold(f64::INFINITY, |a, &b| a.min(b));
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
            timing: None,
        }
    }
}

impl PolicyConfig {
    /// The number of actions: the two angles, and the timing's two where it is learned.
    pub fn actions(&self) -> usize {
        if self.timing.is_some() { 4 } else { 2 }
    }

    /// The features of each action.
    pub fn features_per_action(&self) -> usize {
        FeatureMap::new(self.features, &STATE_NAMES, &PERIODIC).dim()
    }
}

/// The seed of run `r` of an experiment of seed `experiment_seed`: every draw of the run
/// derives from it.
pub fn run_seed(experiment_seed: u64, r: usize) -> u64 {
    episode_seed(experiment_seed, r as u64, u64::MAX)
}

/// The start seeds of the first `updates` episodes Bayesian optimisation runs in run `r` of
/// an experiment of seed `experiment_seed` (one episode an update, from the start of seed
/// index 0: crates/enac/src/bayes.rs), so that another optimiser can be given the same starts
/// (crates/gaitlab-py/bench/bench_peers.py).
pub fn bayes_episode_seeds(experiment_seed: u64, r: usize, updates: usize) -> Vec<u64> {
    let run = run_seed(experiment_seed, r);
    (0..updates as u64)
        .map(|u| episode_seed(run, u, 0))
        .collect()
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
    pub thesis: ThesisFigures,
}

impl ExperimentConfig {
    /// Reads a TOML file; relative paths in it are relative to its folder.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        Self::from_source(&ConfigSource::file(path)?)
    }

    /// The configuration of `source`, its relative paths resolved.
    pub fn from_source(source: &ConfigSource) -> anyhow::Result<Self> {
        let mut c: Self = source.parse(&[("policy", &["timing"])])?;
        let base = source.base();
        c.scenario.resolve(base)?;
        for l in c
            .experiment
            .landscape
            .iter_mut()
            .chain(c.experiment.warm_start.iter_mut().map(|w| &mut w.landscape))
        {
            if l.is_relative() {
                *l = base.join(&*l);
            }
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
        self.check_experiment()?;
        self.reward.validate()?;
        self.policy.validate()?;
        self.check_combinations()?;
        self.check_learners()
    }

    /// Checks `[experiment]`'s ranges.
    fn check_experiment(&self) -> anyhow::Result<()> {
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
        if let Some(b) = self.experiment.best_return {
            anyhow::ensure!(
                b > 0.0 && b <= 1e6 && self.experiment.landscape.is_none(),
                "experiment.best_return = {b:?}: expected a return in (0, 1e6], and no landscape beside it (the landscape's best is the optimum then)"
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
        Ok(())
    }

    /// Checks what the sections allow only together, and the experiment's size.
    fn check_combinations(&self) -> anyhow::Result<()> {
        anyhow::ensure!(
            self.experiment.warm_start.is_none()
                || (matches!(self.learner, LearnerConfig::Bayes(_))
                    && self.policy.timing.is_none()
                    && self.policy.features_per_action() == 1),
            "experiment.warm_start: expected [learner] kind = \"bayes\" over the two constant angles (a landscape's), no [policy.timing]"
        );
        anyhow::ensure!(
            self.scenario.gait.terrain_switch.is_none(),
            "gait.terrain_switch: the ground's switching is for gaitlab simulate; expected none in an experiment"
        );
        anyhow::ensure!(
            self.policy.timing.is_none() || self.scenario.gait.switches.is_empty(),
            "policy.timing: the learned timing is the first gait's; expected no [[gait.switches]] beside it"
        );
        let (episodes, simulated_s) = self.work();
        anyhow::ensure!(
            simulated_s <= MAX_SIMULATED_S,
            "the experiment asks for up to {episodes:.3e} episodes, {:.3e} s of simulated time (experiment.runs x experiment.updates x learner.max_episodes x episode.duration_s): more than {MAX_SIMULATED_S:e} s, weeks on this machine; make it smaller",
            simulated_s
        );
        Ok(())
    }

    /// Checks `[learner]` and `[[learners]]`: each kind once, each fitting the policy.
    fn check_learners(&self) -> anyhow::Result<()> {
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
        let actions = self.policy.actions();
        let weights = actions * self.policy.features_per_action();
        if let LearnerConfig::Bayes(b) = learner {
            anyhow::ensure!(
                b.bounds.len() == weights,
                "{field}.bounds = {:?}: expected {weights} [low, high] pairs, one per mean weight of the policy (policy.features: {} per action, {actions} actions)",
                b.bounds,
                weights / actions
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
        let weights = self.policy.actions() * self.policy.features_per_action();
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
            reward: Arc::new(self.reward),
            integrator: self.scenario.integrator,
            episode: e.clone(),
            body_margin_m: self.experiment.body_margin_m,
            learn_timing: self.policy.timing.is_some(),
        })
    }

    /// The initial policy (Section 5-1).
    pub fn initial_policy(&self) -> anyhow::Result<GaussianPolicy> {
        let p = &self.policy;
        let features = FeatureMap::new(p.features, &STATE_NAMES, &PERIODIC);
        let (mut means, mut sigma) = (vec![p.initial.phi_l, p.initial.phi_t], p.sigma.to_vec());
        if let Some(t) = &p.timing {
            let g = &self.scenario.gait;
            means.extend([g.flight_time_s, g.double_stance_s]);
            sigma.extend(t.sigma);
        }
        GaussianPolicy::new(features, &means, &sigma, p.learn_sigma, p.sigma_floor)
            .map_err(|e| anyhow::anyhow!("policy: {e}"))
    }

    /// The seed of run `r`.
    pub fn run_seed(&self, r: usize) -> u64 {
        run_seed(self.experiment.seed, r)
    }
}
