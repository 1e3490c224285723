//! `gaitlab experiment`: the thesis's learning experiments (Chapter 5), runs in parallel.

use std::fmt::Write as _;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use crate::commands::simulate::ControlArgs;
use crate::output::{Layout, Meta, RunFolder, code_version};
use anyhow::{Context, bail};
use clap::Args;
use gaittask::config::{ConfigSource, TerrainConfig};
use gaittask::experiment::{
    ExperimentConfig, REFERENCE_RETURN_TOLERANCE, Results, RunEvent, RunRecord, RunStatus, Targets,
    chosen_runs, record_episode, run_one, summarize,
};
use gaittask::landscape::Landscape;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

/// Arguments of `gaitlab experiment`; flags override the configuration's fields.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// Experiment configuration (TOML), e.g. configs/exp1-flat.toml.
    pub config: PathBuf,
    /// Independent runs [experiment.runs].
    #[arg(long)]
    pub runs: Option<usize>,
    /// Parameter updates per run [experiment.updates]; with --resume, more extends the runs.
    #[arg(long)]
    pub updates: Option<usize>,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Experiment seed [experiment.seed].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run folder (default: runs/<experiment.name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the interrupted experiment in --out (its saved configuration is used).
    #[arg(long)]
    pub resume: bool,
    /// Run another learner of the configuration: its `[[learners]]` entry of this kind (or
    /// the kind's defaults), into runs/<name>-<kind>; one of enac, vpg, fd, pgpe, cmaes, ars, bayes.
    /// A resume names it again.
    #[arg(long)]
    pub learner: Option<String>,
    /// The controller's options over the configuration's; a new experiment's name gains
    /// their names (runs/<name>-monotone-impact). A resume names them again.
    #[command(flatten)]
    pub control: ControlArgs,
    /// Also write every figure of the report as PNG (200 dpi), beside the SVG.
    #[arg(long)]
    pub png: bool,
}

/// Run `r`'s checkpoint, if it has one; a checkpoint of another run or seed is an error.
fn load_checkpoint(
    config: &ExperimentConfig,
    dir: &Path,
    r: usize,
) -> anyhow::Result<Option<RunRecord>> {
    let path = dir.join(Layout::checkpoint(r));
    if !path.exists() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let record: RunRecord =
        serde_json::from_str(&text).with_context(|| format!("checkpoint {}", path.display()))?;
    let seed = config.run_seed(r);
    anyhow::ensure!(
        record.run == r && record.seed == seed,
        "checkpoint {} is of run {} with seed {}, expected run {r} with seed {seed}: it was edited or copied from elsewhere",
        path.display(),
        record.run,
        record.seed
    );
    Ok(Some(record))
}

/// The sections of `given` that differ from `saved` (the configuration a resumed folder
/// holds), the runs, seed and number of updates apart (flags set those, and are checked on
/// their own); the folder's copies of the ground and the landscape
/// count as the files they were copied from when their contents are equal.
fn differing_sections(given: &ExperimentConfig, saved: &ExperimentConfig) -> Vec<String> {
    let table = |c: &ExperimentConfig| {
        let mut c = c.clone();
        (c.experiment.runs, c.experiment.seed, c.experiment.updates) = (0, 0, 0);
        if let TerrainConfig::Profile { file } = &mut c.scenario.terrain {
            *file = PathBuf::from(std::fs::read_to_string(&*file).unwrap_or_default());
        }
        c.experiment.landscape = c.experiment.landscape.map(|l| {
            PathBuf::from(
                Landscape::load(&l)
                    .ok()
                    .and_then(|l| serde_json::to_string(&l).ok())
                    .unwrap_or_default(),
            )
        });
        toml::Table::try_from(c).unwrap_or_default()
    };
    let (a, b) = (table(given), table(saved));
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .cloned()
        .collect()
}

/// The resolved configuration of a new or resumed experiment (the file's, with `overrides`
/// merged in), its folder, and the folder's lock (held while the experiment runs).
pub(crate) fn prepare(
    args: &ExperimentArgs,
    overrides: toml::Table,
) -> anyhow::Result<(ExperimentConfig, RunFolder, File)> {
    let mut config = ExperimentConfig::from_source(
        &ConfigSource::file(&args.config)?.with_overrides(overrides),
    )?;
    if let Some(kind) = &args.learner {
        config = config.with_learner(kind).with_context(|| {
            format!(
                "--learner {kind:?}: expected one of {}",
                enac::LEARNER_KINDS.join(", ")
            )
        })?;
    }
    args.control.apply(&mut config.scenario);
    config.experiment.name.push_str(&args.control.suffix());
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(&config.experiment.name));
    let saved = dir.join(Layout::CONFIG);
    let (folder, lock) = if args.resume {
        if !saved.exists() {
            bail!(
                "--resume: {} has no config.toml; nothing to resume",
                dir.display()
            );
        }
        let folder = RunFolder::open(&dir, Layout::CONFIG)?;
        let lock = folder.lock()?;
        let previous = ExperimentConfig::load(&saved)?;
        if let Some(seed) = args.seed
            && seed != previous.experiment.seed
        {
            bail!(
                "--seed {seed} differs from the resumed experiment's seed {}",
                previous.experiment.seed
            );
        }
        if let Some(runs) = args.runs
            && runs != previous.experiment.runs
        {
            bail!(
                "--runs {runs} differs from the resumed experiment's {} runs",
                previous.experiment.runs
            );
        }
        let differ = differing_sections(&config, &previous);
        if !differ.is_empty() {
            bail!(
                "--resume: {} differs from the experiment in {} (in [{}]); resume with its own configuration, {}, or start a new --out",
                args.config.display(),
                dir.display(),
                differ.join("], ["),
                saved.display()
            );
        }
        if let Some(v) = args.updates
            && v < previous.experiment.updates
        {
            bail!(
                "--updates {v} is fewer than the {} the experiment in {} runs to: a resume can only extend it",
                previous.experiment.updates,
                dir.display()
            );
        }
        config = previous;
        (folder, lock)
    } else {
        if saved.exists() {
            bail!(
                "{} already holds an experiment: use --resume to continue it, or another --out",
                dir.display()
            );
        }
        if let Some(v) = args.runs {
            config.experiment.runs = v;
        }
        if let Some(v) = args.seed {
            config.experiment.seed = v;
        }
        if let Some(v) = args.updates {
            config.experiment.updates = v;
        }
        config.validate()?;
        let folder = RunFolder::create_new(&dir)?;
        let lock = folder.lock()?;
        (folder, lock)
    };
    if let Some(v) = args.updates {
        config.experiment.updates = v;
    }
    config.validate()?;
    set_up(&config, &folder, !args.resume)?;
    Ok((config, folder, lock))
}

/// Makes `folder` stand alone for `config`: the checkpoints' folder, the ground profile and
/// (with `copy_landscape`) the landscape copied into it, and its config.toml naming the
/// copies.
pub(crate) fn set_up(
    config: &ExperimentConfig,
    folder: &RunFolder,
    copy_landscape: bool,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(folder.path().join(Layout::CHECKPOINTS))?;
    let mut saved = config.clone();
    folder.keep_terrain(&mut saved.scenario.terrain)?;
    if let Some(path) = &config.experiment.landscape
        && copy_landscape
    {
        folder.write_json_compact(Layout::LANDSCAPE, &Landscape::load(path)?)?;
    }
    if config.experiment.landscape.is_some() {
        saved.experiment.landscape = Some(PathBuf::from(Layout::LANDSCAPE));
    }
    folder.write_toml(Layout::CONFIG, &saved)?;
    Ok(())
}

/// The name of a run's status in tables and logs.
fn status_name(status: &RunStatus) -> &'static str {
    match status {
        RunStatus::Valid => "valid",
        RunStatus::Discarded { .. } => "discarded",
        RunStatus::Failed { .. } => "failed",
        RunStatus::InProgress => "in_progress",
    }
}

/// Runs all runs of an experiment in parallel; returns the records in run order.
pub fn run_experiment(
    config: &ExperimentConfig,
    folder: &RunFolder,
    jobs: Option<usize>,
    progress: &ProgressBar,
) -> anyhow::Result<Vec<RunRecord>> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(j) = jobs {
        pool = pool.num_threads(j);
    }
    let pool = pool.build().context("thread pool")?;
    let dir = folder.path().to_path_buf();
    let episodes = Mutex::new(0usize);
    pool.install(|| {
        (0..config.experiment.runs)
            .into_par_iter()
            .map(|r| {
                let checkpoint = load_checkpoint(config, &dir, r)?;
                let step = |u: &gaittask::experiment::UpdateSummary| match config.experiment.episode_budget {
                    Some(_) => u.episodes as u64,
                    None => 1,
                };
                if let Some(c) = &checkpoint {
                    progress.inc(c.updates.iter().map(step).sum());
                }
                let mut written: anyhow::Result<()> = Ok(());
                let record = run_one(config, r, checkpoint, |event| match event {
                    RunEvent::ReferenceCheck { episodes } => {
                        let text = format!(
                            "run {r}: reference check, {episodes} episodes with the reference integrator"
                        );
                        match progress.is_hidden() {
                            true => eprintln!("{text}"),
                            false => progress.set_message(text),
                        }
                    }
                    RunEvent::Checkpoint(rec) => {
                        let json = serde_json::to_string(rec).expect("serializable");
                        if let Err(e) = folder.write(&Layout::checkpoint(r), json.as_bytes()) {
                            written = Err(e);
                        }
                        if let Some(u) = rec.updates.last()
                            && matches!(rec.status, RunStatus::InProgress)
                        {
                            let mut n = episodes.lock().expect("not poisoned");
                            *n += u.episodes;
                            progress.inc(step(u));
                            progress.set_message(format!(
                                "{} episodes, run {r} update {}: mean return {:.4}",
                                *n,
                                u.update + 1,
                                u.mean_return
                            ));
                        } else if progress.is_hidden() {
                            // not a terminal (a log, CI): a line per finished run instead of the bar
                            eprintln!(
                                "run {r} finished ({}): {} updates, {} episodes, deterministic return {:.4}",
                                status_name(&rec.status),
                                rec.updates.len(),
                                rec.episodes(),
                                rec.updates.last().map_or(f64::NAN, |u| u.deterministic_return)
                            );
                        }
                    }
                })?;
                written?;
                Ok(record)
            })
            .collect()
    })
}

/// Runs `gaitlab experiment`.
pub fn run(args: &ExperimentArgs) -> anyhow::Result<String> {
    run_with(args, toml::Table::new()).map(|(text, _)| text)
}

/// Runs `gaitlab experiment` on the configuration with `overrides` merged in; what it
/// prints, and the run folder.
pub(crate) fn run_with(
    args: &ExperimentArgs,
    overrides: toml::Table,
) -> anyhow::Result<(String, PathBuf)> {
    if let Some(j) = args.jobs {
        anyhow::ensure!(
            (1..=256).contains(&j),
            "--jobs {j}: expected 1..=256 threads"
        );
    }
    let (config, folder, _lock) = prepare(args, overrides)?;
    let (results, wall) = execute(&config, &folder, args.jobs, args.png)?;
    let text = summary_text(&config, &folder, &results, wall)?;
    Ok((text, folder.path().to_path_buf()))
}

/// Runs the experiment `config` in the folder set up for it (or continues it from its
/// checkpoints), with a progress bar; writes results, tables, meta.json, the chosen runs'
/// episodes and then the report (PNG figures too with `png`). Returns the results and the
/// wall time (s).
pub(crate) fn execute(
    config: &ExperimentConfig,
    folder: &RunFolder,
    jobs: Option<usize>,
    png: bool,
) -> anyhow::Result<(Results, f64)> {
    // with an episode budget the bar counts the learner's episodes (the updates a budget
    // allows depend on the learner): as many as the updates allow, the budget at most
    let (per_run, unit) = match config.experiment.episode_budget {
        Some(_) => (config.learner_episodes_per_run(), "learner episodes"),
        None => (config.experiment.updates, "updates"),
    };
    let progress = ProgressBar::new((config.experiment.runs * per_run) as u64);
    progress.set_style(
        ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:30}}] {{pos}}/{{len}} {unit}, ETA {{eta}} | {{msg}}"
        ))
        .expect("valid template")
        .progress_chars("=> "),
    );
    let (episodes, simulated_s) = config.work();
    eprintln!(
        "experiment {}: {} runs x {} updates, at most {episodes:.0} episodes with the evaluations ({:.1} simulated hours){}",
        config.experiment.name,
        config.experiment.runs,
        config.experiment.updates,
        simulated_s / 3600.0,
        match config.experiment.reference_check {
            true => ", then each run's reference check",
            false => "",
        }
    );
    let started = Instant::now();
    let records = run_experiment(config, folder, jobs, &progress)?;
    progress.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let jobs = jobs.unwrap_or_else(rayon::current_num_threads);
    let results = write_results(config, folder, records, wall, jobs)?;
    eprintln!("experiment {}: writing the report", config.experiment.name);
    crate::report::write_report(folder.path(), png)?;
    Ok((results, wall))
}

/// Writes what an experiment's finished runs `records` (in run order) leave in its folder:
/// results, tables, meta.json (`wall` s on `jobs` workers) and the chosen runs' episodes: all
/// that the report is drawn from (the caller writes it).
pub(crate) fn write_results(
    config: &ExperimentConfig,
    folder: &RunFolder,
    records: Vec<RunRecord>,
    wall: f64,
    jobs: usize,
) -> anyhow::Result<Results> {
    let landscape = config
        .experiment
        .landscape
        .as_ref()
        .map(|_| Landscape::load(&folder.path().join(Layout::LANDSCAPE)))
        .transpose()?;
    let summary = summarize(
        &records,
        Targets {
            thesis_final_return: config.thesis.get("final_mean_return").copied(),
            landscape_best_return: landscape
                .as_ref()
                .and_then(|l| l.best.as_ref())
                .and_then(|b| b.average_return),
        },
    );
    let results = Results {
        experiment: config.experiment.name.clone(),
        summary,
        thesis: config.thesis.clone(),
        runs: records,
    };
    folder.write_json(Layout::RESULTS, &results)?;
    let (summary, records) = (&results.summary, &results.runs);
    let mut returns = String::from(
        "run,status,update,mean_return,deterministic_return,deterministic_velocity,episodes,angle_deg,converged\n",
    );
    for r in records {
        let status = status_name(&r.status);
        for u in &r.updates {
            writeln!(
                returns,
                "{},{status},{},{:.6},{:.6},{:.6},{},{},{}",
                r.run,
                u.update,
                u.mean_return,
                u.deterministic_return,
                u.deterministic_velocity,
                u.episodes,
                u.angle_deg.map_or(String::new(), |a| format!("{a:.3}")),
                u.converged
            )?;
        }
    }
    folder.write(Layout::RETURNS, returns.as_bytes())?;
    let mut table = String::from("update,mean_return,std_return,mean_deterministic_return\n");
    for (u, ((m, s), d)) in summary
        .mean_return
        .iter()
        .zip(&summary.std_return)
        .zip(&summary.mean_deterministic_return)
        .enumerate()
    {
        writeln!(table, "{u},{m:.6},{s:.6},{d:.6}")?;
    }
    folder.write(Layout::SUMMARY_CSV, table.as_bytes())?;
    folder.write_json(
        Layout::META,
        &Meta {
            command: "experiment",
            seed: Some(config.experiment.seed),
            code_version: code_version(),
            wall_time_s: Some(wall),
            jobs: Some(jobs),
        },
    )?;
    std::fs::create_dir_all(folder.path().join(Layout::EPISODES))?;
    for r in chosen_runs(records, summary) {
        let record = &records[r];
        let mut policy = config.initial_policy()?;
        for (when, params) in [("before", None), ("after", Some(&record.policy))] {
            if let Some(p) = params {
                policy
                    .set_params(p)
                    .map_err(|e| anyhow::anyhow!("run {r}: {e}"))?;
            }
            let (trajectory, samples) = record_episode(config, &policy)?;
            folder.write(
                &Layout::episode(r, when, "trajectory"),
                trajectory.as_bytes(),
            )?;
            folder.write(&Layout::episode(r, when, "samples"), samples.as_bytes())?;
        }
    }
    Ok(results)
}

/// What `gaitlab experiment` prints: the summary next to the thesis's figures.
pub(crate) fn summary_text(
    config: &ExperimentConfig,
    folder: &RunFolder,
    results: &Results,
    wall: f64,
) -> anyhow::Result<String> {
    let mut out = String::new();
    let s = &results.summary;
    let number = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{x:.4}"));
    let percent = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{:+.1}%", 100.0 * x));
    writeln!(
        out,
        "experiment {} in {}: {} runs x {} updates, {:.0} s",
        config.experiment.name,
        folder.path().display(),
        s.runs,
        config.experiment.updates,
        wall
    )?;
    writeln!(
        out,
        "runs               {} valid, {} discarded (phi_t >= phi_l), {} failed",
        s.valid, s.discarded, s.failed
    )?;
    let thesis = |k: &str| {
        config.thesis.get(k).map_or(String::new(), |v| {
            if k.contains("improvement") {
                format!("   (thesis: {:+.0}%)", 100.0 * v)
            } else {
                format!("   (thesis: {v})")
            }
        })
    };
    writeln!(
        out,
        "initial return     {} (deterministic; velocity {} m/s){}",
        number(s.initial_return),
        number(s.initial_velocity),
        thesis("initial_return")
    )?;
    if let (Some(first), Some(last)) = (s.mean_return.first(), s.mean_return.last()) {
        writeln!(
            out,
            "mean return        {first:.4} after update 1 -> {last:.4} after update {}{}",
            s.mean_return.len(),
            thesis("final_mean_return")
        )?;
    }
    writeln!(
        out,
        "mean improvement   {}{}",
        percent(s.mean_improvement),
        thesis("mean_improvement")
    )?;
    writeln!(
        out,
        "best run           {}{}",
        s.best_run.map_or("n/a (no valid run)".into(), |r| format!(
            "{} (run {r})",
            percent(s.best_improvement)
        )),
        thesis("best_improvement")
    )?;
    writeln!(
        out,
        "deterministic      {} -> {} ({}), the policy itself from the nominal start",
        number(s.initial_return),
        number(s.final_deterministic_return),
        percent(s.deterministic_improvement)
    )?;
    if let (Some(best), Some(f)) = (s.landscape_best_return, s.fraction_of_optimum) {
        writeln!(
            out,
            "landscape optimum  {best:.4} (best feasible constant policy); the runs reach {:.1}% of it",
            100.0 * f
        )?;
    }
    share_lines(&mut out, s)?;
    if let (Some(a), Some(b)) = (s.initial_cost_of_transport, s.final_cost_of_transport) {
        writeln!(
            out,
            "steady gait        cost of transport {a:.3} -> {b:.3}, velocity {} -> {} m/s, steady power {} -> {} W",
            number(s.initial_velocity),
            number(s.final_velocity),
            s.initial_steady_power
                .map_or("n/a".into(), |p| format!("{p:.1}")),
            s.final_steady_power
                .map_or("n/a".into(), |p| format!("{p:.1}"))
        )?;
    }
    writeln!(
        out,
        "episodes per run   {:.0}{}",
        s.episodes_per_run,
        thesis("episodes_per_run")
    )?;
    if let Some(goal) = config.thesis.get("final_mean_return") {
        match s.episodes_to_thesis_final {
            Some(e) => writeln!(
                out,
                "thesis's final     {goal} passed after {e:.0} episodes on average ({} of {} valid runs)",
                s.runs_reaching_thesis_final, s.valid
            )?,
            None => writeln!(out, "thesis's final     {goal} not reached by any run")?,
        }
    }
    if s.rejected_steps > 0 {
        writeln!(
            out,
            "safeguard          {} steps rejected and retried shorter",
            s.rejected_steps
        )?;
    }
    if s.reference_checked > 0 {
        let integrator = s
            .reference_integrator
            .map_or_else(|| "the reference".into(), integrator_name);
        writeln!(
            out,
            "reference check    {} of {} final policies hold with {integrator} from the nominal start (return within {:.0}%, no body contact; largest return error {:.3}%)",
            s.reference_agreeing,
            s.reference_checked,
            100.0 * REFERENCE_RETURN_TOLERANCE,
            100.0 * s.max_reference_return_error.unwrap_or(0.0)
        )?;
        if s.reference_starts > 0 {
            writeln!(
                out,
                "                   {} of {} hold from it and from each of {} random starts ({} of the {} starts judged with {integrator}, the others by the experiment's integrator, the body {:.1} mm or more clear); least body clearance {}, return spread over the starts up to {:.2}%",
                s.reference_robust,
                s.reference_checked,
                s.reference_starts,
                s.reference_judged_starts,
                s.reference_starts * s.reference_checked,
                1e3 * config.experiment.reference_band_m,
                s.min_reference_clearance_m
                    .map_or("n/a".into(), |c| format!("{:.1} mm", 1e3 * c)),
                100.0 * s.max_reference_return_spread.unwrap_or(0.0)
            )?;
        }
    }
    writeln!(
        out,
        "report             {}",
        folder.path().join(Layout::REPORT).display()
    )?;
    Ok(out)
}

/// The median and worst run's share of the optimum, and the episodes to 90/95/99% of it.
fn share_lines(out: &mut String, s: &gaittask::experiment::Summary) -> std::fmt::Result {
    if let (Some(m), Some(w), Some(run)) = (
        s.median_fraction_of_optimum,
        s.worst_fraction_of_optimum,
        s.worst_run,
    ) {
        writeln!(
            out,
            "median, worst run  {:.1}%, {:.1}% (run {run}) of the optimum",
            100.0 * m,
            100.0 * w
        )?;
    }
    if !s.episodes_to_share.is_empty() {
        let shares: Vec<String> = s
            .episodes_to_share
            .iter()
            .map(|r| format!("{:.0}%: {}", 100.0 * r.share, r.text(s.valid)))
            .collect();
        writeln!(
            out,
            "episodes to share  {} (median episodes, runs reaching it)",
            shares.join(", ")
        )?;
    }
    Ok(())
}

/// An integrator as the summary names it: "RK4 at 10 us", "the adaptive scheme at 1.5e-5".
fn integrator_name(i: hexsim::Integrator) -> String {
    match i {
        hexsim::Integrator::Rk4 { dt_s } => {
            format!("RK4 at {:.3} us", 1e6 * dt_s).replace(".000 us", " us")
        }
        hexsim::Integrator::LinearlyImplicit { dt_s } => {
            format!("the linearly-implicit step of {:.3} ms", 1e3 * dt_s)
        }
        hexsim::Integrator::Adaptive { tolerance, .. } => {
            format!("the adaptive scheme at tolerance {tolerance:e}")
        }
    }
}
