//! The integrator's settings (`[integrator]`): the scheme, its step or tolerance, and the
//! adaptive scheme's levels.

use super::check::SimError;
use serde::Deserialize;
use serde::Serialize;

/// The integration scheme and its step (`[integrator] scheme = …`; without `scheme`, the
/// adaptive one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "scheme",
    rename_all = "snake_case",
    try_from = "IntegratorSection"
)]
pub enum Integrator {
    /// Linearly-implicit Euler with step doubling, local extrapolation and step-size control
    /// (module docs, "The adaptive scheme"); touchdowns, lift-offs and the body's first
    /// contact located in time. The default.
    Adaptive {
        /// Bound on the local error estimate per step (without a friction limit): metres or
        /// radians for the coordinates, and the same times [`VELOCITY_ERROR_SCALE_S`] for
        /// the velocities. Range (0, 1e-2].
        tolerance: f64,
        /// The bound used instead of `tolerance` where the contact has a friction limit
        /// (`[robot.contact] friction`), on the second-order error of the three-level
        /// scheme that such a model uses: its stick-slip switches make the two-level scheme
        /// fall back to first order across them (docs/simulator.md). Range (0, 1e-2].
        friction_tolerance: f64,
        /// Longest step (s). Range [1e-6, 0.02].
        max_dt_s: f64,
    },
    /// Linearly-implicit Euler with touchdown events, a fixed step `dt_s` (s): the scheme of
    /// the first versions, kept selectable.
    LinearlyImplicit {
        /// Step (s). Range [1e-6, 0.02].
        dt_s: f64,
    },
    /// Classical fourth-order Runge–Kutta, contacts fixed over a step; `dt_s` (s). Needs
    /// `dt_s` ≲ 1e-4 s; the reference solution uses 1e-5 s.
    Rk4 {
        /// Step (s).
        dt_s: f64,
    },
}

/// The shortest fixed step, or longest adaptive one, accepted (s): a 16 s episode at this
/// step takes 16 million steps, about a minute.
pub(super) const MIN_DT_S: f64 = 1e-6;
/// The default local error bound of [`Integrator::Adaptive`].
pub const DEFAULT_TOLERANCE: f64 = 1.5e-5;
/// The default local error bound of [`Integrator::Adaptive`] with a friction limit.
pub const DEFAULT_FRICTION_TOLERANCE: f64 = 6e-6;
/// The default longest step of [`Integrator::Adaptive`] (s).
pub const DEFAULT_MAX_DT_S: f64 = 8e-3;
/// Velocities enter the adaptive scheme's error norm multiplied by this time (s): an error
/// of 1 m/s counts as one of this many metres.
pub const VELOCITY_ERROR_SCALE_S: f64 = 3e-4;
/// Shortest step the adaptive scheme takes (s); a step this short is accepted whatever its
/// error estimate.
pub(super) const MIN_ADAPTIVE_DT_S: f64 = 1e-6;

/// The `[integrator]` section as written: every key optional, so that a missing `scheme`
/// gets a message that says what to write.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct IntegratorSection {
    pub(super) scheme: Option<String>,
    pub(super) tolerance: Option<f64>,
    pub(super) friction_tolerance: Option<f64>,
    pub(super) max_dt_s: Option<f64>,
    pub(super) dt_s: Option<f64>,
}

impl TryFrom<IntegratorSection> for Integrator {
    type Error = String;

    fn try_from(s: IntegratorSection) -> Result<Self, String> {
        let adaptive_keys =
            s.tolerance.is_some() || s.friction_tolerance.is_some() || s.max_dt_s.is_some();
        let fixed = |scheme: &str| {
            if adaptive_keys {
                return Err(format!(
                    "scheme = \"{scheme}\" takes dt_s only, not tolerance, friction_tolerance or max_dt_s"
                ));
            }
            s.dt_s
                .ok_or_else(|| format!("scheme = \"{scheme}\" needs dt_s, its step in seconds"))
        };
        match s.scheme.as_deref() {
            None | Some("adaptive") => {
                if s.dt_s.is_some() {
                    return Err(
                        "dt_s needs scheme = \"linearly_implicit\" or \"rk4\" (the default scheme, \"adaptive\", takes tolerance, friction_tolerance and max_dt_s)"
                            .into(),
                    );
                }
                Ok(Self::Adaptive {
                    tolerance: s.tolerance.unwrap_or(DEFAULT_TOLERANCE),
                    friction_tolerance: s.friction_tolerance.unwrap_or(DEFAULT_FRICTION_TOLERANCE),
                    max_dt_s: s.max_dt_s.unwrap_or(DEFAULT_MAX_DT_S),
                })
            }
            Some("linearly_implicit") => Ok(Self::LinearlyImplicit {
                dt_s: fixed("linearly_implicit")?,
            }),
            Some("rk4") => Ok(Self::Rk4 {
                dt_s: fixed("rk4")?,
            }),
            Some(other) => Err(format!(
                "scheme = {other:?}: expected \"adaptive\", \"linearly_implicit\" or \"rk4\""
            )),
        }
    }
}

impl Default for Integrator {
    fn default() -> Self {
        Self::Adaptive {
            tolerance: DEFAULT_TOLERANCE,
            friction_tolerance: DEFAULT_FRICTION_TOLERANCE,
            max_dt_s: DEFAULT_MAX_DT_S,
        }
    }
}

impl Integrator {
    /// The fixed step, or the adaptive scheme's longest one (s).
    pub fn max_dt_s(&self) -> f64 {
        match *self {
            Self::LinearlyImplicit { dt_s } | Self::Rk4 { dt_s } => dt_s,
            Self::Adaptive { max_dt_s, .. } => max_dt_s,
        }
    }

    /// Checks the settings.
    pub fn validate(&self) -> Result<(), SimError> {
        let dt = self.max_dt_s();
        if !(MIN_DT_S..=0.02).contains(&dt) {
            return Err(SimError::BadStep(dt));
        }
        if let Self::Adaptive {
            tolerance,
            friction_tolerance,
            ..
        } = *self
        {
            for (field, value) in [
                ("tolerance", tolerance),
                ("friction_tolerance", friction_tolerance),
            ] {
                if !(value.is_finite() && value > 0.0 && value <= 1e-2) {
                    return Err(SimError::BadTolerance { field, value });
                }
            }
        }
        Ok(())
    }
}

/// The adaptive scheme's settings.
#[derive(Debug, Clone, Copy)]
pub(super) struct Tolerance {
    pub(super) tolerance: f64,
    pub(super) max_dt_s: f64,
    pub(super) levels: Levels,
}

/// How many Euler paths a step of the adaptive scheme takes (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Levels {
    /// One step and two halves: the second-order extrapolation, controlled by the
    /// first-order error (without a friction limit).
    Two,
    /// Also three thirds: the third-order extrapolation, controlled by the second-order
    /// error (with a friction limit, whose stick-slip switches the two-level scheme handles
    /// at first order; docs/simulator.md).
    Three,
}
