//! Failures: the simulation's errors and the blow-up check of a state (docs/simulator.md, "The
//! energy audit", says what a blow-up looks like).

use crate::model::Model;
use crate::model::N_LEGS;
use crate::state::BETA;
use crate::state::SimState;
use crate::state::X;
use crate::state::Z;
use crate::state::phi;
use nalgebra::Vector2;
use thiserror::Error;

/// A simulation that failed instead of returning a wrong result.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The state became non-finite or left any physical range (NaN, runaway speeds, the robot
    /// flung away): reported with the time and the state, never returned as a result.
    #[error("simulation blew up at t = {t_s:.6} s: {reason}; state q = {q:?}, q_dot = {v:?}", q = state.q.as_slice(), v = state.v.as_slice())]
    BlowUp {
        /// Simulated time (s).
        t_s: f64,
        /// What went wrong.
        reason: String,
        /// The state when it happened.
        state: Box<SimState>,
    },
    /// The step's linear system could not be solved.
    #[error("singular system matrix at t = {t_s:.6} s")]
    Singular {
        /// Simulated time (s).
        t_s: f64,
    },
    /// The integrator's step is not usable.
    #[error("integrator step (dt_s or max_dt_s) = {0:?}: expected a time in [1e-6, 0.02] seconds")]
    BadStep(f64),
    /// The adaptive integrator's tolerance is not usable.
    #[error("integrator {field} = {value:?}: expected a number in (0, 0.01]")]
    BadTolerance {
        /// Which tolerance.
        field: &'static str,
        /// The value given.
        value: f64,
    },
}

/// Limits beyond which a state is a numerical blow-up rather than physics.
pub(super) const MAX_BODY_SPEED_M_S: f64 = 50.0;
pub(super) const MAX_BODY_RATE_RAD_S: f64 = 500.0;
pub(super) const MAX_LEG_RATE_RAD_S: f64 = 2000.0;
pub(super) const MAX_HEIGHT_M: f64 = 10.0;

/// Detects a blown-up state: non-finite values, runaway speeds, the robot flung away.
pub fn check(model: &Model, state: &SimState) -> Result<(), SimError> {
    let fail = |reason: String| {
        Err(SimError::BlowUp {
            t_s: state.t,
            reason,
            state: Box::new(state.clone()),
        })
    };
    if !(state.q.iter().chain(state.v.iter()).all(|x| x.is_finite()) && state.t.is_finite()) {
        return fail("a coordinate or velocity is not finite (NaN or infinite)".into());
    }
    let speed = Vector2::new(state.v[X], state.v[Z]).norm();
    if speed > MAX_BODY_SPEED_M_S {
        return fail(format!(
            "body speed {speed:.1} m/s exceeds {MAX_BODY_SPEED_M_S} m/s"
        ));
    }
    if state.v[BETA].abs() > MAX_BODY_RATE_RAD_S {
        return fail(format!(
            "body pitch rate {:.1} rad/s exceeds {MAX_BODY_RATE_RAD_S} rad/s",
            state.v[BETA]
        ));
    }
    for i in 0..N_LEGS {
        if state.v[phi(i)].abs() > MAX_LEG_RATE_RAD_S {
            return fail(format!(
                "leg {} turns at {:.1} rad/s, beyond {MAX_LEG_RATE_RAD_S} rad/s",
                i + 1,
                state.v[phi(i)]
            ));
        }
    }
    if state.q[Z] > MAX_HEIGHT_M {
        return fail(format!(
            "body height {:.2} m: the robot was flung away",
            state.q[Z]
        ));
    }
    if model.params().contact.enabled && state.q[Z] < -MAX_HEIGHT_M {
        return fail(format!(
            "body height {:.2} m: the robot fell through the ground",
            state.q[Z]
        ));
    }
    Ok(())
}
