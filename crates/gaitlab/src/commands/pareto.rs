//! `gaitlab pareto`: the velocity–power front, one policy learned per weight of the weighted
//! reward (runs::pareto), then the reports.

use std::path::PathBuf;

use clap::Args;

use crate::commands::shared::FolderArgs;

/// Arguments of `gaitlab pareto`.
#[derive(Debug, Args)]
pub struct ParetoArgs {
    /// Experiment configuration (TOML), e.g. configs/exp1-flat.toml: its task, policy,
    /// learner and landscape; the reward becomes the weighted average with each alpha (its
    /// bounds kept when the configuration's reward is one).
    pub config: PathBuf,
    /// The weights alpha of the velocity, comma-separated, each in [0, 1] and named once.
    #[arg(long, value_delimiter = ',', default_value = "0,0.25,0.5,0.75,1")]
    pub alphas: Vec<f64>,
    /// Independent runs per alpha [experiment.runs].
    #[arg(long)]
    pub runs: Option<usize>,
    #[command(flatten)]
    pub folder: FolderArgs,
}

/// Runs `gaitlab pareto`.
pub fn run(args: &ParetoArgs) -> anyhow::Result<String> {
    let written = runs::pareto::run(&runs::pareto::ParetoRequest {
        config: args.config.clone(),
        alphas: args.alphas.clone(),
        runs: args.runs,
        jobs: args.folder.jobs,
        out: args.folder.out.clone(),
    })?;
    report::write_reports(&written, args.folder.png)?;
    Ok(written.text)
}
