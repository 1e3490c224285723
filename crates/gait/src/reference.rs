//! The continuous-time scheduler: leg reference trajectories from the event schedule
//! (Section 2-2-2, Eq. 2-72), and the two generators the thesis's future work asks for
//! (Chapter 6): one that changes only the angle of a leg's next event, and one that never
//! drives a leg backwards.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};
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

/// Turns a leg's scheduled phase into a reference angle, given the event angles a policy
/// sets ([`EventAngles`]). [`LinearReference`] is the thesis's (Eq. 2-72);
/// [`LatchedReference`] and [`MonotoneReference`] answer its Chapter 6; [`AnyReference`] is
/// the one a configuration chooses ([`ReferenceKind`]).
pub trait ReferenceGenerator {
    /// The reference of `leg` (from 0) in `phase` at time `t_s`.
    fn reference(&self, leg: usize, phase: &LegPhase, t_s: f64) -> Reference;
    /// New event angles from `t_s` on; `phases[leg]` is each leg's phase at `t_s`.
    fn retarget(&mut self, angles: EventAngles, t_s: f64, phases: &[LegPhase]);
    /// The references of all legs at once, `out[leg]` for `phases[leg]` (what the simulator
    /// asks for at every stage of every step).
    fn references(&self, phases: &[LegPhase], t_s: f64, out: &mut [Reference]) {
        for (leg, (phase, r)) in phases.iter().zip(out.iter_mut()).enumerate() {
            *r = self.reference(leg, phase, t_s);
        }
    }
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
    #[error(
        "lift-off angle phi_l = {phi_l} rad must be less than a turn (2 pi rad) above touchdown angle phi_t = {phi_t} rad: the flight from phi_l to phi_t + 2 pi would turn the leg backwards (Section 2-2-2)"
    )]
    /// φ_l − φ_t ≥ 2π: the flight would run backwards.
    FlightNotForward {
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

/// The lift-off angle `φ_l` and touchdown angle `φ_t` (rad) that a policy sets. `φ = 0`
/// points straight down, positive backwards; `φ_t < φ_l` must hold for a forward stance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventAngles {
    phi_l: f64,
    phi_t: f64,
}

impl EventAngles {
    /// Lift-off angle `phi_l` (rad) and touchdown angle `phi_t` (rad),
    /// `phi_t < phi_l < phi_t + 2π`: both the stance and the flight turn the leg forwards.
    pub fn new(phi_l: f64, phi_t: f64) -> Result<Self, ReferenceError> {
        let angles = Self::unchecked(phi_l, phi_t)?;
        if phi_t >= phi_l {
            return Err(ReferenceError::TouchdownNotBeforeLiftoff { phi_l, phi_t });
        }
        if phi_l - phi_t >= TAU {
            return Err(ReferenceError::FlightNotForward { phi_l, phi_t });
        }
        Ok(angles)
    }

    /// The same without the `φ_t < φ_l` check, for learning: an exploring policy may
    /// propose `φ_t ≥ φ_l` for a sample (Section 5-1 accepts that and only discards a run
    /// whose deterministic policy does it); the linear stance then turns the leg backwards.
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

    /// The angles at the start and at the end of `phase` (Eq. 2-72, as docs/conventions.md
    /// reads it): the flight of cycle `k` turns the leg from `φ_l + 2πk` to `φ_t + 2π(k+1)`,
    /// the stance that ends with lift-off `k` from `φ_t + 2πk` to `φ_l + 2πk`.
    #[inline]
    pub fn endpoints(&self, phase: &LegPhase) -> (f64, f64) {
        let turns = TAU * phase.cycle as f64;
        match phase.kind {
            PhaseKind::Flight => (self.phi_l + turns, self.phi_t + TAU + turns),
            PhaseKind::Stance => (self.phi_t + turns, self.phi_l + turns),
        }
    }

    /// The same angles with `φ_l` moved into `[φ_t, φ_t + 2π]`, so that neither phase turns
    /// a leg backwards.
    fn forward(self) -> Self {
        Self {
            phi_l: self.phi_l.clamp(self.phi_t, self.phi_t + TAU),
            ..self
        }
    }
}

/// The straight line from `from` at the start of `phase` to `to` at its end.
#[inline]
fn linear(from: f64, to: f64, phase: &LegPhase, t_s: f64) -> Reference {
    Reference {
        angle_rad: from + (to - from) * phase.progress(t_s),
        rate_rad_s: (to - from) / (phase.end_s - phase.start_s),
    }
}

/// A phase by its cycle and kind: the same phase whatever feedback does to its times.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct PhaseKey {
    cycle: i64,
    kind: PhaseKind,
}

impl PhaseKey {
    fn of(phase: &LegPhase) -> Self {
        Self {
            cycle: phase.cycle,
            kind: phase.kind,
        }
    }

    /// The phase that follows: the flight of cycle `k` ends in the stance that ends with
    /// lift-off `k + 1`, that stance in the flight of cycle `k + 1`.
    fn successor(self) -> Self {
        match self.kind {
            PhaseKind::Flight => Self {
                cycle: self.cycle + 1,
                kind: PhaseKind::Stance,
            },
            PhaseKind::Stance => Self {
                cycle: self.cycle,
                kind: PhaseKind::Flight,
            },
        }
    }
}

/// The thesis's reference (Eq. 2-72): linear in time in each phase between the event angles
/// in force. A new action moves both ends of the current phase at once, so the reference
/// jumps (the thesis's Chapter 6 names this as a weakness).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearReference {
    angles: EventAngles,
}

impl LinearReference {
    /// The linear reference between `angles`.
    pub fn new(angles: EventAngles) -> Self {
        Self { angles }
    }
}

impl ReferenceGenerator for LinearReference {
    #[inline]
    fn reference(&self, _leg: usize, phase: &LegPhase, t_s: f64) -> Reference {
        let (from, to) = self.angles.endpoints(phase);
        linear(from, to, phase, t_s)
    }

    fn retarget(&mut self, angles: EventAngles, _t_s: f64, _phases: &[LegPhase]) {
        self.angles = angles;
    }
}

/// "Only changing the angle at the next event" (Chapter 6): a new action changes only the
/// end of each leg's current phase — the touchdown angle of a leg in the air, the lift-off
/// angle of a leg on the ground — and the phase keeps the start angle it began with. The
/// reference is still linear in each phase, so it still steps at an action change, by the
/// change of the target times the share of the phase gone.
#[derive(Debug, Clone, PartialEq)]
pub struct LatchedReference {
    angles: EventAngles,
    /// Per leg: the phase that began under earlier angles, and the angle it began at.
    latched: Vec<Option<(PhaseKey, f64)>>,
}

impl LatchedReference {
    /// The latched reference between `angles`, for `n_legs` legs.
    pub fn new(angles: EventAngles, n_legs: usize) -> Self {
        Self {
            angles,
            latched: vec![None; n_legs],
        }
    }
}

impl ReferenceGenerator for LatchedReference {
    fn reference(&self, leg: usize, phase: &LegPhase, t_s: f64) -> Reference {
        let (nominal, to) = self.angles.endpoints(phase);
        let from = match self.latched[leg] {
            Some((key, from)) if key == PhaseKey::of(phase) => from,
            _ => nominal,
        };
        linear(from, to, phase, t_s)
    }

    fn retarget(&mut self, angles: EventAngles, _t_s: f64, phases: &[LegPhase]) {
        for (latched, phase) in self.latched.iter_mut().zip(phases) {
            let key = PhaseKey::of(phase);
            // a phase latched by an earlier action in it keeps the angle it began at
            if latched.is_none_or(|(k, _)| k != key) {
                *latched = Some((key, self.angles.endpoints(phase).0));
            }
        }
        self.angles = angles;
    }
}

/// A cubic Hermite segment from `(t0, a0)` with rate `r0` to `a1` with rate `r1` at the end
/// of its phase (whenever feedback puts that end).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    key: PhaseKey,
    t0: f64,
    a0: f64,
    r0: f64,
    a1: f64,
    r1: f64,
}

impl Segment {
    fn at(&self, end_s: f64, t_s: f64) -> Reference {
        let h = end_s - self.t0;
        let s = ((t_s - self.t0) / h).clamp(0.0, 1.0);
        let (s2, s3) = (s * s, s * s * s);
        let (m0, m1) = (h * self.r0, h * self.r1);
        Reference {
            angle_rad: (2.0 * s3 - 3.0 * s2 + 1.0) * self.a0
                + (s3 - 2.0 * s2 + s) * m0
                + (3.0 * s2 - 2.0 * s3) * self.a1
                + (s3 - s2) * m1,
            rate_rad_s: ((6.0 * s2 - 6.0 * s) * (self.a0 - self.a1)
                + (3.0 * s2 - 4.0 * s + 1.0) * m0
                + (3.0 * s2 - 2.0 * s) * m1)
                / h,
        }
    }
}

/// A reference that never turns a leg backwards and has no step at an action change (the
/// thesis's Chapter 6: a leg whose touchdown angle is made smaller "is slowed down and
/// keeps moving forward" instead of being driven back). Without an action change it is the
/// linear reference (with `φ_l` kept in `[φ_t, φ_t + 2π]`, so that no phase runs
/// backwards). At an action change each leg's rest of the phase is re-planned from its
/// current angle and rate to the new event angle as a cubic (C¹ at the change) that ends at
/// the rate of its chord; where reaching the target needs the leg to turn back, or to brake
/// harder than a monotone cubic can (current rate over 4 × the chord's: Fritsch and Carlson
/// 1980's bound for an end rate equal to the chord's), the end angle moves forward to where
/// the chord is a quarter of the current rate: the leg slows down and the event comes late
/// in angle; where it needs more than 4 × the faster of the current rate and the phase's own
/// (little of the phase left), the end angle stays short of the target. The next phase then
/// starts where the cubic ended and makes up the difference. The rate still steps at the
/// events, from flight to stance speed, as the thesis's reference does.
#[derive(Debug, Clone, PartialEq)]
pub struct MonotoneReference {
    angles: EventAngles,
    /// Per leg: the re-planned rest of the phase of the last action change.
    plans: Vec<Option<Segment>>,
}

impl MonotoneReference {
    /// The monotone reference between `angles`, for `n_legs` legs.
    pub fn new(angles: EventAngles, n_legs: usize) -> Self {
        Self {
            angles: angles.forward(),
            plans: vec![None; n_legs],
        }
    }
}

impl ReferenceGenerator for MonotoneReference {
    fn reference(&self, leg: usize, phase: &LegPhase, t_s: f64) -> Reference {
        let key = PhaseKey::of(phase);
        let (from, to) = self.angles.endpoints(phase);
        match self.plans[leg] {
            Some(plan) if plan.key == key => plan.at(phase.end_s, t_s),
            // the phase after a re-planned one starts where the plan ended
            Some(plan) if plan.key.successor() == key => {
                linear(plan.a1, to.max(plan.a1), phase, t_s)
            }
            _ => linear(from, to, phase, t_s),
        }
    }

    fn retarget(&mut self, angles: EventAngles, t_s: f64, phases: &[LegPhase]) {
        let now: Vec<Reference> = phases
            .iter()
            .enumerate()
            .map(|(leg, phase)| self.reference(leg, phase, t_s))
            .collect();
        self.angles = angles.forward();
        for ((plan, phase), now) in self.plans.iter_mut().zip(phases).zip(now) {
            let left_s = phase.end_s - t_s;
            let r0 = now.rate_rad_s.max(0.0);
            let (from, target) = self.angles.endpoints(phase);
            // the chord's rate within [r0/4, 4 max(r0, the phase's own rate)]: a target that
            // needs more is passed on to the next phase (with little of the phase left, the
            // leg would otherwise have to jump)
            let own = (target - from) / (phase.end_s - phase.start_s);
            let fastest = 4.0 * r0.max(own);
            let chord = ((target - now.angle_rad) / left_s).clamp(r0 / 4.0, fastest);
            *plan = Some(Segment {
                key: PhaseKey::of(phase),
                t0: t_s,
                a0: now.angle_rad,
                r0,
                a1: now.angle_rad + chord * left_s,
                r1: chord,
            });
        }
    }
}

/// Which reference generator (`[reference] kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceKind {
    /// [`LinearReference`], the thesis's.
    #[default]
    Linear,
    /// [`LatchedReference`].
    Latched,
    /// [`MonotoneReference`].
    Monotone,
}

impl ReferenceKind {
    /// Every kind, in the order the docs list them.
    pub const ALL: [Self; 3] = [Self::Linear, Self::Latched, Self::Monotone];

    /// The kind's name, as `[reference] kind` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Latched => "latched",
            Self::Monotone => "monotone",
        }
    }

    /// The kind named `name` (as `[reference] kind` spells it).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The generator of this kind between `angles`, for `n_legs` legs.
    pub fn generator(self, angles: EventAngles, n_legs: usize) -> AnyReference {
        match self {
            Self::Linear => AnyReference::Linear(LinearReference::new(angles)),
            Self::Latched => AnyReference::Latched(LatchedReference::new(angles, n_legs)),
            Self::Monotone => AnyReference::Monotone(MonotoneReference::new(angles, n_legs)),
        }
    }
}

/// One of the generators, chosen at run time.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyReference {
    /// The thesis's.
    Linear(LinearReference),
    /// Only the next event's angle changes.
    Latched(LatchedReference),
    /// Never backwards, no step.
    Monotone(MonotoneReference),
}

impl ReferenceGenerator for AnyReference {
    fn reference(&self, leg: usize, phase: &LegPhase, t_s: f64) -> Reference {
        match self {
            Self::Linear(r) => r.reference(leg, phase, t_s),
            Self::Latched(r) => r.reference(leg, phase, t_s),
            Self::Monotone(r) => r.reference(leg, phase, t_s),
        }
    }

    // one match for all legs: the generator's own loop is then inlined
    fn references(&self, phases: &[LegPhase], t_s: f64, out: &mut [Reference]) {
        match self {
            Self::Linear(r) => r.references(phases, t_s, out),
            Self::Latched(r) => r.references(phases, t_s, out),
            Self::Monotone(r) => r.references(phases, t_s, out),
        }
    }

    fn retarget(&mut self, angles: EventAngles, t_s: f64, phases: &[LegPhase]) {
        match self {
            Self::Linear(r) => r.retarget(angles, t_s, phases),
            Self::Latched(r) => r.retarget(angles, t_s, phases),
            Self::Monotone(r) => r.retarget(angles, t_s, phases),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Gait, GaitModel, Scheduler, Timing};
    use proptest::prelude::*;

    fn tripod() -> Scheduler {
        let mut s = Scheduler::new(
            GaitModel::new(Gait::named("tripod").unwrap(), Timing::default()).unwrap(),
        );
        s.extend_until(20.0).unwrap();
        s
    }

    fn angles(phi_l: f64, phi_t: f64) -> EventAngles {
        EventAngles::unchecked(phi_l, phi_t).unwrap()
    }

    fn at(r: &impl ReferenceGenerator, s: &Scheduler, leg: usize, t: f64) -> Reference {
        r.reference(leg, &s.leg_phase(leg, t).unwrap(), t)
    }

    fn retarget(r: &mut impl ReferenceGenerator, s: &Scheduler, to: EventAngles, t: f64) {
        let phases: Vec<LegPhase> = (0..6).map(|leg| s.leg_phase(leg, t).unwrap()).collect();
        r.retarget(to, t, &phases);
    }

    #[test]
    fn angles_at_the_events() {
        let s = tripod();
        let r = LinearReference::new(angles(0.4, -0.4));
        let at = |leg, t| at(&r, &s, leg, t).angle_rad;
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
        let r = LinearReference::new(angles(0.4, -0.4));
        let dt = 1e-4;
        for leg in 0..6 {
            let mut prev = at(&r, &s, leg, 0.0);
            let mut t = dt;
            while t < 16.0 {
                let cur = at(&r, &s, leg, t);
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
            EventAngles::new(-0.4, 0.4),
            Err(ReferenceError::TouchdownNotBeforeLiftoff { .. })
        ));
        assert!(EventAngles::new(0.4, 0.4).is_err());
        assert!(EventAngles::unchecked(-0.4, 0.4).is_ok());
        assert!(EventAngles::unchecked(f64::INFINITY, 0.4).is_err());
        assert!(matches!(
            EventAngles::new(f64::NAN, 0.4),
            Err(ReferenceError::NotFinite { field: "phi_l", .. })
        ));
    }

    #[test]
    fn the_flight_must_turn_forwards() {
        // the flight turns from phi_l to phi_t + 2 pi: a stance of a turn or more leaves it none
        assert!(EventAngles::new(3.0, 3.0 - TAU + 1e-9).is_ok());
        for phi_t in [3.0 - TAU, -3.5] {
            assert!(matches!(
                EventAngles::new(3.0, phi_t),
                Err(ReferenceError::FlightNotForward { .. })
            ));
        }
        assert!(EventAngles::unchecked(3.0, -3.5).is_ok());
    }

    #[test]
    fn without_an_action_change_every_kind_is_the_linear_reference() {
        let s = tripod();
        let linear = ReferenceKind::Linear.generator(angles(0.9, -0.2), 6);
        for kind in [ReferenceKind::Latched, ReferenceKind::Monotone] {
            let r = kind.generator(angles(0.9, -0.2), 6);
            for k in 0..400 {
                let t = 0.01 * k as f64;
                for leg in 0..6 {
                    assert_eq!(at(&r, &s, leg, t), at(&linear, &s, leg, t), "{kind:?}");
                }
            }
        }
    }

    #[test]
    fn latched_changes_only_the_next_event() {
        // Leg 1 flies [0, 0.6) from φ_l = 0.4 towards φ_t + 2π; at 0.3 s the angles become
        // (0.8, -0.6): the flight keeps its start at 0.4 and ends at -0.6 + 2π, the stance
        // after it runs from -0.6 + 2π to 0.8 + 2π.
        let s = tripod();
        let mut r = LatchedReference::new(angles(0.4, -0.4), 6);
        retarget(&mut r, &s, angles(0.8, -0.6), 0.3);
        let flight = s.leg_phase(0, 0.3).unwrap();
        assert!((at(&r, &s, 0, 0.3).angle_rad - (0.4 + (TAU - 1.0) * 0.5)).abs() < 1e-12);
        assert!((r.reference(0, &flight, 0.6).angle_rad - (TAU - 0.6)).abs() < 1e-12);
        assert!((at(&r, &s, 0, 0.6).angle_rad - (TAU - 0.6)).abs() < 1e-12);
        assert!((at(&r, &s, 0, 1.6 - 1e-9).angle_rad - (TAU + 0.8)).abs() < 1e-6);
        // the linear reference moves both ends: at 0.3 s it is halfway from 0.8 to -0.6 + 2π
        let mut linear = LinearReference::new(angles(0.4, -0.4));
        retarget(&mut linear, &s, angles(0.8, -0.6), 0.3);
        assert!((at(&linear, &s, 0, 0.3).angle_rad - (0.8 + (TAU - 1.4) * 0.5)).abs() < 1e-12);
        // a second change in the same phase keeps the first start
        retarget(&mut r, &s, angles(0.5, -0.5), 0.45);
        assert!((r.reference(0, &flight, 0.0).angle_rad - 0.4).abs() < 1e-12);
        assert!((r.reference(0, &flight, 0.6).angle_rad - (TAU - 0.5)).abs() < 1e-12);
    }

    #[test]
    fn monotone_brakes_a_leg_whose_target_fell_behind() {
        // Halfway through the stance of leg 2 (-0.2 s to 0.8 s, φ from -0.4 to 0.4) the
        // lift-off angle drops to -0.3, behind the leg: it slows down and keeps going forward.
        let s = tripod();
        let mut r = MonotoneReference::new(angles(0.4, -0.4), 6);
        let before = at(&r, &s, 1, 0.3);
        retarget(&mut r, &s, angles(-0.3, -0.4), 0.3);
        let after = at(&r, &s, 1, 0.3);
        assert!((after.angle_rad - before.angle_rad).abs() < 1e-12);
        assert!((after.rate_rad_s - before.rate_rad_s).abs() < 1e-12);
        let end = at(&r, &s, 1, 0.8 - 1e-9);
        assert!(end.angle_rad > before.angle_rad, "still forward");
        assert!((end.rate_rad_s - before.rate_rad_s / 4.0).abs() < 1e-6);
        // the flight after it starts there
        assert!((at(&r, &s, 1, 0.8).angle_rad - end.angle_rad).abs() < 1e-6);
    }

    #[test]
    fn monotone_passes_a_change_at_the_end_of_a_phase_on() {
        // A change a hair before leg 1's touchdown at 0.6 s: the flight cannot move its end in
        // no time, so the stance after starts where the flight was and absorbs the change.
        let s = tripod();
        let mut r = MonotoneReference::new(angles(0.4, -0.4), 6);
        let t = 0.6 - 1e-12;
        let before = at(&r, &s, 0, t);
        retarget(&mut r, &s, angles(0.5, -0.3), t);
        let landed = at(&r, &s, 0, 0.6);
        assert!((landed.angle_rad - before.angle_rad).abs() < 1e-9);
        assert!((at(&r, &s, 0, 1.6 - 1e-9).angle_rad - (TAU + 0.5)).abs() < 1e-6);
    }

    proptest! {
        /// Under any sequence of action changes the monotone reference is continuous at
        /// the events, has no step in angle or rate at a change, and never turns a leg
        /// backwards.
        #[test]
        fn monotone_never_steps_or_reverses(
            changes in proptest::collection::vec((0.05f64..0.6, -0.5f64..1.8, -1.0f64..0.6), 1..12)
        ) {
            let s = tripod();
            let mut r = MonotoneReference::new(angles(0.4, -0.4), 6);
            let dt = 1e-3;
            let mut t = 0.0;
            let mut prev: Vec<(LegPhase, Reference)> =
                (0..6).map(|leg| (s.leg_phase(leg, 0.0).unwrap(), at(&r, &s, leg, 0.0))).collect();
            for (wait, phi_l, phi_t) in changes {
                let change = t + wait;
                while t < change {
                    // the grid, and the change itself before the retarget
                    t = (t + dt).min(change);
                    for (leg, (prev_phase, prev_ref)) in prev.iter_mut().enumerate() {
                        let phase = s.leg_phase(leg, t).unwrap();
                        let cur = r.reference(leg, &phase, t);
                        prop_assert!(
                            cur.angle_rad >= prev_ref.angle_rad - 1e-12,
                            "leg {} backwards at {}", leg + 1, t
                        );
                        if phase.start_s > prev_phase.start_s {
                            let event = phase.start_s;
                            let ending = r.reference(leg, prev_phase, event).angle_rad;
                            let starting = r.reference(leg, &phase, event).angle_rad;
                            prop_assert!((ending - starting).abs() < 1e-9, "step at {}", event);
                        }
                        *prev_phase = phase;
                        *prev_ref = cur;
                    }
                }
                let before: Vec<Reference> = (0..6).map(|leg| at(&r, &s, leg, change)).collect();
                retarget(&mut r, &s, angles(phi_l, phi_t), change);
                for (leg, before) in before.iter().enumerate() {
                    let after = at(&r, &s, leg, change);
                    prop_assert!((after.angle_rad - before.angle_rad).abs() < 1e-9);
                    prop_assert!((after.rate_rad_s - before.rate_rad_s.max(0.0)).abs() < 1e-6);
                }
            }
        }
    }
}
