//! The benchmark set of `gaitlab bench --set` and `--verdicts` (docs/simulator.md): gaits
//! spread over what a learner may try, the cliff where the body starts to touch among them,
//! gaits at the timing task's fast corner (judged by a finer reference), and the final gaits
//! of the experiments whose reference checks leave random starts to the experiment's own
//! integrator (the main job, Experiment 2, the changed robots) and of the corner's
//! experiment.

use std::borrow::Cow;
use std::path::Path;

use anyhow::Context;
use hexsim::Integrator;
use serde::Serialize;

use gaittask::config::{SimulateConfig, TerrainConfig};
use gaittask::experiment::ExperimentConfig;

/// The ground of a benchmark case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Ground {
    /// Level ground.
    Flat,
    /// The Experiment 2 profile, `configs/terrain/exp2-profile.csv`.
    Exp2,
}

/// One episode of the benchmark set: a constant policy on a gait and a ground, from the
/// nominal start or a seeded random one.
#[derive(Debug, Clone, Serialize)]
pub struct Case {
    /// The case's name.
    pub name: Cow<'static, str>,
    /// The gait (a name of `gait::NAMED_GAITS`).
    pub gait: &'static str,
    /// The constant lift-off angle φ_l (rad).
    pub phi_l: f64,
    /// The constant touchdown angle φ_t (rad).
    pub phi_t: f64,
    /// The ground.
    pub ground: Ground,
    /// The random start's seed; none: the nominal start.
    pub seed: Option<u64>,
    /// Coulomb friction μ at the tips; `None`: the thesis's unlimited spring-damper.
    pub friction: Option<f64>,
    /// The gait's timing, τ_f and τ_Δ (s); `None`: the thesis's (Table 5-1: 0.6 s, 0.2 s).
    pub timing: Option<[f64; 2]>,
    /// The reference's step is the set's divided by this (1: the set's; 4 at the timing
    /// task's fast corner, where RK4 at 10 µs is not converged: docs/simulator.md).
    pub reference_step_divisor: u32,
    /// The experiment configuration (a file under configs/) whose `[robot]` the case's robot
    /// is; `None`: the thesis's (Tables 4-2..4-6).
    pub robot: Option<&'static str>,
}

const fn case(name: &'static str, gait: &'static str, phi_l: f64, phi_t: f64) -> Case {
    Case {
        name: Cow::Borrowed(name),
        gait,
        phi_l,
        phi_t,
        ground: Ground::Flat,
        seed: None,
        friction: None,
        timing: None,
        reference_step_divisor: 1,
        robot: None,
    }
}

/// The timing task's fast corner (configs/exp1-timing.toml): τ_f and τ_Δ (s).
const CORNER: [f64; 2] = [0.4, 0.1];

/// What the tables say of the corner's finer reference.
pub(super) const CORNER_REFERENCE: &str = "the timing corner's cases: at a quarter of its step";

/// A case at the timing task's fast corner, judged by RK4 at a quarter of the set's step.
const fn corner(name: &'static str, phi_l: f64, phi_t: f64) -> Case {
    let mut c = case(name, "tripod", phi_l, phi_t);
    c.timing = Some(CORNER);
    c.reference_step_divisor = 4;
    c
}

impl Case {
    /// The case on `ground`.
    const fn on(mut self, ground: Ground) -> Self {
        self.ground = ground;
        self
    }

    /// The case from the random start of `seed`.
    const fn seeded(mut self, seed: u64) -> Self {
        self.seed = Some(seed);
        self
    }

    /// The case with Coulomb friction `mu`.
    const fn with_friction(mut self, mu: f64) -> Self {
        self.friction = Some(mu);
        self
    }

    /// The case on the robot of the experiment configuration `file` (under configs/).
    const fn with_robot_of(mut self, file: &'static str) -> Self {
        self.robot = Some(file);
        self
    }
}

/// The benchmark set (docs/simulator.md): the thesis walk, strokes up to the fast and
/// violent gaits a learner reaches (φ_l to 1.8, φ_t to 0.6), the cliff where the body starts
/// to touch (a grid over φ_l 1.55–1.75 × φ_t 0.20–0.35, and the last stable gaits before the
/// edge and one on it), the other named gaits, the Experiment 2 ground, a random start, and
/// the walk and fast gaits again with Coulomb friction μ = 0.6, and gaits at the timing
/// task's fast corner (τ_f 0.4 s, τ_Δ 0.1 s: a walk, the stable side, the ridge where its
/// learned gaits end with the reference best among them, gaits 1–10 mm above the ground, and
/// over the edge).
/// [`learned_cases`] adds the experiments' final gaits ([`LEARNED`]).
pub const SET: &[Case] = &[
    case("thesis walk", "tripod", 0.4, -0.4),
    case("long stroke", "tripod", 1.0, -1.0),
    case("fast", "tripod", 1.2, -0.3),
    case("faster", "tripod", 1.4, -0.1),
    case("cliff edge", "tripod", 1.5, 0.2),
    case("over the cliff", "tripod", 1.65, 0.35),
    case("fast stroke", "tripod", 1.8, 0.6),
    case("stalled start", "tripod", 1.5, -0.35),
    case("cliff 1.55/0.20", "tripod", 1.55, 0.2),
    case("cliff 1.55/0.275", "tripod", 1.55, 0.275),
    case("cliff 1.55/0.35", "tripod", 1.55, 0.35),
    case("cliff 1.65/0.20", "tripod", 1.65, 0.2),
    case("cliff 1.65/0.275", "tripod", 1.65, 0.275),
    case("cliff 1.65/0.30", "tripod", 1.65, 0.3),
    case("cliff 1.75/0.20", "tripod", 1.75, 0.2),
    case("cliff 1.75/0.275", "tripod", 1.75, 0.275),
    case("cliff 1.75/0.35", "tripod", 1.75, 0.35),
    case("edge 1.60/0.31", "tripod", 1.6, 0.31),
    case("edge 1.65/0.285", "tripod", 1.65, 0.285),
    case("edge 1.70/0.265", "tripod", 1.7, 0.265),
    case("edge 1.75/0.24", "tripod", 1.75, 0.24),
    case("on the edge 1.60/0.315", "tripod", 1.6, 0.315),
    case("tetrapod", "tetrapod", 0.4, -0.4),
    case("ripple", "ripple", 0.4, -0.4),
    case("wave", "wave", 0.4, -0.4),
    case("Exp. 2 ground", "tripod", 0.4, -0.4).on(Ground::Exp2),
    case("Exp. 2 ground, fast", "tripod", 1.2, -0.3).on(Ground::Exp2),
    case("random start", "tripod", 0.4, -0.4).seeded(7),
    case("thesis walk, mu 0.6", "tripod", 0.4, -0.4).with_friction(0.6),
    case("faster, mu 0.6", "tripod", 1.4, -0.1).with_friction(0.6),
    case("cliff edge, mu 0.6", "tripod", 1.5, 0.2).with_friction(0.6),
    case("fast stroke, mu 0.6", "tripod", 1.8, 0.6).with_friction(0.6),
    corner("corner walk", 0.4, -0.4),
    corner("corner 1.10/0.20", 1.1, 0.2),
    corner("corner best", 1.098, 0.254),
    corner("corner ridge 1.099/0.246", 1.099, 0.246),
    corner("corner ridge 1.088/0.259", 1.088, 0.259),
    corner("corner ridge 1.106/0.239", 1.106, 0.239),
    corner("corner ridge 1.137/0.192", 1.137, 0.192),
    corner("corner ridge 1.066/0.280", 1.066, 0.28),
    corner("corner ridge 1.117/0.227", 1.117, 0.227),
    corner("corner edge 1.10/0.30", 1.1, 0.3),
    corner("corner edge 1.10/0.32", 1.1, 0.32),
    corner("corner edge 1.20/0.16", 1.2, 0.16),
    corner("corner edge 1.20/0.20", 1.2, 0.2),
    corner("corner over the edge", 1.2, 0.3),
];

/// The repository's configs/ folder: the Experiment 2 profile, the experiment configurations
/// whose robots cases use, and in `bench/` the learned gaits' files (`run,phi_l,phi_t`: the
/// constant policies of an experiment's `results.json`; each file's header says which and
/// how to make it again).
pub const CONFIGS_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs");

/// A file of learned gaits in [`CONFIGS_DIR`]`/bench` and how its gaits become cases.
pub struct LearnedGaits {
    /// The file's name.
    pub file: &'static str,
    /// Its cases are named "`prefix`, run N".
    pub prefix: &'static str,
    /// The case of a gait (φ_l, φ_t) in the experiment's scenario.
    pub make: fn(f64, f64) -> Case,
}

/// The learned gaits of the set: the main job's (configs/exp1-flat.toml), the timing corner
/// experiment's at the corner, Experiment 2's on its ground, and the changed robots' (learned
/// warm, then cold) on their robots.
pub const LEARNED: &[LearnedGaits] = &[
    LearnedGaits {
        file: "learned-gaits.csv",
        prefix: "learned",
        make: |l, t| case("", "tripod", l, t),
    },
    LearnedGaits {
        file: "corner-learned-gaits.csv",
        prefix: "corner learned",
        make: |l, t| corner("", l, t),
    },
    LearnedGaits {
        file: "exp2-learned-gaits.csv",
        prefix: "Exp. 2 learned",
        make: |l, t| case("", "tripod", l, t).on(Ground::Exp2),
    },
    LearnedGaits {
        file: "payload-learned-gaits.csv",
        prefix: "payload learned",
        make: |l, t| case("", "tripod", l, t).with_robot_of("exp1-payload.toml"),
    },
    LearnedGaits {
        file: "weak-motor-learned-gaits.csv",
        prefix: "weak motor learned",
        make: |l, t| case("", "tripod", l, t).with_robot_of("exp1-weak-motor.toml"),
    },
    LearnedGaits {
        file: "payload-cold-learned-gaits.csv",
        prefix: "payload cold learned",
        make: |l, t| case("", "tripod", l, t).with_robot_of("exp1-payload.toml"),
    },
    LearnedGaits {
        file: "weak-motor-cold-learned-gaits.csv",
        prefix: "weak motor cold learned",
        make: |l, t| case("", "tripod", l, t).with_robot_of("exp1-weak-motor.toml"),
    },
];

/// The cases of every file of [`LEARNED`], in its order, named "`prefix`, run N".
pub fn learned_cases() -> anyhow::Result<Vec<Case>> {
    let mut cases = Vec::new();
    for l in LEARNED {
        let path = Path::new(CONFIGS_DIR).join("bench").join(l.file);
        cases.extend(gaits(&path, l.prefix, l.make)?);
    }
    Ok(cases)
}

/// The gaits of the `run,phi_l,phi_t` file at `path`, each `make(φ_l, φ_t)` named
/// "`prefix`, run N".
fn gaits(path: &Path, prefix: &str, make: fn(f64, f64) -> Case) -> anyhow::Result<Vec<Case>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the learned gaits {}", path.display()))?;
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .skip(1)
        .enumerate()
        .map(|(k, line)| {
            let at = || format!("{}: data line {}: {line:?}", path.display(), k + 1);
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let [run, phi_l, phi_t] = fields[..] else {
                anyhow::bail!("{}: expected run,phi_l,phi_t", at());
            };
            let number = |s: &str| s.parse::<f64>().with_context(at);
            Ok(Case {
                name: Cow::Owned(format!("{prefix}, run {run}")),
                ..make(number(phi_l)?, number(phi_t)?)
            })
        })
        .collect()
}

/// Every case of the set: [`SET`], then the learned gaits.
pub fn all_cases() -> anyhow::Result<Vec<Case>> {
    Ok(SET.iter().cloned().chain(learned_cases()?).collect())
}

/// The cases whose name contains `only` (`gaitlab bench --only`; none: every case); an
/// error names the flag where none matches.
pub fn cases_matching(only: Option<&str>) -> anyhow::Result<Vec<Case>> {
    let cases: Vec<Case> = all_cases()?
        .into_iter()
        .filter(|c| only.is_none_or(|o| c.name.contains(o)))
        .collect();
    anyhow::ensure!(
        !cases.is_empty(),
        "--only {:?}: expected part of a case's name (gaitlab bench --cases lists them); no case matches",
        only.unwrap_or_default()
    );
    Ok(cases)
}

impl Case {
    /// The case's reference: RK4 at the set's step `dt_s` over the case's divisor.
    pub fn reference(&self, dt_s: f64) -> Integrator {
        Integrator::Rk4 {
            dt_s: dt_s / f64::from(self.reference_step_divisor),
        }
    }

    /// The case's simulation settings with `integrator`; an error where its robot's
    /// configuration does not load.
    pub fn config(&self, integrator: Integrator) -> anyhow::Result<SimulateConfig> {
        let mut c = SimulateConfig::default().with_integrator(integrator);
        c.scenario.gait.gait = self.gait.into();
        if let Some([flight, double_stance]) = self.timing {
            c.scenario.gait.flight_time_s = flight;
            c.scenario.gait.double_stance_s = double_stance;
        }
        c.policy.phi_l = self.phi_l;
        c.policy.phi_t = self.phi_t;
        c.scenario.episode.seed = self.seed;
        c.scenario.robot.contact.friction = self.friction;
        if self.ground == Ground::Exp2 {
            c.scenario.terrain = TerrainConfig::Profile {
                file: Path::new(CONFIGS_DIR).join("terrain/exp2-profile.csv"),
            };
        }
        if let Some(file) = self.robot {
            c.scenario.robot = ExperimentConfig::load(&Path::new(CONFIGS_DIR).join(file))
                .with_context(|| format!("case {:?}: its robot", self.name))?
                .scenario
                .robot;
        }
        Ok(c)
    }

    /// The case as a tab-separated line for the benchmark scripts (`gaitlab bench --cases`):
    /// name, gait, φ_l, φ_t, ground, seed, friction, τ_f, τ_Δ, the robot's configuration
    /// (`-` for none).
    pub fn tsv(&self) -> String {
        let or_dash = |x: Option<String>| x.unwrap_or_else(|| "-".into());
        let timing = |k: usize| or_dash(self.timing.map(|t| t[k].to_string()));
        format!(
            "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
            self.name,
            self.gait,
            self.phi_l,
            self.phi_t,
            match self.ground {
                Ground::Flat => "flat",
                Ground::Exp2 => "exp2",
            },
            or_dash(self.seed.map(|s| s.to_string())),
            or_dash(self.friction.map(|m| m.to_string())),
            timing(0),
            timing(1),
            self.robot.unwrap_or("-")
        )
    }
}
