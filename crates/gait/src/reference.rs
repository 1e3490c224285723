//! The continuous-time scheduler: leg reference trajectories from the event schedule
//! (Section 2-2-2, Eq. 2-72).

use std::f64::consts::TAU;

use thiserror::Error;

use crate::{LegPhase, PhaseKind};

/// A reference for one leg at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Reference angle `φ_ref` (rad), unbounded: it grows by 2π each cycle.
    pub angle_rad: f64,
    /// Its time derivative (rad/s).
    pub rate_rad_s: f64,
}

/// Turns a leg's scheduled phase into a reference angle. Implementations are stateless
/// values; the thesis's is [`LinearReference`].
pub trait ReferenceGenerator {
    /// The reference of a leg in `phase` at time `t_s`.
    fn reference(&self, phase: &LegPhase, t_s: f64) -> Reference;
}

/// Invalid reference parameters.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ReferenceError {
    #[error(
        "touchdown angle phi_t = {phi_t} rad must be smaller than lift-off angle phi_l = {phi_l} rad (Section 2-2-2)"
    )]
    /// φ_t ≥ φ_l: the stance would run backwards.
    TouchdownNotBeforeLiftoff {
        /// Lift-off angle φ_l (rad).
        phi_l: f64,
        /// Touchdown angle φ_t (rad).
        phi_t: f64,
    },
    #[error("{field} = {value:?} is not a finite angle in radians")]
    /// An angle is not finite.
    NotFinite {
        /// Which angle.
        field: &'static str,
        /// The value given.
        value: f64,
    },
}

/// The thesis's reference (Eq. 2-72, as docs/conventions.md reads it): linear in time in each phase.
/// In the flight of cycle `k` the leg turns from `φ_l + 2πk` at lift-off to `φ_t + 2π(k+1)` at
/// touchdown; in the stance that ends with lift-off `k` from `φ_t + 2πk` to `φ_l + 2πk`.
/// `φ = 0` points straight down, positive backwards; `φ_t < φ_l` must hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearReference {
    phi_l: f64,
    phi_t: f64,
}

impl LinearReference {
    /// Lift-off angle `phi_l` (rad) and touchdown angle `phi_t` (rad), `phi_t < phi_l`.
    pub fn new(phi_l: f64, phi_t: f64) -> Result<Self, ReferenceError> {
        for (field, value) in [("phi_l", phi_l), ("phi_t", phi_t)] {
            if !value.is_finite() {
                return Err(ReferenceError::NotFinite { field, value });
            }
        }
        if phi_t >= phi_l {
            return Err(ReferenceError::TouchdownNotBeforeLiftoff { phi_l, phi_t });
        }
        Ok(Self { phi_l, phi_t })
    }

    /// The same formula without the `φ_t < φ_l` check, for learning: an exploring policy may
    /// propose `φ_t ≥ φ_l` for a sample (Section 5-1 accepts that and only discards a run
    /// whose deterministic policy does it); the stance then turns the leg backwards.
    /// Non-finite angles are still refused.
    pub fn unchecked(phi_l: f64, phi_t: f64) -> Result<Self, ReferenceError> {
        for (field, value) in [("phi_l", phi_l), ("phi_t", phi_t)] {
            if !value.is_finite() {
                return Err(ReferenceError::NotFinite { field, value });
            }
        }
        Ok(Self { phi_l, phi_t })
    }

    /// Lift-off angle (rad).
    pub fn phi_l(&self) -> f64 {
        self.phi_l
    }

    /// Touchdown angle (rad).
    pub fn phi_t(&self) -> f64 {
        self.phi_t
    }
}

impl ReferenceGenerator for LinearReference {
    fn reference(&self, phase: &LegPhase, t_s: f64) -> Reference {
        let turns = TAU * phase.cycle as f64;
        let (from, to) = match phase.kind {
            PhaseKind::Flight => (self.phi_l + turns, self.phi_t + TAU + turns),
            PhaseKind::Stance => (self.phi_t + turns, self.phi_l + turns),
        };
        let duration = phase.end_s - phase.start_s;
        let s = phase.progress(t_s);
        Reference {
            angle_rad: from + (to - from) * s,
            rate_rad_s: (to - from) / duration,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Gait, GaitModel, Scheduler, Timing};

    fn tripod() -> Scheduler {
        let mut s = Scheduler::new(
            GaitModel::new(Gait::named("tripod").unwrap(), Timing::default()).unwrap(),
        );
        s.extend_until(20.0).unwrap();
        s
    }

    #[test]
    fn angles_at_the_events() {
        let s = tripod();
        let r = LinearReference::new(0.4, -0.4).unwrap();
        let at = |leg, t| r.reference(&s.leg_phase(leg, t).unwrap(), t).angle_rad;
        // Leg 1 lifts off at 0 at φ_l, touches down at 0.6 s at φ_t + 2π.
        assert!((at(0, 0.0) - 0.4).abs() < 1e-12);
        assert!((at(0, 0.6 - 1e-12) - (TAU - 0.4)).abs() < 1e-9);
        assert!((at(0, 0.6) - (TAU - 0.4)).abs() < 1e-9);
        // Leg 2 stands from -0.2 s (φ_t) to 0.8 s (φ_l): at 0 it is a fifth of the way.
        assert!((at(1, 0.0) - (-0.4 + 0.8 * 0.2)).abs() < 1e-12);
        // One cycle later each leg is one turn further.
        for leg in 0..6 {
            assert!((at(leg, 1.7) - at(leg, 0.1) - TAU).abs() < 1e-9);
        }
    }

    #[test]
    fn reference_is_continuous_and_increasing() {
        let s = tripod();
        let r = LinearReference::new(0.4, -0.4).unwrap();
        let dt = 1e-4;
        for leg in 0..6 {
            let mut prev = r.reference(&s.leg_phase(leg, 0.0).unwrap(), 0.0);
            let mut t = dt;
            while t < 16.0 {
                let cur = r.reference(&s.leg_phase(leg, t).unwrap(), t);
                let step = cur.angle_rad - prev.angle_rad;
                assert!(step > 0.0, "leg {leg} at {t}");
                assert!(
                    step < 2.0 * cur.rate_rad_s.max(prev.rate_rad_s) * dt,
                    "jump at {t}"
                );
                prev = cur;
                t += dt;
            }
        }
    }

    #[test]
    fn touchdown_must_precede_liftoff() {
        assert!(matches!(
            LinearReference::new(-0.4, 0.4),
            Err(ReferenceError::TouchdownNotBeforeLiftoff { .. })
        ));
        assert!(LinearReference::new(0.4, 0.4).is_err());
        assert!(LinearReference::unchecked(-0.4, 0.4).is_ok());
        assert!(LinearReference::unchecked(f64::INFINITY, 0.4).is_err());
        assert!(matches!(
            LinearReference::new(f64::NAN, 0.4),
            Err(ReferenceError::NotFinite { field: "phi_l", .. })
        ));
    }
}
