//! `simulate`'s configuration: the scenario, a constant policy (Section 5-1) and its changes
//! within the episode.

use crate::config::scenario::Scenario;
use crate::config::source::ConfigSource;

use std::path::Path;
use std::sync::Arc;

use anyhow::{Context, bail};
use gait::EventAngles;
use hexsim::{Integrator, Terrain};
use serde::{Deserialize, Serialize};

use crate::controller::Controller;

/// A constant policy: the lift-off and touchdown angles; the default is Section 5-1's
/// initial policy. (Its section's unknown keys are found by [`ConfigSource::parse`].)
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ConstantPolicy {
    /// Lift-off angle φ_l (rad).
    pub phi_l: f64,
    /// Touchdown angle φ_t (rad); φ_t < φ_l.
    pub phi_t: f64,
}

impl Default for ConstantPolicy {
    fn default() -> Self {
        Self {
            phi_l: 0.4,
            phi_t: -0.4,
        }
    }
}

impl ConstantPolicy {
    /// The event angles, checked (`φ_t < φ_l`).
    pub fn angles(&self) -> anyhow::Result<EventAngles> {
        EventAngles::new(self.phi_l, self.phi_t).context("policy.phi_l / policy.phi_t")
    }
}

/// New event angles from a time on (`[[policy_changes]]` of `gaitlab simulate`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyChange {
    /// When (s); range (0, episode.duration_s), increasing from one change to the next.
    pub at_s: f64,
    /// Lift-off angle φ_l (rad).
    pub phi_l: f64,
    /// Touchdown angle φ_t (rad); φ_t < φ_l.
    pub phi_t: f64,
}

/// Everything `gaitlab simulate` needs: the scenario and a policy: constant angles, or
/// angles that change at given times.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct SimulateConfig {
    #[serde(flatten)]
    /// Robot, gait, terrain, episode and integrator.
    pub scenario: Scenario,
    /// The lift-off / touchdown angles at the start.
    pub policy: ConstantPolicy,
    /// Later angles, in time order (none: the angles hold throughout); what a change does
    /// to the legs' references is `[reference] kind`'s business.
    pub policy_changes: Vec<PolicyChange>,
}

impl SimulateConfig {
    /// Reads a TOML file; relative paths in it are taken relative to its folder.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        Self::from_source(&ConfigSource::file(path)?)
    }

    /// The configuration of `source`, its relative paths resolved.
    pub fn from_source(source: &ConfigSource) -> anyhow::Result<Self> {
        let mut config: Self = source.parse(&[("policy", &[])])?;
        config.scenario.resolve(source.base())?;
        Ok(config)
    }

    /// Checks every section.
    pub fn validate(&self) -> anyhow::Result<()> {
        self.scenario.validate()?;
        self.policy.angles()?;
        self.changes()?;
        Ok(())
    }

    /// The policy changes as times and checked angles.
    pub fn changes(&self) -> anyhow::Result<Vec<(f64, EventAngles)>> {
        let mut previous = 0.0;
        let duration = self.scenario.episode.duration_s;
        let mut changes = Vec::with_capacity(self.policy_changes.len());
        for (k, c) in self.policy_changes.iter().enumerate() {
            if !(c.at_s > previous && c.at_s < duration) {
                bail!(
                    "policy_changes[{k}].at_s = {}: expected a time in ({previous}, {duration}) s, after the change before and within the episode",
                    c.at_s
                );
            }
            previous = c.at_s;
            let angles = EventAngles::new(c.phi_l, c.phi_t).with_context(|| {
                format!("policy_changes[{k}].phi_l / policy_changes[{k}].phi_t")
            })?;
            changes.push((c.at_s, angles));
        }
        Ok(changes)
    }

    /// The gait controller of the episode on `terrain` (the world's): the plan, the
    /// reference generator, the angles.
    pub fn controller(&self, terrain: &Arc<Terrain>) -> anyhow::Result<Controller> {
        let reference =
            (self.scenario.reference.kind).generator(self.policy.angles()?, hexsim::N_LEGS);
        Ok(
            Controller::new(self.scenario.gait.plan_on(terrain)?, reference)
                .with_impact(self.scenario.impact()?),
        )
    }

    /// The same with another integrator.
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.scenario.integrator = integrator;
        self
    }
}
