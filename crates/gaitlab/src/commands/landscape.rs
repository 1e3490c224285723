//! `gaitlab landscape`: every constant policy of a grid of (phi_l, phi_t) on an experiment's
//! task (runs::landscape), then its heatmaps.

use std::path::PathBuf;

use clap::Args;

use crate::commands::shared::FolderArgs;
use gaittask::landscape::Axis;

/// Arguments of `gaitlab landscape`.
#[derive(Debug, Args)]
pub struct LandscapeArgs {
    /// Experiment configuration (TOML) whose task is evaluated, e.g. configs/exp1-flat.toml.
    pub config: PathBuf,
    /// Grid of the lift-off angle, START:END:N (rad; START, END within ±2 pi).
    #[arg(long, default_value = "0:2:41", allow_hyphen_values = true, value_parser = axis("--phi-l"))]
    pub phi_l: Axis,
    /// Grid of the touchdown angle, START:END:N (rad; START, END within ±2 pi).
    #[arg(long, default_value = "-1.5:0.8:47", allow_hyphen_values = true, value_parser = axis("--phi-t"))]
    pub phi_t: Axis,
    #[command(flatten)]
    pub folder: FolderArgs,
    /// Refine the best feasible point on a finer grid around it (21 × 21 points, a grid step
    /// either side): where the optimum lies on the cliff's edge, the coarse grid's best
    /// misses it by more than the learners do.
    #[arg(long)]
    pub refine: bool,
}

/// The parser of a grid flag.
fn axis(flag: &'static str) -> impl Fn(&str) -> Result<Axis, String> + Clone {
    move |text| Axis::parse(flag, text).map_err(|e| format!("{e:#}"))
}

/// Runs `gaitlab landscape`.
pub fn run(args: &LandscapeArgs) -> anyhow::Result<String> {
    let written = runs::landscape::run(&runs::landscape::LandscapeRequest {
        config: args.config.clone(),
        phi_l: args.phi_l,
        phi_t: args.phi_t,
        jobs: args.folder.jobs,
        out: args.folder.out.clone(),
        refine: args.refine,
    })?;
    report::write_reports(&written, args.folder.png)?;
    Ok(written.text)
}
