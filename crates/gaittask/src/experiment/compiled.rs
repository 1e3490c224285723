//! An experiment's configuration compiled once: the robot and the ground ([`World`], a
//! profile file read here) and the learning task's settings (the gait's plan, the impact
//! window, the reward; Chapter 4's task), which the learner's episodes and every
//! deterministic evaluation of a run share instead of resolving the configuration again.

use std::sync::Arc;

use hexsim::SimError;

use crate::config::World;
use crate::experiment::config::ExperimentConfig;
use crate::task::{HexapodEnv, Starts, TaskSettings};

/// An experiment's configuration compiled: what its environments are made of.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The robot and the ground.
    pub world: World,
    /// The task's settings.
    pub task: TaskSettings,
}

impl Compiled {
    /// Compiles `config` (checked by [`ExperimentConfig::validate`] beforehand).
    pub fn new(config: &ExperimentConfig) -> anyhow::Result<Self> {
        Ok(Self {
            world: config.scenario.world()?,
            task: config.task()?,
        })
    }

    /// An environment of the task whose episodes start as `starts` says.
    pub fn env(&self, starts: Starts) -> Result<HexapodEnv, SimError> {
        HexapodEnv::new(
            Arc::clone(&self.world.model),
            Arc::clone(&self.world.terrain),
            self.task.clone(),
            starts,
        )
    }
}
