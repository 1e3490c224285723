//! Configuration: the [`Scenario`] (robot, gait, terrain, episode, integrator) that
//! `simulate` and the experiments share, and `simulate`'s [`SimulateConfig`]; TOML through
//! serde, every default the thesis's value, every numeric field with a documented range,
//! unknown keys errors.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, bail};
use gait::{EventAngles, Gait, GaitModel, ReferenceKind, Timing};

use crate::controller::{Controller, GaitPlan, ImpactWindow};
use hexsim::{Integrator, Model, ModelParams, Profile, Terrain};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// The gait: leg sets and timing (Table 5-1), the gait changes within an episode, and whether
/// the scheduler hears of the legs' actual touchdowns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaitConfig {
    /// A named gait (tripod, tetrapod, ripple, wave, pronk) or leg sets, "{1,4,5}<{2,3,6}".
    pub gait: String,
    /// Flight time τ_f (s), Table 5-1.
    pub flight_time_s: f64,
    /// Double stance time τ_Δ (s), Table 5-1.
    pub double_stance_s: f64,
    /// Gait changes in time order (Section 2-2's switching): each applies from the first
    /// cycle whose first lift-off is at or after its `at_s`. None by default, as the thesis.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub switches: Vec<GaitSwitch>,
    /// Feed the legs' actual touchdowns and lift-offs back to the scheduler (Figure 2-5): a
    /// leg still in the air after its scheduled touchdown holds that touchdown, and every
    /// event that depends on it, until it lands, while its reference keeps moving towards the
    /// ground; a tip still on the ground after its scheduled lift-off holds that lift-off.
    /// Off by default: the thesis's open-loop schedule.
    pub feedback: bool,
    /// With feedback, the longest an event is waited for (s); range (0, 10]. A leg that has
    /// not landed by then counts as landed, a lift-off is no longer held.
    pub feedback_max_delay_s: f64,
}

impl Default for GaitConfig {
    fn default() -> Self {
        Self {
            gait: "tripod".into(),
            flight_time_s: 0.6,
            double_stance_s: 0.2,
            switches: Vec::new(),
            feedback: false,
            feedback_max_delay_s: 0.5,
        }
    }
}

/// A change of gait within an episode (`[[gait.switches]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitSwitch {
    /// From the first cycle starting at or after this time (s); range (0, 3600], increasing
    /// from one switch to the next.
    pub at_s: f64,
    /// The new gait, as `gait.gait`.
    pub gait: String,
    /// Its flight time τ_f (s).
    pub flight_time_s: f64,
    /// Its double stance time τ_Δ (s).
    pub double_stance_s: f64,
}

/// A gait's max-plus model from its name and timing; `field` names the setting in errors.
fn gait_model(
    field: &str,
    gait: &str,
    flight_time_s: f64,
    double_stance_s: f64,
) -> anyhow::Result<GaitModel> {
    let parsed = Gait::from_name_or_notation(gait, hexsim::N_LEGS)
        .with_context(|| format!("{field}.gait = {gait:?}"))?;
    GaitModel::new(
        parsed,
        Timing {
            flight_time_s,
            double_stance_s,
        },
    )
    .with_context(|| format!("gait timing ({field}.flight_time_s, {field}.double_stance_s)"))
}

impl GaitConfig {
    /// The max-plus model of the gait the episode starts with.
    pub fn model(&self) -> anyhow::Result<GaitModel> {
        gait_model("gait", &self.gait, self.flight_time_s, self.double_stance_s)
    }

    /// The whole plan: the first gait, the switches, the feedback.
    pub fn plan(&self) -> anyhow::Result<GaitPlan> {
        let mut switches = Vec::with_capacity(self.switches.len());
        let mut previous = 0.0;
        for (k, w) in self.switches.iter().enumerate() {
            let field = format!("gait.switches[{k}]");
            if !(w.at_s > previous && w.at_s <= 3600.0) {
                bail!(
                    "{field}.at_s = {}: expected a time in ({previous}, 3600] s, after the switch before",
                    w.at_s
                );
            }
            previous = w.at_s;
            let model = gait_model(&field, &w.gait, w.flight_time_s, w.double_stance_s)?;
            switches.push((w.at_s, model));
        }
        if !(self.feedback_max_delay_s > 0.0 && self.feedback_max_delay_s <= 10.0) {
            bail!(
                "gait.feedback_max_delay_s = {}: expected a time in (0, 10] s",
                self.feedback_max_delay_s
            );
        }
        Ok(GaitPlan {
            initial: self.model()?,
            switches,
            feedback: self.feedback,
            max_delay_s: self.feedback_max_delay_s,
        })
    }
}

/// A constant policy: the lift-off and touchdown angles; the default is Section 5-1's
/// initial policy. (Its section's unknown keys are found by [`ConfigSource::parse`].)
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ConstantPolicy {
    /// Lift-off angle φ_l (rad).
    pub phi_l: f64,
    /// Touchdown angle φ_t (rad); φ_t < φ_l.
    pub phi_t: f64,
}

impl Default for ConstantPolicy {
    fn default() -> Self {
        Self {
            phi_l: 0.4,
            phi_t: -0.4,
        }
    }
}

impl ConstantPolicy {
    /// The event angles, checked (`φ_t < φ_l`).
    pub fn angles(&self) -> anyhow::Result<EventAngles> {
        EventAngles::new(self.phi_l, self.phi_t).context("policy.phi_l / policy.phi_t")
    }
}

/// The continuous-time scheduler (`[reference]`): how the event angles become each leg's
/// reference angle (Eq. 2-72, and the thesis's Chapter 6).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReferenceConfig {
    /// `linear` (the thesis's, default), `latched` (an action changes only the angle of each
    /// leg's next event) or `monotone` (never backwards, no step at an action change); see
    /// docs/learning.md.
    pub kind: ReferenceKind,
}

/// The ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TerrainConfig {
    /// Level ground at `height_m` (m).
    Flat {
        #[serde(default)]
        /// Ground height (m).
        height_m: f64,
    },
    /// A piecewise-linear profile from a CSV file of `x,z` (m); a relative path is relative
    /// to the configuration file.
    Profile {
        /// The CSV file of `x,z` points (m); relative to the configuration file.
        file: PathBuf,
    },
    /// A staircase from `start_x_m`: `count` steps of `rise_m` every `run_m` (m).
    Steps {
        /// Where it starts (m).
        start_x_m: f64,
        /// Length of a step (m).
        run_m: f64,
        /// Height of a step (m).
        rise_m: f64,
        /// Number of steps.
        count: usize,
    },
    /// Seeded random rough ground from `start_x_m` over `length_m`, a height in
    /// ±`amplitude_m` every `spacing_m` (m).
    Rough {
        /// Seed of the heights.
        seed: u64,
        /// Where it starts (m).
        start_x_m: f64,
        /// Length of the rough stretch (m).
        length_m: f64,
        /// Distance between the random heights (m).
        spacing_m: f64,
        /// Largest height, up or down (m).
        amplitude_m: f64,
    },
}

impl Default for TerrainConfig {
    fn default() -> Self {
        Self::Flat { height_m: 0.0 }
    }
}

impl TerrainConfig {
    /// The terrain; profile files are read here.
    pub fn build(&self) -> anyhow::Result<Terrain> {
        Ok(match self {
            Self::Flat { height_m } => Terrain::Flat {
                height_m: *height_m,
            },
            Self::Profile { file } => {
                let text = std::fs::read_to_string(file)
                    .with_context(|| format!("terrain.file: reading {}", file.display()))?;
                Terrain::Profile(
                    Profile::from_csv(&text)
                        .with_context(|| format!("terrain.file {}", file.display()))?,
                )
            }
            Self::Steps {
                start_x_m,
                run_m,
                rise_m,
                count,
            } => Terrain::Profile(
                Profile::steps(*start_x_m, *run_m, *rise_m, *count).context("terrain (steps)")?,
            ),
            Self::Rough {
                seed,
                start_x_m,
                length_m,
                spacing_m,
                amplitude_m,
            } => Terrain::Profile(
                Profile::rough(*seed, *start_x_m, *length_m, *spacing_m, *amplitude_m)
                    .context("terrain (rough)")?,
            ),
        })
    }

    /// Makes a relative profile path relative to `base` (the configuration's folder).
    pub fn resolve_paths(&mut self, base: &Path) {
        if let Self::Profile { file } = self
            && file.is_relative()
        {
            *file = base.join(&*file);
        }
    }
}

/// One episode's settings (Tables 5-3, 5-4), for `simulate` and the experiments alike.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EpisodeConfig {
    /// Simulated time (s): 16 s = 10 cycles, Table 5-4. Range (0, 3600].
    pub duration_s: f64,
    /// Start height z (m), Table 5-3. Range [0, 1].
    pub start_height_m: f64,
    /// Standard deviation of the start velocities (ẋ, ż, β̇, leg speeds) where the start is
    /// drawn, σ_start of Table 5-2. Range [0, 1].
    pub start_sigma: f64,
    /// Seed of `simulate`'s start-state draw; none: the deterministic start of Table 5-3. An
    /// experiment draws its episodes' starts from `experiment.seed` instead.
    pub seed: Option<u64>,
    /// Interval between trajectory rows written with `--out` (s). Range [1e-4, 1].
    pub record_interval_s: f64,
    /// The learner's sampling rate (Hz): 1.25 (Table 5-4), 3.75 (Table 5-6). Range
    /// [0.1, 100]; `simulate` holds its constant policy throughout.
    pub sample_rate_hz: f64,
    /// Random shift of each sample time within ± this share of the sample period, drawn per
    /// episode from its seed; range [0, 0.5); 0: the thesis's fixed rate.
    pub sample_jitter: f64,
    /// The start state: `rest` (Table 5-3: every leg at φ = 0, the body at
    /// `start_height_m`) or `on_reference` (every leg on its reference at t = 0).
    pub start: StartState,
    /// The learner's warm-up (s): a sample interval that ends within it earns no reward
    /// (only the body-contact penalty), so that the start transient is not what a power
    /// reward optimises (docs/learning.md, "Power-aware learning"). Range [0, duration);
    /// 0: the thesis.
    pub warm_up_s: f64,
}

/// How an episode starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartState {
    /// Table 5-3: all legs at φ = 0 on the ground, the body at `start_height_m`, at rest.
    /// The first tripod then lifts off against the second, which the schedule moves forward
    /// at once: the two stall each other at the voltage limit until the first has slipped a
    /// whole turn (docs/simulator.md, "The start transient"). The thesis's start.
    #[default]
    Rest,
    /// Every leg at its reference angle and rate at t = 0, the body at the height where the
    /// legs on the ground just touch it, moving forward as they roll (no slip); no start
    /// transient.
    OnReference,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        Self {
            duration_s: 16.0,
            start_height_m: 0.15,
            start_sigma: 0.04,
            seed: None,
            record_interval_s: 0.005,
            sample_rate_hz: 1.25,
            sample_jitter: 0.0,
            start: StartState::Rest,
            warm_up_s: 0.0,
        }
    }
}

/// `value` of `field` within `range` (inclusive), else an error naming both.
fn check_range(
    field: &str,
    value: f64,
    range: std::ops::RangeInclusive<f64>,
    unit: &str,
) -> anyhow::Result<()> {
    if !range.contains(&value) {
        bail!(
            "{field} = {value}: expected {unit} in [{}, {}]",
            range.start(),
            range.end()
        );
    }
    Ok(())
}

impl EpisodeConfig {
    /// Checks every field's range.
    pub fn validate(&self) -> anyhow::Result<()> {
        if !(self.duration_s > 0.0 && self.duration_s <= 3600.0) {
            bail!(
                "episode.duration_s = {}: expected a time in (0, 3600] seconds",
                self.duration_s
            );
        }
        check_range(
            "episode.start_height_m",
            self.start_height_m,
            0.0..=1.0,
            "a height (m)",
        )?;
        check_range(
            "episode.start_sigma",
            self.start_sigma,
            0.0..=1.0,
            "a standard deviation (m/s, rad/s)",
        )?;
        check_range(
            "episode.record_interval_s",
            self.record_interval_s,
            1e-4..=1.0,
            "a time (s)",
        )?;
        check_range(
            "episode.sample_rate_hz",
            self.sample_rate_hz,
            0.1..=100.0,
            "a rate (Hz)",
        )?;
        if !(0.0..0.5).contains(&self.sample_jitter) {
            bail!(
                "episode.sample_jitter = {}: expected a share of the sample period in [0, 0.5)",
                self.sample_jitter
            );
        }
        if !(self.warm_up_s >= 0.0 && self.warm_up_s < self.duration_s) {
            bail!(
                "episode.warm_up_s = {:?}: expected a time in [0, duration_s = {:?}) s",
                self.warm_up_s,
                self.duration_s
            );
        }
        Ok(())
    }
}

/// Impact-aware tracking (`[impact]`, the thesis's Chapter 6): the drive of a leg whose tip
/// has just touched the ground (after at least `controller::MIN_FLIGHT_S` in the air) gets a
/// torque limit, which then rises back to the drive's stall torque. Off by default, as the
/// thesis; the defaults of its settings are the ones docs/simulator.md ("Power spikes and
/// impact-aware tracking") measured best on the walk and the fast gaits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImpactConfig {
    /// Whether it is on.
    pub enabled: bool,
    /// How long after touchdown the limit holds (s); range [0, 1].
    pub hold_s: f64,
    /// The torque limit while it holds (N m); 0 lets the leg coast; range [0, 100].
    pub torque_limit_nm: f64,
    /// How long the limit then takes to rise linearly to the stall torque at the voltage
    /// limit (s); range [0, 1].
    pub ramp_s: f64,
}

impl Default for ImpactConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            hold_s: 0.06,
            torque_limit_nm: 2.0,
            ramp_s: 0.05,
        }
    }
}

impl ImpactConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> anyhow::Result<()> {
        check_range("impact.hold_s", self.hold_s, 0.0..=1.0, "a time (s)")?;
        check_range(
            "impact.torque_limit_nm",
            self.torque_limit_nm,
            0.0..=100.0,
            "a torque (N m)",
        )?;
        check_range("impact.ramp_s", self.ramp_s, 0.0..=1.0, "a time (s)")
    }

    /// The controller's window on `model`'s drives, when on.
    pub fn window(&self, model: &Model) -> Option<ImpactWindow> {
        self.enabled.then(|| ImpactWindow {
            hold_s: self.hold_s,
            limit_nm: self.torque_limit_nm,
            ramp_s: self.ramp_s,
            full_nm: model.drive_torque(model.params().motor.voltage_limit_v, 0.0),
        })
    }
}

/// What an episode happens in: the robot, the gait, the ground, the episode's settings and
/// the integrator — the part `simulate` and the experiments share, each section validated
/// once, here.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Scenario {
    /// The robot (Tables 4-2..4-6).
    pub robot: ModelParams,
    /// The gait (Table 5-1).
    pub gait: GaitConfig,
    /// The reference generator.
    pub reference: ReferenceConfig,
    /// Impact-aware tracking.
    pub impact: ImpactConfig,
    /// The ground.
    pub terrain: TerrainConfig,
    /// The episode.
    pub episode: EpisodeConfig,
    /// The integrator.
    pub integrator: Integrator,
}

impl Scenario {
    /// Checks every section.
    pub fn validate(&self) -> anyhow::Result<()> {
        self.model()?;
        self.gait.plan()?;
        self.impact.validate()?;
        self.terrain.build()?;
        self.episode.validate()?;
        self.integrator.validate().context("integrator")?;
        Ok(())
    }

    /// The robot model.
    pub fn model(&self) -> anyhow::Result<Model> {
        Model::new(self.robot).context("robot")
    }

    /// Impact-aware tracking on the robot's drives, when on.
    pub fn impact(&self) -> anyhow::Result<Option<ImpactWindow>> {
        Ok(self.impact.window(&self.model()?))
    }

    /// The robot and the ground, built once and shared by the simulators of every episode.
    pub fn world(&self) -> anyhow::Result<World> {
        Ok(World {
            model: Arc::new(self.model()?),
            terrain: Arc::new(self.terrain.build()?),
        })
    }

    /// Makes its relative paths relative to `base` (the configuration's folder).
    pub fn resolve_paths(&mut self, base: &Path) {
        self.terrain.resolve_paths(base);
    }
}

/// The immutable parts of a scenario that the simulators share: the robot and the ground.
#[derive(Debug, Clone)]
pub struct World {
    /// The robot.
    pub model: Arc<Model>,
    /// The ground.
    pub terrain: Arc<Terrain>,
}

/// Where a configuration comes from: the table of a TOML file or text (empty: the defaults),
/// with overrides merged on top (the Python package's keyword arguments), the name its errors
/// give it, and the folder its relative paths are taken from.
#[derive(Debug, Clone)]
pub struct ConfigSource {
    table: toml::Table,
    origin: String,
    base: PathBuf,
}

impl ConfigSource {
    /// A TOML file; its relative paths are relative to its folder.
    pub fn file(path: &Path) -> anyhow::Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        Self::text(
            &text,
            &path.display().to_string(),
            path.parent().unwrap_or(Path::new(".")),
        )
    }

    /// TOML text named `origin` in errors, its relative paths relative to `base`.
    pub fn text(text: &str, origin: &str, base: &Path) -> anyhow::Result<Self> {
        Ok(Self {
            table: toml::from_str(text).with_context(|| format!("in {origin}"))?,
            origin: origin.to_string(),
            base: base.to_path_buf(),
        })
    }

    /// `overrides` merged in, table into table: a key given there replaces the source's.
    pub fn with_overrides(mut self, overrides: toml::Table) -> Self {
        fn merge(base: &mut toml::Table, overrides: toml::Table) {
            for (key, value) in overrides {
                match (base.get_mut(&key), value) {
                    (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
                    (_, value) => {
                        base.insert(key, value);
                    }
                }
            }
        }
        if !overrides.is_empty() {
            merge(&mut self.table, overrides);
            self.origin.push_str(" with the overrides");
        }
        self
    }

    /// The folder relative paths are taken from.
    pub fn base(&self) -> &Path {
        &self.base
    }

    /// The configuration as `T`, naming the source in every error. A key that `T` does not
    /// know is an error: at the top level and in each of `flattened`, the sections whose
    /// fields are gathered from more than one type (serde's `deny_unknown_fields` does not
    /// work across `flatten`), it is checked against the keys of `T::default()`; every other
    /// section checks its own.
    pub fn parse<T: DeserializeOwned + Serialize + Default>(
        &self,
        flattened: &[&str],
    ) -> anyhow::Result<T> {
        let origin = &self.origin;
        let known = toml::Table::try_from(T::default()).context("the default configuration")?;
        let check = |given: &toml::Table, known: &toml::Table, section: &str| {
            if let Some(key) = given.keys().find(|k| !known.contains_key(*k)) {
                let mut keys: Vec<&String> = known.keys().collect();
                keys.sort();
                bail!(
                    "in {origin}: unknown key {section}{key}; expected one of {}",
                    keys.iter()
                        .map(|k| k.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            Ok(())
        };
        check(&self.table, &known, "")?;
        for section in flattened {
            if let (Some(toml::Value::Table(given)), Some(toml::Value::Table(known))) =
                (self.table.get(*section), known.get(*section))
            {
                check(given, known, &format!("{section}."))?;
            }
        }
        serde_path_to_error::deserialize(self.table.clone()).map_err(|e| {
            let message = e.inner().to_string();
            // (toml's own "in `section`" line: the path below says more)
            let message = message
                .split("\nin `")
                .next()
                .unwrap_or_default()
                .trim_end();
            match error_path(&self.table, &e.path().to_string(), message) {
                Some(path) => anyhow::anyhow!("in {origin}: {path}: {message}"),
                None => anyhow::anyhow!("in {origin}: {message}"),
            }
        })
    }
}

/// The dotted path of the value a deserialisation error `message` is about: where serde
/// tracked it (`serde_path_to_error`), else, where a flattened section or a tagged table lost
/// the track, the one key the message names (an unknown field) or the one array of the
/// length it names; `None` where neither finds exactly one.
fn error_path(table: &toml::Table, tracked: &str, message: &str) -> Option<String> {
    let between = |start: &str, end: &str| {
        let (_, rest) = message.split_once(start)?;
        rest.split_once(end).map(|(inside, _)| inside.to_string())
    };
    let found = if let Some(field) = between("unknown field `", "`") {
        unique_path(table, &|k, _| k == field)
    } else if let Some(n) = between("invalid length ", ",").and_then(|n| n.parse::<usize>().ok()) {
        unique_path(table, &|_, v| v.as_array().is_some_and(|a| a.len() == n))
    } else {
        None
    };
    let tracked = (!matches!(tracked, "" | ".")).then(|| tracked.to_string());
    match (found, tracked) {
        // the search's path is the longer where the tracked one stops at a tagged table
        (Some(f), Some(t)) if f.starts_with(&t) => Some(f),
        (_, Some(t)) => Some(t),
        (f, None) => f,
    }
}

/// The dotted path (arrays of tables indexed, `learners[1].step`) of the one entry of
/// `table` or its tables for which `pick(key, value)` holds; `None` unless exactly one.
fn unique_path(table: &toml::Table, pick: &dyn Fn(&str, &toml::Value) -> bool) -> Option<String> {
    fn search(
        value: &toml::Value,
        path: &str,
        pick: &dyn Fn(&str, &toml::Value) -> bool,
        found: &mut Vec<String>,
    ) {
        match value {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let p = match path {
                        "" => k.clone(),
                        _ => format!("{path}.{k}"),
                    };
                    if pick(k, v) {
                        found.push(p.clone());
                    }
                    search(v, &p, pick, found);
                }
            }
            toml::Value::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    search(v, &format!("{path}[{i}]"), pick, found);
                }
            }
            _ => {}
        }
    }
    let mut found = Vec::new();
    search(&toml::Value::Table(table.clone()), "", pick, &mut found);
    (found.len() == 1).then(|| found.remove(0))
}

/// New event angles from a time on (`[[policy_changes]]` of `gaitlab simulate`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyChange {
    /// When (s); range (0, episode.duration_s), increasing from one change to the next.
    pub at_s: f64,
    /// Lift-off angle φ_l (rad).
    pub phi_l: f64,
    /// Touchdown angle φ_t (rad); φ_t < φ_l.
    pub phi_t: f64,
}

/// Everything `gaitlab simulate` needs: the scenario and a policy: constant angles, or
/// angles that change at given times.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct SimulateConfig {
    #[serde(flatten)]
    /// Robot, gait, terrain, episode and integrator.
    pub scenario: Scenario,
    /// The lift-off / touchdown angles at the start.
    pub policy: ConstantPolicy,
    /// Later angles, in time order (none: the angles hold throughout); what a change does
    /// to the legs' references is `[reference] kind`'s business.
    pub policy_changes: Vec<PolicyChange>,
}

impl SimulateConfig {
    /// Reads a TOML file; relative paths in it are taken relative to its folder.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        Self::from_source(&ConfigSource::file(path)?)
    }

    /// The configuration of `source`, its relative paths resolved.
    pub fn from_source(source: &ConfigSource) -> anyhow::Result<Self> {
        let mut config: Self = source.parse(&["policy"])?;
        config.scenario.resolve_paths(source.base());
        Ok(config)
    }

    /// Checks every section.
    pub fn validate(&self) -> anyhow::Result<()> {
        self.scenario.validate()?;
        self.policy.angles()?;
        self.changes()?;
        Ok(())
    }

    /// The policy changes as times and checked angles.
    pub fn changes(&self) -> anyhow::Result<Vec<(f64, EventAngles)>> {
        let mut previous = 0.0;
        let duration = self.scenario.episode.duration_s;
        let mut changes = Vec::with_capacity(self.policy_changes.len());
        for (k, c) in self.policy_changes.iter().enumerate() {
            if !(c.at_s > previous && c.at_s < duration) {
                bail!(
                    "policy_changes[{k}].at_s = {}: expected a time in ({previous}, {duration}) s, after the change before and within the episode",
                    c.at_s
                );
            }
            previous = c.at_s;
            let angles = EventAngles::new(c.phi_l, c.phi_t).with_context(|| {
                format!("policy_changes[{k}].phi_l / policy_changes[{k}].phi_t")
            })?;
            changes.push((c.at_s, angles));
        }
        Ok(changes)
    }

    /// The gait controller of the episode: the plan, the reference generator, the angles.
    pub fn controller(&self) -> anyhow::Result<Controller> {
        let reference =
            (self.scenario.reference.kind).generator(self.policy.angles()?, hexsim::N_LEGS);
        Ok(Controller::new(self.scenario.gait.plan()?, reference)
            .with_impact(self.scenario.impact()?))
    }

    /// The same with another integrator.
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.scenario.integrator = integrator;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::ExperimentConfig;

    fn file(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("gaittask-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    fn simulate_error(name: &str, text: &str) -> String {
        let loaded = SimulateConfig::load(&file(name, text));
        match loaded.and_then(|c| c.validate()) {
            Ok(()) => panic!("{text:?} was accepted"),
            Err(e) => format!("{e:#}"),
        }
    }

    #[test]
    fn unknown_keys_are_named_at_every_level() {
        let e = simulate_error("top.toml", "[robt]\n");
        assert!(
            e.contains("unknown key robt") && e.contains("episode"),
            "{e}"
        );
        let e = simulate_error("policy.toml", "[policy]\nphi_k = 0.3\n");
        assert!(e.contains("unknown key policy.phi_k"), "{e}");
        let e = simulate_error("episode.toml", "[episode]\nduraton_s = 3.0\n");
        assert!(e.contains("episode.duraton_s: unknown field"), "{e}");
        let e = simulate_error(
            "two.toml",
            "[episode]\nduraton_s = 3.0\n[gait]\nduraton_s = 3.0\n",
        );
        assert!(
            e.contains(": unknown field `duraton_s`"),
            "two places: none named; {e}"
        );
        let path = file(
            "exp.toml",
            "[policy]\nfeatures = { constant = true }\nsigmas = [0.1, 0.1]\n",
        );
        let e = format!("{:#}", ExperimentConfig::load(&path).unwrap_err());
        assert!(e.contains("unknown key policy.sigmas"), "{e}");
    }

    #[test]
    fn overrides_go_over_the_file_table_into_table() {
        let path = file(
            "base.toml",
            "[episode]\nduration_s = 8.0\nsample_rate_hz = 2.5\n[policy]\nphi_l = 0.5\n",
        );
        let overrides: toml::Table =
            toml::from_str("[episode]\nduration_s = 4.0\n[gait]\nflight_time_s = 0.5\n").unwrap();
        let source = ConfigSource::file(&path).unwrap().with_overrides(overrides);
        let c = SimulateConfig::from_source(&source).unwrap();
        let e = &c.scenario.episode;
        assert_eq!(
            (e.duration_s, e.sample_rate_hz),
            (4.0, 2.5),
            "the rest of a section stays"
        );
        assert_eq!(c.scenario.gait.flight_time_s, 0.5);
        assert_eq!(c.policy.phi_l, 0.5);
        let bad: toml::Table = toml::from_str("[gait]\nflight_tim = 0.5\n").unwrap();
        let source = ConfigSource::file(&path).unwrap().with_overrides(bad);
        let e = format!("{:#}", SimulateConfig::from_source(&source).unwrap_err());
        assert!(
            e.contains("base.toml with the overrides: gait.flight_tim: unknown field"),
            "{e}"
        );
    }

    #[test]
    fn each_section_is_checked_with_its_field_named() {
        for (text, field) in [
            ("[episode]\nduration_s = 0.0\n", "episode.duration_s"),
            ("[episode]\nduration_s = 1e9\n", "episode.duration_s"),
            (
                "[episode]\nsample_rate_hz = 0.001\n",
                "episode.sample_rate_hz",
            ),
            (
                "[episode]\nsample_rate_hz = 1e9\n",
                "episode.sample_rate_hz",
            ),
            (
                "[episode]\nrecord_interval_s = 1e-9\n",
                "episode.record_interval_s",
            ),
            (
                "[episode]\nstart_height_m = -1.0\n",
                "episode.start_height_m",
            ),
            ("[episode]\nsample_jitter = 0.5\n", "episode.sample_jitter"),
            ("[gait]\nflight_time_s = -1.0\n", "gait"),
            ("[integrator]\nscheme = \"rk4\"\ndt_s = 1.0\n", "integrator"),
            (
                "[policy]\nphi_l = -0.4\nphi_t = 0.4\n",
                "policy.phi_l / policy.phi_t",
            ),
        ] {
            let e = simulate_error("range.toml", text);
            assert!(e.contains(field), "{text:?}: {e}");
        }
        assert!(SimulateConfig::default().validate().is_ok());
    }

    #[test]
    fn an_experiment_takes_its_seeds_from_the_experiment() {
        let path = file("seeded.toml", "[episode]\nseed = 3\n");
        let e = format!(
            "{:#}",
            ExperimentConfig::load(&path)
                .unwrap()
                .validate()
                .unwrap_err()
        );
        assert!(
            e.contains("episode.seed") && e.contains("experiment.seed"),
            "{e}"
        );
        assert!(ExperimentConfig::default().validate().is_ok());
    }
}
