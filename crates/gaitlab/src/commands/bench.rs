//! `gaitlab bench`: its arguments, turned into a `runs::bench::BenchRequest` (the thesis's
//! walk, `--set`, `--cases`, `--verdicts`, `--task`; docs/simulator.md).

use std::path::PathBuf;

use clap::{ArgGroup, Args};
use hexsim::Integrator;
use runs::bench::BenchRequest;

/// Arguments of `gaitlab bench`.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("of_cases").args(["set", "verdicts", "cases"]).multiple(true)))]
pub struct BenchArgs {
    /// Timed repetitions of each episode (the median and the best are reported), after three
    /// untimed warm-up runs; default 21, and 5 with `--set`.
    #[arg(long)]
    pub repeats: Option<usize>,
    /// Run the benchmark set (docs/simulator.md: 46 gaits, the cliff where the body starts to
    /// touch among them, fourteen at the timing task's fast corner, the main job's final gaits
    /// and the corner experiment's) instead of the thesis walk alone.
    #[arg(long)]
    pub set: bool,
    /// Judge every case of the set from the nominal start and from `--starts` seeded random
    /// starts with RK4 at `--reference-dt` and with the adaptive scheme (at `--tolerance`,
    /// or the default): do the two give the same robust verdicts, the verdicts by which an
    /// experiment's reference check judges a learned gait? Slow: about 11 minutes per random
    /// start of the set on two cores.
    #[arg(long, conflicts_with_all = ["set", "task", "fixed_dt"])]
    pub verdicts: bool,
    /// Random starts of `--verdicts` per case (seeds 0, 1, …), 0..=100.
    #[arg(long, default_value_t = 10)]
    pub starts: u64,
    /// Print the benchmark set's cases, one a line (tab-separated: name, gait, phi_l, phi_t,
    /// ground, seed, friction, tau_f, tau_Delta), and nothing else: what
    /// crates/gaitlab/bench/callgrind-set.sh runs.
    #[arg(long, conflicts_with_all = ["set", "task"])]
    pub cases: bool,
    /// With `--set`, `--verdicts` or `--cases`: only the cases whose name contains this
    /// (e.g. "corner", "cliff", "learned"; `--cases` lists the names).
    #[arg(long, requires = "of_cases")]
    pub only: Option<String>,
    /// Benchmark the adaptive scheme with this tolerance (with and without friction) instead
    /// of the default ones.
    #[arg(long, conflicts_with = "fixed_dt")]
    pub tolerance: Option<f64>,
    /// Benchmark the fixed-step linearly-implicit scheme with this step (s).
    #[arg(long)]
    pub fixed_dt: Option<f64>,
    /// Step of the RK4 reference solution (s); the set's cases at the timing task's fast
    /// corner use a quarter of it.
    #[arg(long, default_value_t = 1e-5)]
    pub reference_dt: f64,
    /// Skip the (slow, a few seconds) RK4 reference and report speed only.
    #[arg(long)]
    pub no_reference: bool,
    /// Time the learning task of this experiment configuration instead: `--episodes`
    /// episodes (seeds 0, 1, …) with its initial angles held, one thread, as the Python
    /// package's benchmark steps them (crates/gaitlab-py/bench/bench_envs.py).
    #[arg(long, conflicts_with = "set")]
    pub task: Option<PathBuf>,
    /// Episodes of `--task`, 1..=100000.
    #[arg(long, default_value_t = 50)]
    pub episodes: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The integrator under test.
fn integrator(args: &BenchArgs) -> Integrator {
    match (args.fixed_dt, args.tolerance) {
        (Some(dt_s), _) => Integrator::LinearlyImplicit { dt_s },
        (None, Some(tolerance)) => Integrator::Adaptive {
            tolerance,
            friction_tolerance: tolerance,
            max_dt_s: hexsim::DEFAULT_MAX_DT_S,
        },
        (None, None) => Integrator::default(),
    }
}

impl BenchArgs {
    /// The request: `--task`, else `--cases`, else `--set`, else `--verdicts`, else the
    /// thesis's walk.
    pub fn request(&self) -> BenchRequest {
        let integrator = integrator(self);
        if let Some(config) = &self.task {
            BenchRequest::Task {
                config: config.clone(),
                episodes: self.episodes,
            }
        } else if self.cases {
            BenchRequest::Cases {
                only: self.only.clone(),
            }
        } else if self.set {
            BenchRequest::Set {
                integrator,
                repeats: self.repeats.unwrap_or(5),
                reference_dt_s: self.reference_dt,
                only: self.only.clone(),
            }
        } else if self.verdicts {
            BenchRequest::Verdicts {
                integrator,
                starts: self.starts,
                reference_dt_s: self.reference_dt,
                only: self.only.clone(),
            }
        } else {
            BenchRequest::Walk {
                integrator,
                repeats: self.repeats.unwrap_or(21),
                reference_dt_s: (!self.no_reference).then_some(self.reference_dt),
            }
        }
    }
}

/// Runs `gaitlab bench`.
pub fn run(args: &BenchArgs) -> anyhow::Result<String> {
    runs::bench::run(&args.request(), args.json)
}
