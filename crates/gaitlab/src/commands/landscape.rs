//! `gaitlab landscape`: the return, velocity, power, cost of transport and body contact of
//! every constant policy on a grid of (φ_l, φ_t), in parallel, with heatmaps and the best
//! feasible point (gaittask::landscape).

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::output::{Layout, Meta, RunFolder, code_version};
use crate::report::landscape::{MEASURES, save};
use gaittask::experiment::ExperimentConfig;
use gaittask::landscape::{Axis, compute};

/// Arguments of `gaitlab landscape`.
#[derive(Debug, Args)]
pub struct LandscapeArgs {
    /// Experiment configuration (TOML) whose task is evaluated, e.g. configs/exp1-flat.toml.
    pub config: PathBuf,
    /// Grid of the lift-off angle, START:END:N (rad).
    #[arg(long, default_value = "0:2:41", allow_hyphen_values = true)]
    pub phi_l: String,
    /// Grid of the touchdown angle, START:END:N (rad).
    #[arg(long, default_value = "-1.5:0.8:47", allow_hyphen_values = true)]
    pub phi_t: String,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Folder for landscape.csv, landscape.json and the heatmaps (default:
    /// runs/<experiment.name>-landscape).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the heatmaps as PNG.
    #[arg(long)]
    pub png: bool,
    /// Refine the best feasible point on a finer grid around it (21 × 21 points, a grid step
    /// either side): where the optimum lies on the cliff's edge, the coarse grid's best
    /// misses it by more than the learners do.
    #[arg(long)]
    pub refine: bool,
}

/// Runs `gaitlab landscape`.
pub fn run(args: &LandscapeArgs) -> anyhow::Result<String> {
    let config = ExperimentConfig::load(&args.config)?;
    config.validate()?;
    let phi_l = Axis::parse("--phi-l", &args.phi_l)?;
    let phi_t = Axis::parse("--phi-t", &args.phi_t)?;
    let dir = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("runs").join(format!("{}-landscape", config.experiment.name))
    });
    RunFolder::ensure_new(&dir)?;
    let refined = if args.refine {
        gaittask::landscape::REFINEMENT_POINTS.pow(2)
    } else {
        0
    };
    let progress = ProgressBar::new((phi_l.n * phi_t.n + refined) as u64);
    progress.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} policies, ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    let landscape = compute(&config, (phi_l, phi_t), (args.jobs, args.refine), &|| {
        progress.inc(1)
    })?;
    progress.finish_and_clear();
    let folder = RunFolder::create_new(&dir)?;
    let mut saved = config.clone();
    folder.keep_terrain(&mut saved.scenario.terrain)?;
    folder.write_toml(Layout::CONFIG, &saved)?;
    folder.write_json(
        Layout::META,
        &Meta {
            command: "landscape",
            seed: None,
            code_version: code_version(),
            wall_time_s: None,
            jobs: args.jobs,
        },
    )?;
    folder.write_json_compact(Layout::LANDSCAPE, &landscape)?;
    folder.write("landscape.csv", landscape.csv().as_bytes())?;
    for m in &MEASURES {
        save(&folder, &landscape, m, &[], args.png)?;
    }
    let mut out = String::new();
    let failed = landscape
        .points
        .iter()
        .filter(|p| p.error.is_some())
        .count();
    let touched = landscape.points.iter().filter(|p| p.body_touched).count();
    writeln!(
        out,
        "landscape of {} constant policies (phi_l {}..{}, phi_t {}..{}): {} with body contact, {} failed",
        landscape.points.len(),
        phi_l.start,
        phi_l.end,
        phi_t.start,
        phi_t.end,
        touched,
        failed
    )?;
    match &landscape.best {
        Some(b) => writeln!(
            out,
            "best feasible      phi_l {:.3}, phi_t {:.3}: return {:.4}, velocity {:.4} m/s, cost of transport {}",
            b.phi_l,
            b.phi_t,
            b.average_return.unwrap_or(f64::NAN),
            b.mean_velocity.unwrap_or(f64::NAN),
            b.cost_of_transport
                .map_or("n/a".into(), |c| format!("{c:.3}"))
        )?,
        None => writeln!(
            out,
            "best feasible      none: every policy touched or failed"
        )?,
    }
    writeln!(out, "written to         {}", dir.display())?;
    Ok(out)
}
