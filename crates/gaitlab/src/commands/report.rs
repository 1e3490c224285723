//! `gaitlab report DIR`: redraws the figures and `report.html` of a run folder.

use std::path::PathBuf;

use clap::Args;

/// Arguments of `gaitlab report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A folder written by `gaitlab experiment` or `gaitlab simulate --out`.
    pub dir: PathBuf,
}

/// Runs `gaitlab report`.
pub fn run(args: &ReportArgs) -> anyhow::Result<String> {
    crate::report::write_report(&args.dir)?;
    Ok(format!(
        "report written to {}\n",
        args.dir.join("report.html").display()
    ))
}
