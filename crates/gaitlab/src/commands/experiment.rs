//! `gaitlab experiment`: the thesis's learning experiments (Chapter 5), runs in parallel
//! (runs::experiment), then the report.

use std::path::PathBuf;

use clap::Args;

use crate::commands::simulate::ControlArgs;

/// Arguments of `gaitlab experiment`; flags override the configuration's fields.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// Experiment configuration (TOML), e.g. configs/exp1-flat.toml (`gaitlab config CONFIG`
    /// checks it and prints it with every default filled in).
    pub config: PathBuf,
    /// Independent runs [experiment.runs].
    #[arg(long)]
    pub runs: Option<usize>,
    /// Parameter updates per run [experiment.updates]; with --resume, more extends the runs.
    #[arg(long)]
    pub updates: Option<usize>,
    /// Worker threads, 1..=256 (default: all cores); results do not depend on it.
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
    /// the kind's defaults), into runs/<name>-<kind>. A resume names it again.
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(enac::LEARNER_KINDS))]
    pub learner: Option<String>,
    /// The controller's options over the configuration's; a new experiment's name gains
    /// their names (runs/<name>-monotone-impact). A resume names them again.
    #[command(flatten)]
    pub control: ControlArgs,
    /// Also write every figure of the report as PNG, beside the SVG.
    #[arg(long)]
    pub png: bool,
}

impl ExperimentArgs {
    /// The request the flags make.
    fn request(&self) -> runs::experiment::ExperimentRequest {
        runs::experiment::ExperimentRequest {
            config: self.config.clone(),
            overrides: toml::Table::new(),
            runs: self.runs,
            updates: self.updates,
            jobs: self.jobs,
            seed: self.seed,
            out: self.out.clone(),
            resume: self.resume,
            learner: self.learner.clone(),
            control: self.control.control(),
        }
    }
}

/// Runs `gaitlab experiment`.
pub fn run(args: &ExperimentArgs) -> anyhow::Result<String> {
    let written = runs::experiment::run(&args.request())?;
    eprintln!("writing the report");
    report::write_reports(&written, args.png)?;
    Ok(written.text)
}
