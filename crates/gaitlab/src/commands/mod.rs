//! The subcommands of the `gaitlab` binary.

pub mod gait;
pub mod maxplus;
