//! `gaitlab report DIR`: redraws the figures and `report.html` of a run folder.

use std::path::PathBuf;

use clap::Args;

/// Arguments of `gaitlab report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A folder written by `gaitlab experiment`, `compare`, `pareto`, `landscape` or
    /// `simulate --out`.
    pub dir: PathBuf,
    /// Also write every figure as PNG (fonts embedded, no system fonts needed).
    #[arg(long)]
    pub png: bool,
}

/// Runs `gaitlab report`.
pub fn run(args: &ReportArgs) -> anyhow::Result<String> {
    report::write_report(&args.dir, args.png)?;
    Ok(format!(
        "report written to {}\n",
        args.dir.join("report.html").display()
    ))
}
