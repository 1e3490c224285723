//! gaittask: the gait-learning task of the hexapod Zebro (Knobel 2011) as a library, without
//! a command line. It ties the crates underneath — `gait` (the Switching Max-Plus-linear
//! scheduler), `hexsim` (the robot) and `enac` (the learner) — into what an experiment needs:
//!
//! - [`config`]: the scenario (robot, gait, terrain, episode, integrator) and its validation;
//! - [`controller`]: the scheduler and reference generator that drive the legs (Section 4-3);
//! - [`episode`]: one simulated episode and its measures, and [`simulate()`] for a constant
//!   policy;
//! - [`task`]: the learning environment (Eq. 4-9 state, [φ_l, φ_t] actions);
//! - [`reward`]: the rewards (Eq. 4-17, 4-21, 4-22), pure functions of a sample interval;
//! - [`experiment`]: independent learning runs, their records and summary (Chapter 5);
//! - [`landscape`]: the return of every constant policy of a grid;
//! - [`share`]: when runs first reach a share of the landscape's best;
//! - [`transition`]: gait switches whose stance legs turn at one rate.
//!
//! The `gaitlab` crate adds the command line, the run folders and the reports.

pub mod config;
pub mod controller;
pub mod episode;
pub mod experiment;
pub mod fields;
pub mod landing;
pub mod landscape;
pub mod reward;
pub mod share;
pub mod task;
pub mod terrain_rule;
pub mod thesis;
pub mod transition;

pub use episode::{EpisodeSummary, simulate};
