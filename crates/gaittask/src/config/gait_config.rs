//! `[gait]`: the leg sets and timing (Table 5-1), the gait changes within an episode, event
//! feedback; each changes the scheduler's model (thesis Section 2-2-2).

use std::sync::Arc;

use anyhow::{Context, bail};
use gait::{Gait, GaitModel, Timing};
use hexsim::Terrain;
use serde::{Deserialize, Serialize};

use crate::controller::GaitPlan;
use crate::terrain_rule::TerrainRule;

/// The gait: leg sets and timing (Table 5-1), the gait changes within an episode, and whether
/// the scheduler hears of the legs' actual touchdowns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaitConfig {
    /// A named gait (tripod, tetrapod, ripple, wave, pronk) or leg sets, "{1,4,5}<{2,3,6}".
    pub gait: String,
    /// Flight time τ_f (s), Table 5-1.
    pub flight_time_s: f64,
    /// Double stance time τ_Δ (s), Table 5-1.
    pub double_stance_s: f64,
    /// Gait changes in time order (Section 2-2's switching): each applies from the first
    /// cycle whose first lift-off is at or after its `at_s`. None by default, as the thesis.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub switches: Vec<GaitSwitch>,
    /// Feed the legs' actual touchdowns and lift-offs back to the scheduler (Figure 2-5): a
    /// leg still in the air after its scheduled touchdown holds that touchdown, and every
    /// event that depends on it, until it lands, while its reference keeps moving towards the
    /// ground; a tip still on the ground after its scheduled lift-off holds that lift-off.
    /// Off by default: the thesis's open-loop schedule.
    pub feedback: bool,
    /// With feedback, the longest an event is waited for (s); range (0, 10]. A leg that has
    /// not landed by then counts as landed, a lift-off is no longer held.
    pub feedback_max_delay_s: f64,
    /// With feedback, a leg still in the air at its scheduled touchdown turns on at this rate
    /// (rad/s) until its tip touches the ground, as far as pointing straight down, and gives
    /// the lead back by its lift-off (beyond the thesis: docs/future-work.md, "Legs that
    /// seek the ground"); range (0, 50]; none: at its stance's rate, for `feedback_max_delay_s`.
    pub feedback_seek_rate_rad_s: Option<f64>,
    /// Through each switch's transition every leg on the ground turns at one common rate,
    /// blended from the old gait's stance rate to the new one's (`gaittask::transition`), so
    /// that the anchored legs do not fight. Off by default: Eq. 2-72's stances, each at its
    /// own length. No effect without `switches`.
    pub common_stance_rate: bool,
    /// Each leg's lift-off and touchdown angles shift by how far its reference had gone past
    /// the touchdown angle when its tip last met the ground (`gaittask::landing`), so that
    /// it lands on schedule and feedback has no late touchdown to wait for on even ground.
    /// Off by default: the thesis's angles.
    pub land_on_schedule: bool,
    /// Switching decided by the ground: the gait changes to this one while the ground ahead
    /// is rough and back to `gait` where it is not (`[gait.terrain_switch]`; absent: no such
    /// rule). Not beside `switches`; `gaitlab simulate` only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub terrain_switch: Option<TerrainSwitch>,
}

/// `[gait.terrain_switch]`: the gait for rough ground and what rough is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSwitch {
    /// The gait on rough ground, as `gait.gait`.
    pub gait: String,
    /// Its flight time τ_f (s).
    pub flight_time_s: f64,
    /// Its double stance time τ_Δ (s).
    pub double_stance_s: f64,
    /// The ground from the body's centre to `ahead_m` in front of it is rough where its
    /// highest and lowest points differ by more than this (m); range (0, 1].
    pub roughness_m: f64,
    /// How far ahead of the body's centre the ground is looked at (m); range (0, 5].
    pub ahead_m: f64,
}

impl Default for GaitConfig {
    fn default() -> Self {
        Self {
            gait: "tripod".into(),
            flight_time_s: 0.6,
            double_stance_s: 0.2,
            switches: Vec::new(),
            feedback: false,
            feedback_max_delay_s: 0.5,
            feedback_seek_rate_rad_s: None,
            common_stance_rate: false,
            land_on_schedule: false,
            terrain_switch: None,
        }
    }
}

/// A change of gait within an episode (`[[gait.switches]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitSwitch {
    /// From the first cycle starting at or after this time (s); range (0, 3600], increasing
    /// from one switch to the next.
    pub at_s: f64,
    /// The new gait, as `gait.gait`.
    pub gait: String,
    /// Its flight time τ_f (s).
    pub flight_time_s: f64,
    /// Its double stance time τ_Δ (s).
    pub double_stance_s: f64,
}

/// A gait's max-plus model from its name and timing; `field` names the setting in errors.
pub(super) fn gait_model(
    field: &str,
    gait: &str,
    flight_time_s: f64,
    double_stance_s: f64,
) -> anyhow::Result<GaitModel> {
    let parsed = Gait::from_name_or_notation(gait, hexsim::N_LEGS)
        .with_context(|| format!("{field}.gait = {gait:?}"))?;
    GaitModel::new(
        parsed,
        Timing {
            flight_time_s,
            double_stance_s,
        },
    )
    .with_context(|| format!("gait timing ({field}.flight_time_s, {field}.double_stance_s)"))
}

impl GaitConfig {
    /// The max-plus model of the gait the episode starts with.
    pub fn model(&self) -> anyhow::Result<GaitModel> {
        gait_model("gait", &self.gait, self.flight_time_s, self.double_stance_s)
    }

    /// The whole plan: the first gait, the switches, the feedback.
    pub fn plan(&self) -> anyhow::Result<GaitPlan> {
        let mut switches = Vec::with_capacity(self.switches.len());
        let mut previous = 0.0;
        for (k, w) in self.switches.iter().enumerate() {
            let field = format!("gait.switches[{k}]");
            if !(w.at_s > previous && w.at_s <= 3600.0) {
                bail!(
                    "{field}.at_s = {}: expected a time in ({previous}, 3600] s, after the switch before",
                    w.at_s
                );
            }
            previous = w.at_s;
            let model = gait_model(&field, &w.gait, w.flight_time_s, w.double_stance_s)?;
            switches.push((w.at_s, model));
        }
        if !(self.feedback_max_delay_s > 0.0 && self.feedback_max_delay_s <= 10.0) {
            bail!(
                "gait.feedback_max_delay_s = {}: expected a time in (0, 10] s",
                self.feedback_max_delay_s
            );
        }
        if let Some(rate) = self.feedback_seek_rate_rad_s
            && !(rate > 0.0 && rate <= 50.0)
        {
            bail!("gait.feedback_seek_rate_rad_s = {rate}: expected a rate in (0, 50] rad/s");
        }
        Ok(GaitPlan {
            initial: self.model()?,
            switches,
            feedback: self.feedback,
            max_delay_s: self.feedback_max_delay_s,
            seek_rate_rad_s: self.feedback_seek_rate_rad_s,
            common_stance_rate: self.common_stance_rate,
            land_on_schedule: self.land_on_schedule,
            terrain_rule: None,
        })
    }

    /// The plan with the terrain rule on `terrain`, where `[gait.terrain_switch]` has one.
    pub fn plan_on(&self, terrain: &Arc<Terrain>) -> anyhow::Result<GaitPlan> {
        let mut plan = self.plan()?;
        let Some(rule) = &self.terrain_switch else {
            return Ok(plan);
        };
        if !self.switches.is_empty() {
            bail!(
                "gait.terrain_switch: expected no [[gait.switches]] beside it (one rule decides the gait)"
            );
        }
        for (field, value, most) in [
            ("roughness_m", rule.roughness_m, 1.0),
            ("ahead_m", rule.ahead_m, 5.0),
        ] {
            if !(value > 0.0 && value <= most) {
                bail!("gait.terrain_switch.{field} = {value}: expected a length in (0, {most}] m");
            }
        }
        plan.terrain_rule = Some(TerrainRule {
            rough: gait_model(
                "gait.terrain_switch",
                &rule.gait,
                rule.flight_time_s,
                rule.double_stance_s,
            )?,
            terrain: Arc::clone(terrain),
            roughness_m: rule.roughness_m,
            ahead_m: rule.ahead_m,
        });
        Ok(plan)
    }
}
