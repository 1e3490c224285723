//! Reports: figures (SVG) and a self-contained `report.html` drawn from the files a run
//! folder holds, never from live state, so that `gaitlab report DIR` can redraw them at any
//! time (docs/architecture.md).
//!
//! - A `gaitlab simulate --out` folder: the body states, velocity, power, the reference and
//!   actual angle of leg 1 (Figure 4-6), its voltage (Figure 5-12f), the path of its tip over
//!   the ground (Figure 5-12e), and an animation of the robot (play, pause, scrub).
//! - A `gaitlab experiment` folder: mean and standard deviation of the returns per update
//!   (Figure 5-3), every run's returns (Figure 5-4), the best run's policy parameters labelled
//!   by feature (Figure 5-8), and the summary next to the thesis's figures.
//!
//! One module per kind of run ([`runs::RunKind`], recorded in the folder's meta.json): the
//! episode's, the experiment's (with its chosen runs), compare, pareto and landscape; the
//! building blocks are the chart and the HTML.

mod chart;
mod chosen;
mod compare;
mod episode;
mod experiment;
mod html;
mod landscape;
#[cfg(test)]
mod new_kind;
mod pareto;
mod table;

use std::path::Path;

use runs::{Layout, RunFolder, RunKind};

/// Draws (or redraws) the report of a run folder, by the kind of run its meta.json records.
/// Figures are SVG, and also PNG with `png`.
pub fn write_report(dir: &Path, png: bool) -> anyhow::Result<()> {
    let folder = RunFolder::open(dir, Layout::CONFIG)?;
    match folder.kind()? {
        RunKind::Compare => compare::compare_report(&folder, png),
        RunKind::Pareto => pareto::pareto_report(&folder, png),
        RunKind::Experiment => experiment::experiment_report(&folder, png),
        RunKind::Simulate => episode::simulate_report(&folder, png),
        RunKind::Landscape => landscape::landscape_report(&folder, png),
    }
}

/// Draws the report of every folder a request wrote ([`runs::Written::folders`]).
pub fn write_reports(written: &runs::Written, png: bool) -> anyhow::Result<()> {
    written.folders().try_for_each(|dir| write_report(dir, png))
}
