//! The [`Scenario`]: what an episode happens in, the part `simulate` and the experiments
//! share; and the [`World`] built from it once.

use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use hexsim::{Integrator, Model, ModelParams, Terrain};
use serde::{Deserialize, Serialize};

use crate::controller::ImpactWindow;

use crate::config::control::ImpactConfig;
use crate::config::control::ReferenceConfig;
use crate::config::episode::EpisodeConfig;
use crate::config::gait_config::GaitConfig;
use crate::config::terrain::TerrainConfig;
/// What an episode happens in: the robot, the gait, the ground, the episode's settings and
/// the integrator — the part `simulate` and the experiments share, each section validated
/// once, here.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Scenario {
    /// The robot (Tables 4-2..4-6).
    pub robot: ModelParams,
    /// The gait (Table 5-1).
    pub gait: GaitConfig,
    /// The reference generator.
    pub reference: ReferenceConfig,
    /// Impact-aware tracking.
    pub impact: ImpactConfig,
    /// The ground.
    pub terrain: TerrainConfig,
    /// The episode.
    pub episode: EpisodeConfig,
    /// The integrator.
    pub integrator: Integrator,
}

impl Scenario {
    /// Checks every section.
    pub fn validate(&self) -> anyhow::Result<()> {
        self.model()?;
        self.impact.validate()?;
        self.gait.plan_on(&Arc::new(self.terrain.build()?))?;
        self.episode.validate()?;
        self.integrator.validate().context("integrator")?;
        Ok(())
    }

    /// The robot model.
    pub fn model(&self) -> anyhow::Result<Model> {
        Model::new(self.robot).context("robot")
    }

    /// Impact-aware tracking on the robot's drives, when on.
    pub fn impact(&self) -> anyhow::Result<Option<ImpactWindow>> {
        Ok(self.impact.window(&self.model()?))
    }

    /// The robot and the ground, built once and shared by the simulators of every episode.
    pub fn world(&self) -> anyhow::Result<World> {
        Ok(World {
            model: Arc::new(self.model()?),
            terrain: Arc::new(self.terrain.build()?),
        })
    }

    /// Reads the files it names (a profile terrain's), relative to `base` (the
    /// configuration's folder), into itself.
    pub fn resolve(&mut self, base: &Path) -> anyhow::Result<()> {
        self.terrain.resolve(base)
    }
}

/// The immutable parts of a scenario that the simulators share: the robot and the ground.
#[derive(Debug, Clone)]
pub struct World {
    /// The robot.
    pub model: Arc<Model>,
    /// The ground.
    pub terrain: Arc<Terrain>,
}
