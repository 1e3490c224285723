//! The flags that the commands writing a folder of experiments share.

use std::path::PathBuf;

use clap::Args;

/// Threads, folder and figure format of `compare`, `pareto` and `landscape`.
#[derive(Debug, Args)]
pub struct FolderArgs {
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Folder (default: runs/<experiment.name>-<command>, e.g. runs/exp1-flat-compare).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the figures as PNG, beside the SVG.
    #[arg(long)]
    pub png: bool,
}
