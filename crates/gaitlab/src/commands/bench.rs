//! `gaitlab bench`: speed and accuracy of the simulator on the thesis's walk (16 s, flat
//! ground, constant policy φ_l = 0.4, φ_t = −0.4, tripod, τ_f = 0.6 s, τ_Δ = 0.2 s), and with
//! `--set` on a benchmark set of gaits spread over what a learner may try (docs/simulator.md).

use std::borrow::Cow;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use hexsim::{Integrator, Measures};
use rayon::prelude::*;
use serde::Serialize;

use gaittask::config::{SimulateConfig, TerrainConfig};
use gaittask::simulate;

/// Untimed episodes before the timed ones (caches, page faults, frequency scaling).
const WARM_UP: usize = 3;

/// Arguments of `gaitlab bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Timed repetitions of each episode (the median and the best are reported), after three
    /// untimed warm-up runs; default 21, and 5 with `--set`.
    #[arg(long)]
    pub repeats: Option<usize>,
    /// Run the benchmark set (docs/simulator.md: 32 gaits, the cliff where the body starts to
    /// touch among them, and the main job's final gaits) instead of the thesis walk alone.
    #[arg(long)]
    pub set: bool,
    /// Judge every case of the set from the nominal start and from `--starts` seeded random
    /// starts with RK4 at `--reference-dt` and with the adaptive scheme (at `--tolerance`,
    /// or the default): do the two give the same robust verdicts, the verdicts by which an
    /// experiment's reference check judges a learned gait? Slow: about 10 minutes per random
    /// start of the set on two cores.
    #[arg(long, conflicts_with_all = ["set", "task", "fixed_dt"])]
    pub verdicts: bool,
    /// Random starts of `--verdicts` per case (seeds 0, 1, …), 0..=100.
    #[arg(long, default_value_t = 10)]
    pub starts: u64,
    /// Print the benchmark set's cases, one a line (tab-separated: name, gait, phi_l, phi_t,
    /// ground, seed, friction), and nothing else: what crates/gaitlab/bench/callgrind-set.sh
    /// runs.
    #[arg(long, conflicts_with_all = ["set", "task"])]
    pub cases: bool,
    /// Benchmark the adaptive scheme with this tolerance (with and without friction) instead
    /// of the default ones.
    #[arg(long, conflicts_with = "fixed_dt")]
    pub tolerance: Option<f64>,
    /// Benchmark the fixed-step linearly-implicit scheme with this step (s).
    #[arg(long)]
    pub fixed_dt: Option<f64>,
    /// Step of the RK4 reference solution (s).
    #[arg(long, default_value_t = 1e-5)]
    pub reference_dt: f64,
    /// Skip the (slow, a few seconds) RK4 reference and report speed only.
    #[arg(long)]
    pub no_reference: bool,
    /// Time the learning task of this experiment configuration instead: `--episodes`
    /// episodes (seeds 0, 1, …) with its initial angles held, one thread, as the Python
    /// package's benchmark steps them (crates/gaitlab-py/bench/bench_envs.py).
    #[arg(long, conflicts_with = "set")]
    pub task: Option<PathBuf>,
    /// Episodes of `--task`, 1..=100000.
    #[arg(long, default_value_t = 50)]
    pub episodes: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// What `gaitlab bench --task CONFIG --json` prints.
#[derive(Debug, Serialize)]
pub struct TaskBench {
    pub episodes: usize,
    pub steps: usize,
    pub simulated_s: f64,
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Mean wall-clock time of one step (one sample interval) (µs).
    pub step_us: f64,
    /// Each episode's return, the sum of its rewards in step order (the Python benchmark
    /// checks that it ran the same episodes).
    pub returns: Vec<f64>,
}

/// Times `episodes` episodes of the task of the experiment configuration at `path`.
fn run_task(path: &Path, episodes: usize, json: bool) -> anyhow::Result<String> {
    use enac::Environment;
    anyhow::ensure!(
        (1..=100_000).contains(&episodes),
        "--episodes {episodes}: expected 1..=100000"
    );
    let config = gaittask::experiment::ExperimentConfig::load(path)?;
    config.validate()?;
    let mut env =
        gaittask::experiment::Compiled::new(&config)?.env(gaittask::task::Starts::Random)?;
    let p = &config.policy.initial;
    let action = nalgebra::DVector::from_vec(vec![p.phi_l, p.phi_t]);
    let mut episode = |seed: u64| -> anyhow::Result<(usize, f64)> {
        env.reset(seed)?;
        let (mut steps, mut reward) = (0, 0.0);
        loop {
            let t = env.step(&action)?;
            steps += 1;
            reward += t.reward;
            if t.terminated || t.truncated {
                return Ok((steps, reward));
            }
        }
    };
    for seed in 0..WARM_UP as u64 {
        episode(seed)?;
    }
    let started = Instant::now();
    let (mut steps, mut returns) = (0, Vec::with_capacity(episodes));
    for seed in 0..episodes as u64 {
        let (n, r) = episode(seed)?;
        steps += n;
        returns.push(r);
    }
    let wall = started.elapsed().as_secs_f64();
    let simulated = episodes as f64 * config.scenario.episode.duration_s;
    let report = TaskBench {
        episodes,
        steps,
        simulated_s: simulated,
        wall_time_s: wall,
        real_time_factor: simulated / wall,
        step_us: 1e6 * wall / steps as f64,
        returns,
    };
    if json {
        return Ok(serde_json::to_string_pretty(&report)? + "\n");
    }
    Ok(format!(
        "task of {}: {episodes} episodes, {steps} steps, {simulated:.0} simulated s in {wall:.3} s: {:.0}x real time, {:.1} us per step (one thread)\n",
        path.display(),
        report.real_time_factor,
        report.step_us
    ))
}

/// The accuracy part of the benchmark.
#[derive(Debug, Serialize)]
pub struct Accuracy {
    pub reference_dt_s: f64,
    pub reference_mean_velocity: f64,
    pub reference_mean_power: f64,
    /// |v − v_ref| / v_ref.
    pub velocity_rel_error: f64,
    /// |P − P_ref| / P_ref.
    pub power_rel_error: f64,
    pub reference_wall_time_s: f64,
}

/// What `gaitlab bench --json` prints.
#[derive(Debug, Serialize)]
pub struct BenchReport {
    pub integrator: Integrator,
    pub simulated_s: f64,
    /// Median wall-clock time of one episode, one thread (s).
    pub wall_time_s: f64,
    /// Best wall-clock time of one episode (s).
    pub best_wall_time_s: f64,
    /// Simulated seconds per wall-clock second (median).
    pub real_time_factor: f64,
    pub steps: u64,
    pub substeps: u64,
    pub mean_velocity: f64,
    pub mean_power: f64,
    pub accuracy: Option<Accuracy>,
}

/// The integrator under test.
pub(crate) fn integrator(args: &BenchArgs) -> Integrator {
    match (args.fixed_dt, args.tolerance) {
        (Some(dt_s), _) => Integrator::LinearlyImplicit { dt_s },
        (None, Some(tolerance)) => Integrator::Adaptive {
            tolerance,
            friction_tolerance: tolerance,
            max_dt_s: hexsim::DEFAULT_MAX_DT_S,
        },
        (None, None) => Integrator::default(),
    }
}

/// Median and best wall time of `repeats` episodes after the warm-up, and the last
/// episode's measures.
fn timed(config: &SimulateConfig, repeats: usize) -> anyhow::Result<(f64, f64, Measures)> {
    anyhow::ensure!(repeats > 0, "--repeats must be at least 1");
    for _ in 0..WARM_UP {
        simulate(config, false)?;
    }
    let mut walls = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats {
        let (summary, _) = simulate(config, false)?;
        walls.push(summary.wall_time_s);
        last = Some(summary.measures);
    }
    walls.sort_by(f64::total_cmp);
    Ok((walls[walls.len() / 2], walls[0], last.expect("repeats > 0")))
}

impl BenchArgs {
    /// `--verdicts` asked for, and none of the modes that come before it (`--task`,
    /// `--cases`, `--set`): `commands::verdicts` runs it.
    pub fn verdicts_only(&self) -> bool {
        self.verdicts && self.task.is_none() && !self.cases && !self.set
    }
}

/// Runs `gaitlab bench` (but `--verdicts`: [`BenchArgs::verdicts_only`]).
pub fn run(args: &BenchArgs) -> anyhow::Result<String> {
    if let Some(path) = &args.task {
        return run_task(path, args.episodes, args.json);
    }
    if args.cases {
        return Ok(all_cases()?.iter().map(|c| c.tsv() + "\n").collect());
    }
    if args.set {
        return run_set(args);
    }
    let config = SimulateConfig::default().with_integrator(integrator(args));
    config.scenario.integrator.validate()?;
    let (wall, best, s) = timed(&config, args.repeats.unwrap_or(21))?;
    let accuracy = if args.no_reference {
        None
    } else {
        let reference = config.clone().with_integrator(Integrator::Rk4 {
            dt_s: args.reference_dt,
        });
        let (r, _) = simulate(&reference, false)?;
        Some(Accuracy {
            reference_dt_s: args.reference_dt,
            reference_mean_velocity: r.measures.mean_velocity,
            reference_mean_power: r.measures.mean_power,
            velocity_rel_error: rel_error(s.mean_velocity, r.measures.mean_velocity),
            power_rel_error: rel_error(s.mean_power, r.measures.mean_power),
            reference_wall_time_s: r.wall_time_s,
        })
    };
    let report = BenchReport {
        integrator: config.scenario.integrator,
        simulated_s: s.duration_s,
        wall_time_s: wall,
        best_wall_time_s: best,
        real_time_factor: s.duration_s / wall,
        steps: s.steps,
        substeps: s.substeps,
        mean_velocity: s.mean_velocity,
        mean_power: s.mean_power,
        accuracy,
    };
    if args.json {
        return Ok(serde_json::to_string_pretty(&report)? + "\n");
    }
    let mut out = String::new();
    writeln!(
        out,
        "thesis walk: {:.0} s simulated, {:?}",
        report.simulated_s, report.integrator
    )?;
    writeln!(
        out,
        "wall time        {:.2} ms median, {:.2} ms best of {} (one thread, after {WARM_UP} warm-up runs)",
        1e3 * report.wall_time_s,
        1e3 * report.best_wall_time_s,
        args.repeats.unwrap_or(21)
    )?;
    writeln!(
        out,
        "real-time factor {:.0}x   (target 2000x; Matlab/Simulink: about 0.5x)",
        report.real_time_factor
    )?;
    writeln!(
        out,
        "steps            {} ({} sub-steps)",
        report.steps, report.substeps
    )?;
    if let Some(a) = &report.accuracy {
        writeln!(
            out,
            "vs RK4 at {:.0e} s: mean velocity {:.5} vs {:.5} m/s ({:.3}% error, target < 0.5%)",
            a.reference_dt_s,
            report.mean_velocity,
            a.reference_mean_velocity,
            100.0 * a.velocity_rel_error
        )?;
        writeln!(
            out,
            "                 mean power {:.3} vs {:.3} W ({:.3}% error, target < 1%)",
            report.mean_power,
            a.reference_mean_power,
            100.0 * a.power_rel_error
        )?;
    }
    Ok(out)
}

/// |x − reference| / |reference|.
fn rel_error(x: f64, reference: f64) -> f64 {
    ((x - reference) / reference).abs()
}

/// The ground of a benchmark case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Ground {
    Flat,
    /// The Experiment 2 profile, `configs/terrain/exp2-profile.csv`.
    Exp2,
}

/// One episode of the benchmark set: a constant policy on a gait and a ground, from the
/// nominal start or a seeded random one.
#[derive(Debug, Clone, Serialize)]
pub struct Case {
    pub name: Cow<'static, str>,
    pub gait: &'static str,
    pub phi_l: f64,
    pub phi_t: f64,
    pub ground: Ground,
    pub seed: Option<u64>,
    /// Coulomb friction μ at the tips; `None`: the thesis's unlimited spring-damper.
    pub friction: Option<f64>,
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
    }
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
}

/// The benchmark set (docs/simulator.md): the thesis walk, strokes up to the fast and
/// violent gaits a learner reaches (φ_l to 1.8, φ_t to 0.6), the cliff where the body starts
/// to touch (a grid over φ_l 1.55–1.75 × φ_t 0.20–0.35, and the last stable gaits before the
/// edge and one on it), the other named gaits, the Experiment 2 ground, a random start, and
/// the walk and fast gaits again with Coulomb friction μ = 0.6. [`LEARNED_GAITS`] adds the
/// main job's final gaits.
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
];

/// The main job's final gaits (`configs/bench/learned-gaits.csv`: `run,phi_l,phi_t`, the
/// constant policies of `runs/exp1-flat/results.json` at seed 1; its header says how to
/// make it again).
pub const LEARNED_GAITS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../configs/bench/learned-gaits.csv"
);

/// The cases of [`LEARNED_GAITS`], named "learned, run N".
pub fn learned_cases() -> anyhow::Result<Vec<Case>> {
    let path = Path::new(LEARNED_GAITS);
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
                name: Cow::Owned(format!("learned, run {run}")),
                ..case("", "tripod", number(phi_l)?, number(phi_t)?)
            })
        })
        .collect()
}

/// Every case of the set: [`SET`], then the learned gaits.
pub fn all_cases() -> anyhow::Result<Vec<Case>> {
    Ok(SET.iter().cloned().chain(learned_cases()?).collect())
}

impl Case {
    /// The case's simulation settings with `integrator`.
    pub fn config(&self, integrator: Integrator) -> SimulateConfig {
        let mut c = SimulateConfig::default().with_integrator(integrator);
        c.scenario.gait.gait = self.gait.into();
        c.policy.phi_l = self.phi_l;
        c.policy.phi_t = self.phi_t;
        c.scenario.episode.seed = self.seed;
        c.scenario.robot.contact.friction = self.friction;
        if self.ground == Ground::Exp2 {
            c.scenario.terrain = TerrainConfig::Profile {
                file: PathBuf::from(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/../../configs/terrain/exp2-profile.csv"
                )),
            };
        }
        c
    }

    /// The case as a tab-separated line for the benchmark scripts (`gaitlab bench --cases`):
    /// name, gait, φ_l, φ_t, ground, seed, friction (`-` for none).
    fn tsv(&self) -> String {
        let or_dash = |x: Option<String>| x.unwrap_or_else(|| "-".into());
        format!(
            "{}\t{}\t{}\t{}\t{}\t{}\t{}",
            self.name,
            self.gait,
            self.phi_l,
            self.phi_t,
            match self.ground {
                Ground::Flat => "flat",
                Ground::Exp2 => "exp2",
            },
            or_dash(self.seed.map(|s| s.to_string())),
            or_dash(self.friction.map(|m| m.to_string()))
        )
    }
}

/// Sample period of the body-contact verdicts (s): the thesis's 1.25 Hz (Table 5-4).
const VERDICT_PERIOD_S: f64 = 0.8;

/// What the set compares of one episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figures {
    pub mean_velocity: f64,
    pub mean_power: f64,
    pub steady_power: Option<f64>,
    pub cost_of_transport: Option<f64>,
    /// The 0.8 s sample intervals (the thesis's 1.25 Hz) in which the body touched.
    pub body_contact_samples: Vec<usize>,
    pub first_body_contact_s: Option<f64>,
    pub min_body_clearance_m: f64,
    pub max_tracking_error: f64,
    pub steps: u64,
}

impl From<&Measures> for Figures {
    fn from(m: &Measures) -> Self {
        let mut samples: Vec<usize> = m
            .body_contact_spans_s
            .iter()
            .flat_map(|&[a, b]| (a / VERDICT_PERIOD_S) as usize..=((b / VERDICT_PERIOD_S) as usize))
            .collect();
        samples.dedup();
        Self {
            mean_velocity: m.mean_velocity,
            mean_power: m.mean_power,
            steady_power: m.steady_power,
            cost_of_transport: m.cost_of_transport,
            body_contact_samples: samples,
            first_body_contact_s: m.body_contact_spans_s.first().map(|s| s[0]),
            min_body_clearance_m: m.min_body_clearance,
            max_tracking_error: m.max_tracking_error,
            steps: m.steps,
        }
    }
}

/// One case's result.
#[derive(Debug, Serialize)]
pub struct CaseResult {
    pub case: Case,
    pub scheme: Figures,
    pub reference: Figures,
    pub velocity_rel_error: f64,
    pub power_rel_error: f64,
    pub steady_power_rel_error: Option<f64>,
    pub cost_of_transport_rel_error: Option<f64>,
    /// The reference at half its step, where the scheme's body-contact samples differ from
    /// the reference's: is the reference itself converged there?
    pub reference_half_step: Option<Figures>,
    /// The body-contact verdicts agree: the same samples, or, where the reference at half
    /// its step touches in other samples than at its own (the trajectory there is decided by
    /// numerical noise, docs/simulator.md), both touch.
    pub body_verdicts_equal: bool,
    /// Median wall time of one episode, one thread (s).
    pub wall_time_s: f64,
    pub real_time_factor: f64,
}

impl CaseResult {
    /// The reference's samples were not converged in its step (its half step differs).
    pub fn reference_unconverged(&self) -> bool {
        self.reference_half_step
            .as_ref()
            .is_some_and(|h| h.body_contact_samples != self.reference.body_contact_samples)
    }
}

/// What `gaitlab bench --set --json` prints.
#[derive(Debug, Serialize)]
pub struct SetReport {
    pub integrator: Integrator,
    pub reference: Integrator,
    pub cases: Vec<CaseResult>,
    pub max_velocity_rel_error: f64,
    pub max_power_rel_error: f64,
    pub max_cost_of_transport_rel_error: f64,
    pub body_verdicts_equal: bool,
}

/// The reference at `dt_s` on every case, in parallel.
fn references(cases: &[Case], dt_s: f64) -> anyhow::Result<Vec<Measures>> {
    let reference = Integrator::Rk4 { dt_s };
    reference.validate()?;
    cases
        .par_iter()
        .map(|c| Ok(simulate(&c.config(reference), false)?.0.measures))
        .collect()
}

/// The case's result from the scheme's measures `m` (median wall time `wall`) and the
/// reference's `r`; `half` runs the reference at half its step, asked for only where the
/// body-contact samples differ.
fn case_result(
    case: &Case,
    (m, wall): (&Measures, f64),
    r: &Measures,
    half: impl FnOnce() -> anyhow::Result<Measures>,
) -> anyhow::Result<CaseResult> {
    let both = |f: fn(&Measures) -> Option<f64>| f(m).zip(f(r)).map(|(x, y)| rel_error(x, y));
    let (scheme, reference) = (Figures::from(m), Figures::from(r));
    let same = scheme.body_contact_samples == reference.body_contact_samples;
    let reference_half_step = if same {
        None
    } else {
        Some(Figures::from(&half()?))
    };
    let mut result = CaseResult {
        case: case.clone(),
        velocity_rel_error: rel_error(m.mean_velocity, r.mean_velocity),
        power_rel_error: rel_error(m.mean_power, r.mean_power),
        steady_power_rel_error: both(|m| m.steady_power),
        cost_of_transport_rel_error: both(|m| m.cost_of_transport),
        reference_half_step,
        body_verdicts_equal: same,
        scheme,
        reference,
        wall_time_s: wall,
        real_time_factor: m.duration_s / wall,
    };
    let touches = |f: &Figures| !f.body_contact_samples.is_empty();
    result.body_verdicts_equal |=
        result.reference_unconverged() && touches(&result.scheme) && touches(&result.reference);
    Ok(result)
}

fn run_set(args: &BenchArgs) -> anyhow::Result<String> {
    let integrator = integrator(args);
    integrator.validate()?;
    let cases = all_cases()?;
    // the references in parallel first, then the timed runs one at a time
    let refs = references(&cases, args.reference_dt)?;
    let mut results = Vec::with_capacity(cases.len());
    for (c, r) in cases.iter().zip(&refs) {
        let (wall, _, m) = timed(&c.config(integrator), args.repeats.unwrap_or(5))?;
        let half = || {
            let half = Integrator::Rk4 {
                dt_s: args.reference_dt / 2.0,
            };
            Ok(simulate(&c.config(half), false)?.0.measures)
        };
        results.push(case_result(c, (&m, wall), r, half)?);
    }
    let max = |f: fn(&CaseResult) -> f64| results.iter().map(f).fold(0.0, f64::max);
    let report = SetReport {
        integrator,
        reference: Integrator::Rk4 {
            dt_s: args.reference_dt,
        },
        max_velocity_rel_error: max(|c| c.velocity_rel_error),
        max_power_rel_error: max(|c| {
            c.power_rel_error
                .max(c.steady_power_rel_error.unwrap_or(0.0))
        }),
        max_cost_of_transport_rel_error: max(|c| c.cost_of_transport_rel_error.unwrap_or(0.0)),
        body_verdicts_equal: results.iter().all(|c| c.body_verdicts_equal),
        cases: results,
    };
    if args.json {
        return Ok(serde_json::to_string_pretty(&report)? + "\n");
    }
    set_table(&report)
}

fn set_table(report: &SetReport) -> anyhow::Result<String> {
    let mut out = String::new();
    writeln!(
        out,
        "benchmark set: {:?} against {:?}, 16 s each",
        report.integrator, report.reference
    )?;
    writeln!(
        out,
        "{:<24} {:>11} {:>9} {:>9} {:>9} {:>7} {:>7} {:>11} {:>8}",
        "case", "phi_l/phi_t", "v m/s", "dv %", "dP %", "dPss %", "dCoT %", "body", "x real"
    )?;
    for c in &report.cases {
        let pct = |x: Option<f64>| x.map_or("-".into(), |x| format!("{:.2}", 100.0 * x));
        let n = c.reference.body_contact_samples.len();
        let body = match (c.body_verdicts_equal, n) {
            (true, 0) => "none ok".to_string(),
            (true, _) if c.reference_unconverged() => {
                format!("{}/{n} noise", c.scheme.body_contact_samples.len())
            }
            (true, n) => format!("{n} ok"),
            (false, n) => format!("{}/{n} DIFF", c.scheme.body_contact_samples.len()),
        };
        writeln!(
            out,
            "{:<24} {:>5.2}/{:<5.3} {:>9.4} {:>9.3} {:>9.3} {:>7} {:>7} {:>11} {:>8.0}",
            c.case.name,
            c.case.phi_l,
            c.case.phi_t,
            c.scheme.mean_velocity,
            100.0 * c.velocity_rel_error,
            100.0 * c.power_rel_error,
            pct(c.steady_power_rel_error),
            pct(c.cost_of_transport_rel_error),
            body,
            c.real_time_factor
        )?;
    }
    writeln!(
        out,
        "largest errors: velocity {:.3}% (target < 0.5%), power {:.3}% (target < 2%), cost of transport {:.3}% (target < 2%); body-contact verdicts {} (\"noise\": both touch, in samples that the reference at half its step moves too)",
        100.0 * report.max_velocity_rel_error,
        100.0 * report.max_power_rel_error,
        100.0 * report.max_cost_of_transport_rel_error,
        if report.body_verdicts_equal {
            "agree"
        } else {
            "DIFFER"
        }
    )?;
    Ok(out)
}
