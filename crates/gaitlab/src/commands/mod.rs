//! The subcommands of the `gaitlab` binary.

pub mod bench;
pub mod compare;
pub mod config;
pub mod experiment;
pub mod gait;
pub mod landscape;
pub mod maxplus;
pub mod pareto;
pub mod report;
pub mod shared;
pub mod simulate;
