//! Command-line definitions (clap) and dispatch. Each subcommand returns the text it prints,
//! so that it can be tested without a process.

use clap::{ArgAction, CommandFactory, FromArgMatches, Parser, Subcommand};

use crate::commands::{
    bench, compare, config, experiment, gait, landscape, maxplus, pareto, report, simulate,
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
    #[command(
        after_help = "Example:\n  gaitlab gait --gait tetrapod --flight-time 0.6 --double-stance 0.2"
    )]
    Gait(gait::GaitArgs),
    /// Max-plus matrix operations on JSON matrices (rows of numbers, `null` for ε).
    #[command(after_help = "Example:\n  gaitlab maxplus eigen '[[3, 7], [2, 4]]'")]
    Maxplus(maxplus::MaxplusArgs),
    /// Simulate one episode of the hexapod with a constant policy (thesis Sections 4-3, 5-1)
    /// and print its measures; `--out DIR` also writes the trajectory and the configuration.
    #[command(after_help = "Example:\n  gaitlab simulate --phi-l 0.5 --phi-t -0.3 --out runs/walk")]
    Simulate(simulate::SimulateArgs),
    /// Benchmark the simulator on the thesis's walk: real-time factor, steps, and accuracy
    /// against an RK4 reference at a 10 us step.
    #[command(after_help = "Example:\n  gaitlab bench --repeats 5")]
    Bench(bench::BenchArgs),
    /// Run a learning experiment of the thesis (Chapter 5): independent runs of the
    /// configuration's learner in parallel (the main job: Bayesian optimisation), results,
    /// tables, checkpoints and report.html in a run folder; `--resume` continues.
    #[command(after_help = "Example:\n  gaitlab experiment configs/exp1-flat.toml --runs 4")]
    Experiment(experiment::ExperimentArgs),
    /// Run the same experiment with several learners (the same runs, seeds and episode
    /// budget): a table of their final returns, episodes to 50% and 90% of the landscape's
    /// optimum, failed runs and wall time, and their learning curves, in report.html.
    #[command(
        after_help = "Example:\n  gaitlab compare configs/exp1-flat.toml --learners bayes,cmaes --runs 3"
    )]
    Compare(compare::CompareArgs),
    /// The velocity-power trade-off: one policy learned per weight alpha of the weighted
    /// reward, the front (velocity against steady power and cost of transport) over the
    /// landscape's constant policies, in report.html.
    #[command(
        after_help = "Example:\n  gaitlab pareto configs/exp1-weighted.toml --alphas 0,0.5,1 --runs 2"
    )]
    Pareto(pareto::ParetoArgs),
    /// Redraw the figures and report.html of a run folder from its saved results.
    #[command(after_help = "Example:\n  gaitlab report runs/exp1-flat --png")]
    Report(report::ReportArgs),
    /// Evaluate every constant policy (phi_l, phi_t) of a grid on an experiment's task:
    /// return, velocity, power, cost of transport, body contact; heatmaps and the best
    /// feasible point.
    #[command(
        after_help = "Example:\n  gaitlab landscape configs/exp1-flat.toml --phi-l 0:2:21 --phi-t -1.5:0.8:24"
    )]
    Landscape(landscape::LandscapeArgs),
    /// Every configuration field: default, unit, range and the thesis's table it comes from;
    /// with a configuration file, that configuration checked and printed resolved.
    #[command(after_help = "Example:\n  gaitlab config configs/exp1-flat.toml")]
    Config(config::ConfigArgs),
}

/// Help text as a terminal shows it: the doc comments' code quotes (backticks) dropped.
fn plain(text: Option<&clap::builder::StyledStr>) -> Option<String> {
    text.map(|t| t.to_string().replace('`', ""))
}

/// The command line's definition: every argument that takes a value accepts a negative
/// number after a space (`--duration -1` reaches the range check, as `--duration=-1` does),
/// and the help shows no markup.
pub fn command() -> clap::Command {
    let cli = Cli::command();
    let about = plain(cli.get_about());
    let cli = match about {
        Some(a) => cli.about(a),
        None => cli,
    };
    cli.mut_subcommands(|sub| {
        let names: Vec<String> = sub
            .get_arguments()
            .map(|a| a.get_id().to_string())
            .collect();
        let sub = match plain(sub.get_about()) {
            Some(a) => sub.about(a),
            None => sub,
        };
        names.iter().fold(sub, |sub, name| {
            sub.mut_arg(name, |a| {
                let takes_value = matches!(a.get_action(), ArgAction::Set | ArgAction::Append);
                let help = plain(a.get_help());
                let a = a.allow_negative_numbers(takes_value);
                match help {
                    Some(h) => a.help(h),
                    None => a,
                }
            })
        })
    })
}

/// Parses `words` (the program's name first) as the command line does.
pub fn try_parse_from<I, T>(words: I) -> Result<Cli, clap::Error>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    Cli::from_arg_matches(&command().try_get_matches_from(words)?)
}

/// Each subcommand's example, as its help shows it after "Example:".
pub fn examples() -> Vec<(String, String)> {
    command()
        .get_subcommands()
        .filter_map(|sub| {
            let help = sub.get_after_help()?.to_string();
            let example = help.strip_prefix("Example:\n")?.trim().to_string();
            Some((sub.get_name().to_string(), example))
        })
        .collect()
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
        Command::Config(args) => config::run(&args),
    }
}
