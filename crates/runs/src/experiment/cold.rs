//! A warm-started experiment's cold counterpart (`[experiment.warm_start] against_cold`):
//! the same runs, seeds and budget without the prior, in the folder's `cold/` (continued from
//! its checkpoints on a resume), and the two side by side in the summary.

use std::fmt::Write as _;
use std::path::PathBuf;

use gaittask::experiment::{ExperimentConfig, Results, Summary};

use super::summary::shares_text;
use super::{execute, set_up};
use crate::folder::{Layout, RunFolder};

/// Runs (or continues) the cold counterpart of the warm-started `config` in `folder`'s
/// `cold/`; its results and folder.
pub(super) fn run_cold(
    config: &ExperimentConfig,
    folder: &RunFolder,
    jobs: Option<usize>,
) -> anyhow::Result<(Results, PathBuf)> {
    let mut cold = config.clone();
    cold.experiment.warm_start = None;
    cold.experiment.name.push_str("-cold");
    let dir = folder.path().join(Layout::COLD);
    let sub = match dir.join(Layout::CONFIG).exists() {
        true => RunFolder::open(&dir, Layout::CONFIG)?,
        false => RunFolder::create_new(&dir)?,
    };
    let _lock = sub.lock()?;
    set_up(&cold, &sub, true)?;
    eprintln!(
        "the same experiment cold, without the prior, into {}:",
        dir.display()
    );
    let (results, _) = execute(&cold, &sub, jobs)?;
    Ok((results, dir))
}

/// The warm and the cold start side by side: the final deterministic return, and where the
/// experiment has an optimum the episodes to 90/95/99% of it, the median and the worst run.
pub(super) fn comparison_text(warm: &Summary, cold: &Summary) -> anyhow::Result<String> {
    let mut out = String::new();
    let line = |s: &Summary| {
        let of = |f: Option<f64>| f.map_or("n/a".into(), |f| format!("{:.1}%", 100.0 * f));
        let end = s
            .final_deterministic_return
            .map_or("n/a".into(), |r| format!("{r:.4}"));
        match s.episodes_to_share.is_empty() {
            true => format!("deterministic return {end}"),
            false => format!(
                "deterministic return {end}; episodes to {}; median {}, worst run {} of the optimum",
                shares_text(s),
                of(s.median_fraction_of_optimum),
                of(s.worst_fraction_of_optimum)
            ),
        }
    };
    writeln!(out, "warm start         {}", line(warm))?;
    writeln!(
        out,
        "cold start         {} ({}/, the same runs without the prior)",
        line(cold),
        Layout::COLD
    )?;
    Ok(out)
}
