//! gaitlab: the command line of the gait-learning project (Knobel 2011): clap arguments
//! turned into the typed requests of the `runs` crate, whose folders the `report` crate
//! draws, and the text printed. The task itself — scenario, controller, episodes, rewards,
//! experiments — is the `gaittask` library (docs/architecture.md).

pub mod cli;
mod commands;
