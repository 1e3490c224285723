//! Fronts (`gaitlab pareto`): the velocity–power trade-off. One policy is learned
//! per weight α of the weighted reward (thesis Eq. 4-17: α on velocity, 1 − α on power), each
//! a normal experiment in a folder of its own; the front — mean velocity against steady
//! power and against cost of transport, every run and the mean per α — is drawn over the
//! landscape's constant policies (a grey cloud) in report.html, from pareto.json.

use std::fmt::Write as _;
use std::path::PathBuf;

use gaittask::experiment::{ExperimentConfig, RunStatus};
use gaittask::reward::RewardConfig;
use serde::{Deserialize, Serialize};

use crate::Written;
use crate::experiment::{execute, set_up};
use crate::folder::{Layout, Meta, RunFolder, RunKind, code_version};

/// A front to learn: the experiment of `config` once per weight.
#[derive(Debug, Clone, Default)]
pub struct ParetoRequest {
    /// The experiment's configuration (TOML): its task, policy, learner and landscape; the
    /// reward becomes the weighted average with each α (its bounds kept when the
    /// configuration's reward is one).
    pub config: PathBuf,
    /// The weights α of the velocity, each in [0, 1] and named once.
    pub alphas: Vec<f64>,
    /// Independent runs per α [experiment.runs].
    pub runs: Option<usize>,
    /// Worker threads (default: all cores); results do not depend on it.
    pub jobs: Option<usize>,
    /// Folder (default: runs/<experiment.name>-pareto).
    pub out: Option<PathBuf>,
}

/// A final policy's steady gait.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaitPoint {
    /// Mean velocity (m/s).
    pub velocity: f64,
    /// Mean power after the first cycle (W).
    pub steady_power: f64,
    /// Cost of transport after the first cycle.
    pub cost_of_transport: f64,
}

/// The policies learned with one α.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlphaOutcome {
    /// The weight of the velocity.
    pub alpha: f64,
    /// Runs in all.
    pub runs: usize,
    /// Runs discarded or failed.
    pub lost: usize,
    /// Every valid run's final gait.
    pub points: Vec<GaitPoint>,
    /// Their mean.
    pub mean: Option<GaitPoint>,
}

/// pareto.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pareto {
    /// The experiment's name.
    pub experiment: String,
    /// The initial policy's gait.
    pub start: Option<GaitPoint>,
    /// A row per α, in the order asked for.
    pub alphas: Vec<AlphaOutcome>,
    /// The landscape's feasible constant policies, if the configuration names a landscape.
    pub landscape: Vec<GaitPoint>,
}

/// The weights asked for: numbers in [0, 1], at least one, each once.
fn check_alphas(alphas: &[f64]) -> anyhow::Result<()> {
    anyhow::ensure!(
        !alphas.is_empty(),
        "--alphas: expected at least one weight in [0, 1]"
    );
    for (i, &a) in alphas.iter().enumerate() {
        anyhow::ensure!(
            (0.0..=1.0).contains(&a),
            "--alphas: {a} is not a weight; expected numbers in [0, 1], comma-separated"
        );
        anyhow::ensure!(!alphas[..i].contains(&a), "--alphas: {a} is named twice");
    }
    Ok(())
}

/// The configuration of weight `alpha`: the weighted reward with the base's bounds if it
/// has them (Table 4-1's otherwise).
fn alpha_config(base: &ExperimentConfig, alpha: f64) -> ExperimentConfig {
    let mut c = base.clone();
    if !matches!(c.reward, RewardConfig::WeightedAverage { .. }) {
        c.reward = RewardConfig::default();
    }
    if let RewardConfig::WeightedAverage { alpha: a, .. } = &mut c.reward {
        *a = alpha;
    }
    c.experiment.name = format!("{}-alpha-{alpha}", base.experiment.name);
    // the landscape of the base's reward is not this reward's
    c.experiment.landscape = None;
    c
}

/// The gait of an evaluation, if it has the steady figures.
fn gait_point(e: &gaittask::experiment::Evaluation) -> Option<GaitPoint> {
    Some(GaitPoint {
        velocity: e.mean_velocity,
        steady_power: e.steady_power?,
        cost_of_transport: e.cost_of_transport?,
    })
}

/// The mean of gait points.
fn mean_point(points: &[GaitPoint]) -> Option<GaitPoint> {
    let n = points.len() as f64;
    (!points.is_empty()).then(|| GaitPoint {
        velocity: points.iter().map(|p| p.velocity).sum::<f64>() / n,
        steady_power: points.iter().map(|p| p.steady_power).sum::<f64>() / n,
        cost_of_transport: points.iter().map(|p| p.cost_of_transport).sum::<f64>() / n,
    })
}

/// Learns the front into its folder: each weight's experiment in a folder of its own (the
/// written parts), the front in pareto.json; the reports are the caller's.
pub fn run(args: &ParetoRequest) -> anyhow::Result<Written> {
    check_alphas(&args.alphas)?;
    let alphas = &args.alphas;
    let mut base = ExperimentConfig::load(&args.config)?;
    if let Some(r) = args.runs {
        base.experiment.runs = r;
    }
    let configs: Vec<ExperimentConfig> = alphas.iter().map(|&a| alpha_config(&base, a)).collect();
    for c in &configs {
        c.validate()?;
    }
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-pareto", base.experiment.name)));
    let folder = RunFolder::create_new(&dir)?;
    let _lock = folder.lock()?;
    set_up(&base, &folder, true)?;
    let landscape = base
        .experiment
        .landscape
        .as_ref()
        .map(|p| gaittask::landscape::Landscape::load(p))
        .transpose()?
        .map(|l| {
            l.points
                .iter()
                .filter(|p| p.feasible)
                .filter_map(|p| {
                    Some(GaitPoint {
                        velocity: p.mean_velocity?,
                        steady_power: p.steady_power?,
                        cost_of_transport: p.cost_of_transport?,
                    })
                })
                .collect()
        })
        .unwrap_or_default();
    let (mut rows, mut start, mut wall, mut parts) = (Vec::new(), None, 0.0, Vec::new());
    let mut split = gaittask::experiment::TimeSplit::default();
    for (c, &alpha) in configs.iter().zip(alphas) {
        eprintln!("alpha {alpha}:");
        let sub = RunFolder::create_new(&dir.join(format!("alpha-{alpha}")))?;
        set_up(c, &sub, true)?;
        let (results, elapsed) = execute(c, &sub, args.jobs)?;
        wall += elapsed.wall_s;
        split = split + elapsed.split.unwrap_or_default();
        parts.push(sub.path().to_path_buf());
        start = start.or_else(|| results.runs.first().and_then(|r| gait_point(&r.initial)));
        let points: Vec<GaitPoint> = results
            .runs
            .iter()
            .filter(|r| r.status == RunStatus::Valid)
            .filter_map(|r| r.final_evaluation.as_ref().and_then(gait_point))
            .collect();
        rows.push(AlphaOutcome {
            alpha,
            runs: results.runs.len(),
            lost: results.runs.len() - points.len(),
            mean: mean_point(&points),
            points,
        });
    }
    let pareto = Pareto {
        experiment: base.experiment.name.clone(),
        start,
        alphas: rows,
        landscape,
    };
    folder.write_json(Layout::PARETO, &pareto)?;
    folder.write_json(
        Layout::META,
        &Meta {
            command: RunKind::Pareto,
            seed: Some(base.experiment.seed),
            code_version: code_version(),
            wall_time_s: Some(wall),
            jobs: Some(args.jobs.unwrap_or_else(rayon::current_num_threads)),
            time_split: Some(split),
        },
    )?;
    Ok(Written {
        text: table_text(&pareto, folder.path())?,
        folder: folder.path().to_path_buf(),
        parts,
    })
}

/// The front as printed.
fn table_text(p: &Pareto, dir: &std::path::Path) -> anyhow::Result<String> {
    let mut out = String::new();
    writeln!(out, "pareto {} in {}", p.experiment, dir.display())?;
    writeln!(
        out,
        "{:>6} {:>12} {:>14} {:>18} {:>6}",
        "alpha", "velocity m/s", "steady power W", "cost of transport", "lost"
    )?;
    if let Some(s) = p.start {
        writeln!(
            out,
            "{:>6} {:>12.4} {:>14.1} {:>18.3} {:>6}",
            "start", s.velocity, s.steady_power, s.cost_of_transport, "-"
        )?;
    }
    for a in &p.alphas {
        match a.mean {
            Some(m) => writeln!(
                out,
                "{:>6} {:>12.4} {:>14.1} {:>18.3} {:>6}",
                a.alpha, m.velocity, m.steady_power, m.cost_of_transport, a.lost
            )?,
            None => writeln!(out, "{:>6} no valid run ({} lost)", a.alpha, a.lost)?,
        }
    }
    writeln!(out, "report {}", dir.join(Layout::REPORT).display())?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alphas_are_parsed_and_checked() {
        assert!(check_alphas(&[0.0, 0.5, 1.0]).is_ok());
        let e = check_alphas(&[0.5, 2.0]).unwrap_err().to_string();
        assert!(
            e.contains("2 is not a weight") && e.contains("[0, 1]"),
            "{e}"
        );
        assert!(check_alphas(&[0.5, 0.5]).is_err());
        assert!(check_alphas(&[f64::NAN]).is_err());
        assert!(check_alphas(&[]).is_err());
    }

    #[test]
    fn each_alpha_gets_the_weighted_reward() {
        let base = ExperimentConfig::default();
        let c = alpha_config(&base, 0.25);
        assert!(matches!(
            c.reward,
            RewardConfig::WeightedAverage { alpha, .. } if alpha == 0.25
        ));
        assert!(c.experiment.name.ends_with("alpha-0.25"));
    }
}
