//! The controller's future-work options (thesis Section 6-2): `[reference]` and `[impact]`.

use crate::config::episode::check_range;

use gait::ReferenceKind;
use hexsim::Model;
use serde::{Deserialize, Serialize};

use crate::controller::ImpactWindow;

/// The continuous-time scheduler (`[reference]`): how the event angles become each leg's
/// reference angle (Eq. 2-72, and the thesis's Chapter 6).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReferenceConfig {
    /// `linear` (the thesis's, default), `latched` (an action changes only the angle of each
    /// leg's next event) or `monotone` (never backwards, no step at an action change); see
    /// docs/learning.md.
    pub kind: ReferenceKind,
}

/// Impact-aware tracking (`[impact]`, the thesis's Chapter 6): the drive of a leg whose tip
/// has just touched the ground (after at least `controller::MIN_FLIGHT_S` in the air) gets a
/// torque limit, which then rises back to the drive's stall torque. Off by default, as the
/// thesis; the defaults of its settings are the ones docs/future-work.md ("Impact-aware
/// tracking") measured best over the benchmark set's gaits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImpactConfig {
    /// Whether it is on.
    pub enabled: bool,
    /// How long after touchdown the limit holds (s); range [0, 1].
    pub hold_s: f64,
    /// The torque limit while it holds (N m); 0 lets the leg coast; range [0, 100]. With
    /// `strike_gain_nm`, the least limit.
    pub torque_limit_nm: f64,
    /// The hold's limit grows with the angle θ from the vertical at which the leg touches
    /// down: `max(torque_limit_nm, strike_gain_nm · |tan θ|)`, and a leg that would need the
    /// stall torque is not held (N m per unit of tan θ; a leg that lands far out in front,
    /// under a body riding low, must carry it at once); 0: `torque_limit_nm` at every
    /// touchdown. Range [0, 100].
    pub strike_gain_nm: f64,
    /// How long the limit then takes to rise linearly to the stall torque at the voltage
    /// limit (s); range [0, 1].
    pub ramp_s: f64,
    /// The hold ends early, as soon as the tip's normal force reaches this (N), so that a
    /// landing leg takes its share of the body's weight; 0 (default): the hold lasts `hold_s`
    /// whatever the force. Range [0, 1000].
    pub end_force_n: f64,
}

impl Default for ImpactConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            hold_s: 0.06,
            torque_limit_nm: 2.0,
            strike_gain_nm: 6.0,
            ramp_s: 0.05,
            end_force_n: 0.0,
        }
    }
}

impl ImpactConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> anyhow::Result<()> {
        check_range("impact.hold_s", self.hold_s, 0.0..=1.0, "a time (s)")?;
        check_range(
            "impact.torque_limit_nm",
            self.torque_limit_nm,
            0.0..=100.0,
            "a torque (N m)",
        )?;
        check_range(
            "impact.strike_gain_nm",
            self.strike_gain_nm,
            0.0..=100.0,
            "a torque per unit of tan(theta) (N m)",
        )?;
        check_range("impact.ramp_s", self.ramp_s, 0.0..=1.0, "a time (s)")?;
        check_range(
            "impact.end_force_n",
            self.end_force_n,
            0.0..=1000.0,
            "a force (N)",
        )
    }

    /// The controller's window on `model`'s drives, when on.
    pub fn window(&self, model: &Model) -> Option<ImpactWindow> {
        self.enabled.then(|| ImpactWindow {
            hold_s: self.hold_s,
            limit_nm: self.torque_limit_nm,
            strike_gain_nm: self.strike_gain_nm,
            ramp_s: self.ramp_s,
            full_nm: model.drive_torque(model.params().motor.voltage_limit_v, 0.0),
            end_force_n: if self.end_force_n > 0.0 {
                self.end_force_n
            } else {
                f64::INFINITY
            },
        })
    }
}
