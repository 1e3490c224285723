//! Landscapes (`gaitlab landscape`): the return, velocity, power, cost of transport and body
//! contact of every constant policy on a grid of (φ_l, φ_t), in parallel, and the best
//! feasible point (gaittask::landscape); the report draws the heatmaps from landscape.json.

use std::fmt::Write as _;
use std::path::PathBuf;

use gaittask::experiment::ExperimentConfig;
use gaittask::landscape::{Axis, compute};
use indicatif::{ProgressBar, ProgressStyle};

use crate::Written;
use crate::folder::{Layout, Meta, RunFolder, RunKind, code_version};

/// A landscape to compute.
#[derive(Debug, Clone)]
pub struct LandscapeRequest {
    /// The experiment configuration (TOML) whose task is evaluated.
    pub config: PathBuf,
    /// The grid of the lift-off angle (rad).
    pub phi_l: Axis,
    /// The grid of the touchdown angle (rad).
    pub phi_t: Axis,
    /// Worker threads (default: all cores); results do not depend on it.
    pub jobs: Option<usize>,
    /// Folder for landscape.csv, landscape.json and the heatmaps (default:
    /// runs/<experiment.name>-landscape).
    pub out: Option<PathBuf>,
    /// Refine the best feasible point on a finer grid around it (21 × 21 points, a grid
    /// step either side).
    pub refine: bool,
}

/// Computes the landscape into its folder; the heatmaps are the report's.
pub fn run(args: &LandscapeRequest) -> anyhow::Result<Written> {
    let config = ExperimentConfig::load(&args.config)?;
    config.validate()?;
    let (phi_l, phi_t) = (args.phi_l, args.phi_t);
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
    folder.write_toml(Layout::CONFIG, &config)?;
    folder.write_json(
        Layout::META,
        &Meta {
            command: RunKind::Landscape,
            seed: None,
            code_version: code_version(),
            wall_time_s: None,
            jobs: args.jobs,
            time_split: None,
        },
    )?;
    folder.write_json_compact(Layout::LANDSCAPE, &landscape)?;
    folder.write(Layout::LANDSCAPE_CSV, landscape.csv().as_bytes())?;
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
    Ok(Written {
        folder: dir,
        parts: Vec::new(),
        text: out,
    })
}
