//! `gaitlab compare`: one experiment, several learners (runs::compare), then the reports.

use std::path::PathBuf;

use clap::Args;

use crate::commands::shared::FolderArgs;

/// Arguments of `gaitlab compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Experiment configuration (TOML), e.g. configs/exp1-flat.toml; each learner runs with
    /// the configuration's settings of its kind (`[learner]` or a `[[learners]]` entry), or
    /// with its defaults (docs/learning.md).
    pub config: PathBuf,
    /// The learners, comma-separated, each once.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "enac,vpg,fd,pgpe,cmaes,ars,bayes",
        value_parser = clap::builder::PossibleValuesParser::new(enac::LEARNER_KINDS)
    )]
    pub learners: Vec<String>,
    /// Independent runs per learner [experiment.runs].
    #[arg(long)]
    pub runs: Option<usize>,
    /// Learner episodes per run, the same for every learner, 1..=10000000
    /// [experiment.episode_budget; default 200].
    #[arg(long)]
    pub budget: Option<usize>,
    #[command(flatten)]
    pub folder: FolderArgs,
}

/// Runs `gaitlab compare`.
pub fn run(args: &CompareArgs) -> anyhow::Result<String> {
    let written = runs::compare::run(&runs::compare::CompareRequest {
        config: args.config.clone(),
        learners: args.learners.clone(),
        runs: args.runs,
        budget: args.budget,
        jobs: args.folder.jobs,
        out: args.folder.out.clone(),
    })?;
    report::write_reports(&written, args.folder.png)?;
    Ok(written.text)
}
