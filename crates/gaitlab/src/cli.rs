//! Command-line definitions (clap) and dispatch. Each subcommand returns the text it prints,
//! so that it can be tested without a process.

use clap::{Parser, Subcommand};

use crate::commands::{gait, maxplus};

/// Learn optimal gait parameters for a legged robot (Knobel, TU Delft, 2011).
#[derive(Debug, Parser)]
#[command(name = "gaitlab", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Schedule a gait with the Switching Max-Plus-linear model (thesis Section 2-2-2):
    /// ground time, cycle time, gait matrix, steady state and the next cycles of events.
    Gait(gait::GaitArgs),
    /// Max-plus matrix operations on JSON matrices (rows of numbers, `null` for ε).
    Maxplus(maxplus::MaxplusArgs),
}

/// Runs a parsed command line and returns what it prints.
pub fn run(cli: Cli) -> anyhow::Result<String> {
    match cli.command {
        Command::Gait(args) => gait::run(&args),
        Command::Maxplus(args) => maxplus::run(&args),
    }
}
