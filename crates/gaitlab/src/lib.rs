//! gaitlab: learning optimal gait parameters for the hexapod Zebro (Knobel 2011), and the
//! command line that runs it. The library crates underneath are `maxplus` (max-plus
//! algebra), `gait` (the Switching Max-Plus-linear gait scheduler), `hexsim` (the robot) and
//! `enac` (the learner); this crate ties them into experiments and the `gaitlab` binary.

pub mod cli;
pub mod commands;
pub mod config;
pub mod controller;
pub mod episode;
pub mod experiment;
pub mod landscape;
pub mod output;
pub mod report;
pub mod task;
