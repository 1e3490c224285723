//! What an experiment leaves in its folder after its runs: results.json, the returns and
//! summary tables, meta.json and the chosen runs' recorded episodes (the report is drawn
//! from them by its caller).

use std::fmt::Write as _;

use gaittask::experiment::{
    ExperimentConfig, Results, RunRecord, Summary, Targets, chosen_runs, record_episode, summarize,
};
use gaittask::landscape::Landscape;

use super::{Elapsed, status_name};
use crate::folder::{Layout, Meta, Recorded, RunFolder, RunKind, When, code_version};

/// Writes what an experiment's finished runs `records` (in run order) leave in its folder:
/// results, tables, meta.json (with how long the runs took) and the chosen runs' episodes:
/// all that the report is drawn from (the caller writes it).
pub fn write_results(
    config: &ExperimentConfig,
    folder: &RunFolder,
    records: Vec<RunRecord>,
    elapsed: &Elapsed,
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
            thesis_final_return: config.thesis.final_mean_return,
            landscape_best_return: landscape
                .as_ref()
                .and_then(|l| l.best.as_ref())
                .and_then(|b| b.average_return)
                .or(config.experiment.best_return),
        },
    );
    let results = Results {
        experiment: config.experiment.name.clone(),
        summary,
        thesis: config.thesis,
        runs: records,
    };
    folder.write_json(Layout::RESULTS, &results)?;
    let (summary, records) = (&results.summary, &results.runs);
    folder.write(Layout::RETURNS, returns_table(records)?.as_bytes())?;
    folder.write(Layout::SUMMARY_CSV, summary_table(summary)?.as_bytes())?;
    folder.write_json(
        Layout::META,
        &Meta {
            command: RunKind::Experiment,
            seed: Some(config.experiment.seed),
            code_version: code_version(),
            wall_time_s: Some(elapsed.wall_s),
            jobs: Some(elapsed.jobs),
            time_split: elapsed.split,
        },
    )?;
    write_chosen_episodes(config, folder, records, summary)?;
    Ok(results)
}

/// returns.csv: every update of every run; updates count from 1, as the printed summary does
/// (results.json's `update` is the index, from 0).
fn returns_table(records: &[RunRecord]) -> anyhow::Result<String> {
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
                u.update + 1,
                u.mean_return,
                u.deterministic_return,
                u.deterministic_velocity,
                u.episodes,
                u.angle_deg.map_or(String::new(), |a| format!("{a:.3}")),
                u.converged
            )?;
        }
    }
    Ok(returns)
}

/// summary.csv: the runs' mean return (and its spread) and mean deterministic return after
/// each update, counted from 1.
fn summary_table(summary: &Summary) -> anyhow::Result<String> {
    let mut table = String::from("update,mean_return,std_return,mean_deterministic_return\n");
    for (u, ((m, s), d)) in summary
        .mean_return
        .iter()
        .zip(&summary.std_return)
        .zip(&summary.mean_deterministic_return)
        .enumerate()
    {
        writeln!(table, "{},{m:.6},{s:.6},{d:.6}", u + 1)?;
    }
    Ok(table)
}

/// The chosen runs' episodes (`chosen_runs`), recorded before and after learning, for the
/// report's figures.
fn write_chosen_episodes(
    config: &ExperimentConfig,
    folder: &RunFolder,
    records: &[RunRecord],
    summary: &Summary,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(folder.path().join(Layout::EPISODES))?;
    for r in chosen_runs(records, summary) {
        let record = &records[r];
        let mut policy = config.initial_policy()?;
        for (when, params) in [(When::Before, None), (When::After, Some(&record.policy))] {
            if let Some(p) = params {
                policy
                    .set_params(p)
                    .map_err(|e| anyhow::anyhow!("run {r}: {e}"))?;
            }
            let (trajectory, samples) = record_episode(config, &policy)?;
            folder.write(
                &Layout::episode(r, when, Recorded::Trajectory),
                trajectory.as_bytes(),
            )?;
            folder.write(
                &Layout::episode(r, when, Recorded::Samples),
                samples.as_bytes(),
            )?;
        }
    }
    Ok(())
}
