//! Comparisons (`gaitlab compare`): one experiment, several learners: each learner
//! runs the configuration's runs with the same seeds and the same episode budget into a
//! folder of its own (a normal experiment folder), and the comparison — final returns,
//! episodes to a share of the landscape's optimum, failed runs, wall time with the
//! learner's own work apart, and the learning curves (mean, median and worst run) against
//! episodes and simulated hours — goes to compare.json and report.html.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use enac::{LEARNER_KINDS, LearnerConfig};
use gaittask::experiment::{ExperimentConfig, Results, RunRecord, RunStatus, TimeSplit};
use gaittask::share::{ShareReached, median};
use serde::{Deserialize, Serialize};

use crate::Written;
use crate::experiment::{Elapsed, execute, set_up};
use crate::folder::{Layout, Meta, RunFolder, RunKind, code_version};
use crate::stats::mean_std;

/// A comparison to run: the experiment of `config` with each of `learners`.
#[derive(Debug, Clone, Default)]
pub struct CompareRequest {
    /// The experiment's configuration (TOML); each learner runs with the configuration's
    /// settings of its kind (`[learner]` or a `[[learners]]` entry), or with its defaults.
    pub config: PathBuf,
    /// The learners' kinds ([`LEARNER_KINDS`]), each named once.
    pub learners: Vec<String>,
    /// Independent runs per learner [experiment.runs].
    pub runs: Option<usize>,
    /// Learner episodes per run, the same for every learner, 1..=10^7
    /// [experiment.episode_budget; default 200].
    pub budget: Option<usize>,
    /// Worker threads (default: all cores); results do not depend on it.
    pub jobs: Option<usize>,
    /// Folder (default: runs/<experiment.name>-compare).
    pub out: Option<PathBuf>,
}

/// The shares of the landscape's optimum whose first passing is counted.
pub const SHARES: [f64; 4] = [0.5, 0.9, 0.95, 0.99];

/// Points of a learning curve's grid.
const GRID: usize = 60;

/// A learning curve: the mean and standard deviation, the median and the least over the
/// valid runs of the deterministic return at each `x` (episodes or simulated hours), each
/// run's value being that of its last update at or before `x` (none without valid runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// The grid.
    pub x: Vec<f64>,
    /// The mean return and its standard deviation.
    pub mean_std: Vec<Option<(f64, f64)>>,
    /// The median run's return.
    #[serde(default)]
    pub median: Vec<Option<f64>>,
    /// The worst run's return.
    #[serde(default)]
    pub worst: Vec<Option<f64>>,
}

/// One learner's row of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerOutcome {
    /// The learner's kind.
    pub kind: String,
    /// Its settings.
    pub learner: LearnerConfig,
    /// Runs in all.
    pub runs: usize,
    /// Runs that finished with φ_t < φ_l.
    pub valid: usize,
    /// Runs discarded for φ_t ≥ φ_l.
    pub discarded: usize,
    /// Runs stopped by a failed simulation.
    pub failed: usize,
    /// Mean over the valid runs of the final deterministic return.
    pub final_return: Option<f64>,
    /// Its standard deviation.
    pub final_return_std: Option<f64>,
    /// The final return over the landscape's best feasible one.
    pub fraction_of_optimum: Option<f64>,
    /// For each of [`SHARES`]: the learner episodes until a valid run's deterministic
    /// return first reached that share of the optimum.
    pub episodes_to_share: Vec<ShareReached>,
    /// Mean learner episodes per valid run.
    pub episodes_per_run: f64,
    /// Simulated time per valid run, the deterministic evaluations included (h).
    pub simulated_hours_per_run: f64,
    /// Wall time of the learner's experiment (s).
    pub wall_s: f64,
    /// Its runs' thread time by part, the learner's own work apart from the simulation's
    /// (s; none in a comparison written before it was measured).
    #[serde(default)]
    pub time_split: Option<TimeSplit>,
    /// The curve against learner episodes.
    pub by_episodes: Curve,
    /// The curve against simulated hours.
    pub by_hours: Curve,
}

impl LearnerOutcome {
    /// The table's figures as text: the final return (mean ± std), the share of the
    /// optimum, the episodes to each of [`SHARES`] of it, and the learner's own thread
    /// seconds with their share of the runs' time.
    pub fn cells(&self) -> Vec<String> {
        let mut cells = vec![
            self.final_return.map_or("n/a".into(), |m| {
                format!("{m:.4} ± {:.4}", self.final_return_std.unwrap_or(0.0))
            }),
            self.fraction_of_optimum
                .map_or("n/a".into(), |f| format!("{:.1}%", 100.0 * f)),
        ];
        cells.extend((0..SHARES.len()).map(|i| {
            self.episodes_to_share
                .get(i)
                .map_or("n/a".to_string(), |s| s.text(self.valid))
        }));
        cells.push(self.time_split.map_or("n/a".into(), |t| {
            format!("{:.0} ({:.0}%)", t.learner_s, 100.0 * t.learner_share())
        }));
        cells
    }
}

/// compare.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// The experiment's name.
    pub experiment: String,
    /// The episode budget of every run.
    pub budget: usize,
    /// The landscape's best feasible return, if the configuration names a landscape.
    pub landscape_best_return: Option<f64>,
    /// A row per learner, in the order asked for.
    pub learners: Vec<LearnerOutcome>,
}

/// The learners asked for, each a kind of [`LEARNER_KINDS`] named once.
fn check_learners(list: &[String]) -> anyhow::Result<Vec<&str>> {
    anyhow::ensure!(
        !list.is_empty(),
        "--learners: expected at least one of {}",
        LEARNER_KINDS.join(", ")
    );
    let mut kinds = Vec::new();
    for token in list.iter().map(|t| t.trim()) {
        anyhow::ensure!(
            LEARNER_KINDS.contains(&token),
            "--learners: {token:?} is not a learner; expected a comma-separated list of {}",
            LEARNER_KINDS.join(", ")
        );
        anyhow::ensure!(
            !kinds.contains(&token),
            "--learners: {token} is named twice"
        );
        kinds.push(token);
    }
    Ok(kinds)
}

/// A valid run's points `(learner episodes, simulated s, deterministic return)`, from the
/// initial policy on: each update adds its episodes, its evaluation and the safeguard's
/// rejected trials.
fn run_points(run: &RunRecord, duration_s: f64) -> Vec<(f64, f64, f64)> {
    let mut points = vec![(0.0, duration_s, run.initial.average_return)];
    let (mut episodes, mut simulated) = (0.0, duration_s);
    for u in &run.updates {
        episodes += u.episodes as f64;
        simulated += (u.episodes + 1 + u.rejected_steps) as f64 * duration_s;
        points.push((episodes, simulated, u.deterministic_return));
    }
    points
}

/// The curve of `runs` (each a list of `(x, value)` rising in x) on a grid from 0 to `end`.
fn curve(runs: &[Vec<(f64, f64)>], end: f64) -> Curve {
    let x: Vec<f64> = (0..=GRID).map(|i| end * i as f64 / GRID as f64).collect();
    let at: Vec<Vec<f64>> = x
        .iter()
        .map(|&g| {
            let mut values: Vec<f64> = runs
                .iter()
                .filter_map(|r| r.iter().take_while(|p| p.0 <= g).last().map(|p| p.1))
                .collect();
            values.sort_by(f64::total_cmp);
            values
        })
        .collect();
    Curve {
        x,
        mean_std: at.iter().map(|v| mean_std(v)).collect(),
        median: at.iter().map(|v| median(v)).collect(),
        worst: at.iter().map(|v| v.first().copied()).collect(),
    }
}

/// One learner's row from its experiment's results.
fn outcome(
    config: &ExperimentConfig,
    results: &Results,
    best: Option<f64>,
    budget: usize,
    elapsed: &Elapsed,
) -> LearnerOutcome {
    let s = &results.summary;
    let valid: Vec<&RunRecord> = results
        .runs
        .iter()
        .filter(|r| r.status == RunStatus::Valid)
        .collect();
    let duration = config.scenario.episode.duration_s;
    let points: Vec<Vec<(f64, f64, f64)>> = valid.iter().map(|r| run_points(r, duration)).collect();
    let finals: Vec<f64> = points
        .iter()
        .filter_map(|p| p.last().map(|p| p.2))
        .collect();
    let n = finals.len() as f64;
    let final_stats = mean_std(&finals);
    let by_episodes: Vec<Vec<(f64, f64)>> = points
        .iter()
        .map(|p| p.iter().map(|q| (q.0, q.2)).collect())
        .collect();
    let episodes_to_share = best.map_or(Vec::new(), |b| {
        SHARES
            .iter()
            .map(|&share| ShareReached::of(share, b, &by_episodes))
            .collect()
    });
    let hours: Vec<Vec<(f64, f64)>> = points
        .iter()
        .map(|p| p.iter().map(|q| (q.1 / 3600.0, q.2)).collect())
        .collect();
    let most_hours = hours
        .iter()
        .filter_map(|h| h.last().map(|p| p.0))
        .fold(0.0, f64::max);
    let simulated_hours_per_run = hours
        .iter()
        .filter_map(|h| h.last().map(|p| p.0))
        .sum::<f64>()
        / n.max(1.0);
    LearnerOutcome {
        kind: config.learner.kind().into(),
        learner: config.learner.clone(),
        runs: s.runs,
        valid: s.valid,
        discarded: s.discarded,
        failed: s.failed,
        final_return: final_stats.map(|s| s.0),
        final_return_std: final_stats.map(|s| s.1),
        fraction_of_optimum: best.zip(final_stats).map(|(b, f)| f.0 / b),
        episodes_to_share,
        episodes_per_run: s.episodes_per_run,
        simulated_hours_per_run,
        wall_s: elapsed.wall_s,
        time_split: elapsed.split,
        by_episodes: curve(&by_episodes, budget as f64),
        by_hours: curve(&hours, most_hours),
    }
}

/// The configuration of learner `kind` in the comparison: the base's settings of that kind
/// ([`ExperimentConfig::with_learner`]), named `<name>-<kind>`, with the budget and as many
/// updates as it allows.
fn learner_config(base: &ExperimentConfig, kind: &str, budget: usize) -> ExperimentConfig {
    let mut c = base.with_learner(kind).expect("a parsed kind");
    c.experiment.name = format!("{}-{kind}", base.experiment.name);
    c.experiment.episode_budget = Some(budget);
    c.experiment.updates = budget.min(10_000);
    c
}

/// Runs the comparison into its folder: each learner's experiment in a folder of its own
/// (the written parts), the table in compare.json; the reports are the caller's.
pub fn run(args: &CompareRequest) -> anyhow::Result<Written> {
    let kinds = check_learners(&args.learners)?;
    let mut base = ExperimentConfig::load(&args.config)?;
    if let Some(r) = args.runs {
        base.experiment.runs = r;
    }
    // what every learner shares first, so that an error there names no one learner
    base.validate()?;
    let budget = args
        .budget
        .or(base.experiment.episode_budget)
        .unwrap_or(200);
    anyhow::ensure!(
        (1..=10_000_000).contains(&budget),
        "--budget {budget}: expected 1..=10000000 learner episodes per run"
    );
    let configs: Vec<ExperimentConfig> = kinds
        .iter()
        .map(|k| learner_config(&base, k, budget))
        .collect();
    for c in &configs {
        c.validate()
            .with_context(|| format!("learner {}", c.learner.kind()))?;
    }
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-compare", base.experiment.name)));
    let folder = RunFolder::create_new(&dir)?;
    let _lock = folder.lock()?;
    set_up(&base, &folder, true)?;
    let best = base
        .experiment
        .landscape
        .as_ref()
        .map(|p| gaittask::landscape::Landscape::load(p))
        .transpose()?
        .and_then(|l| l.best)
        .and_then(|b| b.average_return);
    let (mut learners, mut parts) = (Vec::new(), Vec::new());
    for c in &configs {
        eprintln!("learner {}:", c.learner.kind());
        let sub = RunFolder::create_new(&dir.join(c.learner.kind()))?;
        set_up(c, &sub, true)?;
        let (results, elapsed) = execute(c, &sub, args.jobs)?;
        learners.push(outcome(c, &results, best, budget, &elapsed));
        parts.push(sub.path().to_path_buf());
    }
    let comparison = Comparison {
        experiment: base.experiment.name.clone(),
        budget,
        landscape_best_return: best,
        learners,
    };
    folder.write_json(Layout::COMPARE, &comparison)?;
    folder.write_json(
        Layout::META,
        &Meta {
            command: RunKind::Compare,
            seed: Some(base.experiment.seed),
            code_version: code_version(),
            wall_time_s: Some(comparison.learners.iter().map(|l| l.wall_s).sum()),
            jobs: Some(args.jobs.unwrap_or_else(rayon::current_num_threads)),
            time_split: Some(
                comparison
                    .learners
                    .iter()
                    .filter_map(|l| l.time_split)
                    .sum(),
            ),
        },
    )?;
    Ok(Written {
        text: table_text(&comparison, folder.path())?,
        folder: folder.path().to_path_buf(),
        parts,
    })
}

/// The comparison's table as printed.
fn table_text(c: &Comparison, dir: &std::path::Path) -> anyhow::Result<String> {
    let mut out = String::new();
    writeln!(
        out,
        "compare {} in {}: {} episodes per run{}",
        c.experiment,
        dir.display(),
        c.budget,
        c.landscape_best_return
            .map_or(String::new(), |b| format!(", landscape optimum {b:.4}"))
    )?;
    writeln!(
        out,
        "{:<7} {:>17} {:>8} {:>12} {:>12} {:>12} {:>12} {:>5} {:>7} {:>10}",
        "learner",
        "final return",
        "optimum",
        "eps to 50%",
        "eps to 90%",
        "eps to 95%",
        "eps to 99%",
        "lost",
        "wall s",
        "learner s"
    )?;
    for l in &c.learners {
        let c = l.cells();
        writeln!(
            out,
            "{:<7} {:>17} {:>8} {:>12} {:>12} {:>12} {:>12} {:>5} {:>7.0} {:>10}",
            l.kind,
            c[0],
            c[1],
            c[2],
            c[3],
            c[4],
            c[5],
            l.discarded + l.failed,
            l.wall_s,
            c[6]
        )?;
    }
    writeln!(
        out,
        "(episodes to a share: the median over the runs, and the runs that reached it; learner s: the learner's own thread seconds, apart from the simulation's, and their share of the runs' time)"
    )?;
    writeln!(out, "report  {}", dir.join(Layout::REPORT).display())?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learners_are_parsed_and_checked() {
        let list = |s: &str| s.split(',').map(String::from).collect::<Vec<_>>();
        assert_eq!(
            check_learners(&list("enac, cmaes")).unwrap(),
            ["enac", "cmaes"]
        );
        let e = check_learners(&list("enac,sgd")).unwrap_err().to_string();
        assert!(e.contains("\"sgd\"") && e.contains("pgpe"), "{e}");
        assert!(check_learners(&list("ars,ars")).is_err());
        assert!(check_learners(&[]).is_err());
    }

    #[test]
    fn a_curve_holds_each_runs_last_value() {
        let runs = vec![vec![(0.0, 1.0), (10.0, 3.0)], vec![(0.0, 1.0), (5.0, 2.0)]];
        let c = curve(&runs, 10.0);
        assert_eq!(c.mean_std[0], Some((1.0, 0.0)));
        // at x = 6: the first run still at 1, the second at 2
        let i = c.x.iter().position(|&x| x >= 6.0).unwrap();
        assert_eq!(c.mean_std[i].unwrap().0, 1.5);
        assert_eq!(c.mean_std.last().unwrap().unwrap().0, 2.5);
        assert_eq!((c.median[i], c.worst[i]), (Some(1.5), Some(1.0)));
        assert_eq!(c.worst.last().unwrap(), &Some(2.0));
        assert_eq!(curve(&[], 1.0).median[0], None);
        assert_eq!(curve(&[], 1.0).mean_std[0], None);
    }
}
