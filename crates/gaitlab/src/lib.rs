//! gaitlab: the command line of the gait-learning project (Knobel 2011): its commands, the
//! run folders they write and the reports drawn from them. The task itself — scenario,
//! controller, episodes, rewards, experiments — is the `gaittask` library.

pub mod cli;
mod commands;
pub mod frontend;
mod output;
mod report;
