//! Command-line definitions (clap) and dispatch. Each subcommand returns the text it prints,
//! so that it can be tested without a process.

use clap::{Parser, Subcommand};

use crate::commands::{
    bench, compare, experiment, gait, landscape, maxplus, pareto, report, simulate,
};

/// Learn optimal gait parameters for a legged robot (Knobel, TU Delft, 2011).
#[derive(Debug, Parser)]
#[command(name = "gaitlab", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    /// The command to run.
    pub command: Command,
}

#[derive(Debug, Subcommand)]
/// gaitlab's commands.
pub enum Command {
    /// Schedule a gait with the Switching Max-Plus-linear model (thesis Section 2-2-2):
    /// ground time, cycle time, gait matrix, steady state and the next cycles of events.
    Gait(gait::GaitArgs),
    /// Max-plus matrix operations on JSON matrices (rows of numbers, `null` for ε).
    Maxplus(maxplus::MaxplusArgs),
    /// Simulate one episode of the hexapod with a constant policy (thesis Sections 4-3, 5-1)
    /// and print its measures; `--out DIR` also writes the trajectory and the configuration.
    Simulate(simulate::SimulateArgs),
    /// Benchmark the simulator on the thesis's walk: real-time factor, steps, and accuracy
    /// against an RK4 reference at a 10 us step.
    Bench(bench::BenchArgs),
    /// Run a learning experiment of the thesis (Chapter 5): independent eNAC runs in
    /// parallel, results, tables and checkpoints in a run folder; `--resume` continues.
    Experiment(experiment::ExperimentArgs),
    /// Run the same experiment with several learners (the same runs, seeds and episode
    /// budget): a table of their final returns, episodes to 50% and 90% of the landscape's
    /// optimum, failed runs and wall time, and their learning curves, in report.html.
    Compare(compare::CompareArgs),
    /// The velocity-power trade-off: one policy learned per weight alpha of the weighted
    /// reward, the front (velocity against steady power and cost of transport) over the
    /// landscape's constant policies, in report.html.
    Pareto(pareto::ParetoArgs),
    /// Redraw the figures and report.html of a run folder from its saved results.
    Report(report::ReportArgs),
    /// Evaluate every constant policy (phi_l, phi_t) of a grid on an experiment's task:
    /// return, velocity, power, cost of transport, body contact; heatmaps and the best
    /// feasible point.
    Landscape(landscape::LandscapeArgs),
}

/// Runs a parsed command line and returns what it prints.
pub fn run(cli: Cli) -> anyhow::Result<String> {
    match cli.command {
        Command::Gait(args) => gait::run(&args),
        Command::Maxplus(args) => maxplus::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Experiment(args) => experiment::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Pareto(args) => pareto::run(&args),
        Command::Report(args) => report::run(&args),
        Command::Landscape(args) => landscape::run(&args),
    }
}
