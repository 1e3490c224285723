//! The event recursion `x(k) = A_g ⊗ x(k-1)` (Eq. 2-63) as a running schedule, with gait
//! switching, event feedback (Figure 2-5), leg phases and the gait phase (Eq. 2-71).

use maxplus::{MaxPlus, Vector};
use thiserror::Error;

use crate::{EventTimes, GaitModel, ModelError};

/// Lift-off or touchdown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// A touchdown.
    Touchdown,
    /// A lift-off.
    LiftOff,
}

/// Whether a leg is in the air or on the ground (by the schedule, not by contact).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PhaseKind {
    /// `[l_i(k), t_i(k))`.
    Flight,
    /// `[t_i(k-1), l_i(k))`: the stance that ends with the lift-off of cycle `k`.
    Stance,
}

/// Where a leg is in its schedule at some time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegPhase {
    /// Flight or stance.
    pub kind: PhaseKind,
    /// The event cycle `k` (of the flight, or of the lift-off that ends the stance).
    pub cycle: i64,
    /// Start of the phase (s).
    pub start_s: f64,
    /// End of the phase (s).
    pub end_s: f64,
}

impl LegPhase {
    /// The fraction of the phase elapsed at `t` (0 at its start, 1 at its end).
    pub fn progress(&self, t: f64) -> f64 {
        (t - self.start_s) / (self.end_s - self.start_s)
    }
}

/// Why a schedule query or change was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScheduleError {
    #[error("the new gait has {new} legs, the schedule {current}")]
    /// A new gait for another number of legs.
    LegCountMismatch {
        /// The schedule's number of legs.
        current: usize,
        /// The new gait's number of legs.
        new: usize,
    },
    #[error("cycle {cycle} breaks the gait's constraints: {what}")]
    /// [`Scheduler::check_cycle`] found an event too early.
    ConstraintViolated {
        /// The cycle.
        cycle: i64,
        /// Which constraint, of which legs.
        what: String,
    },
    #[error(
        "cycle {cycle} is not scheduled (scheduled: {first}..={last}); cycle {first} is the initial condition"
    )]
    /// A cycle outside what can be changed.
    CycleNotScheduled {
        /// The cycle asked for.
        cycle: i64,
        /// The first cycle that can be changed.
        first: i64,
        /// The last cycle scheduled.
        last: i64,
    },
    #[error("leg {leg} does not exist: the robot has legs 1..={n_legs}")]
    /// A leg beyond the robot.
    UnknownLeg {
        /// The leg, numbered from 1.
        leg: usize,
        /// The robot's number of legs.
        n_legs: usize,
    },
    #[error(
        "time {t_s} s lies outside the scheduled events ({start_s} s .. {end_s} s); extend the schedule first"
    )]
    /// A time outside the scheduled cycles.
    OutsideSchedule {
        /// Simulated time (s).
        t_s: f64,
        /// Start of the schedule (s).
        start_s: f64,
        /// End of the schedule (s).
        end_s: f64,
    },
    #[error("event time {0} is not finite")]
    /// A time that is not finite.
    NotFinite(f64),
    #[error(transparent)]
    /// The gait model failed.
    Model(#[from] ModelError),
}

#[derive(Debug, Clone)]
struct Cycle {
    /// Index into `Scheduler::models` of the model that computed this cycle.
    model: usize,
    /// Observed lower bounds `d(k)` on the events (`ε` where nothing was observed).
    bounds: Vector,
    events: EventTimes,
}

/// A running Switching Max-Plus-linear schedule.
///
/// It starts from the steady state: cycle 0 is the eigenvector of `A_g` (earliest lift-off
/// at 0 s) and cycle −1 the same shifted back by one cycle time, so that at `t = 0` the legs
/// of the first set lift off while the others stand (for the tripod, legs 2, 3, 6 touched
/// down at −0.2 s). Later cycles follow from `x(k) = A0* ⊗ (A1 ⊗ x(k-1) ⊕ d(k))`, where
/// `d(k)` holds observed event times (no observation: `x(k) = A_g ⊗ x(k-1)`).
#[derive(Debug, Clone)]
pub struct Scheduler {
    models: Vec<GaitModel>,
    first_cycle: i64,
    cycles: Vec<Cycle>,
}

impl Scheduler {
    /// A schedule in the steady state of `model`.
    pub fn new(model: GaitModel) -> Self {
        let n = model.n_legs();
        let v = model.steady_state().clone();
        let initial = |events| Cycle {
            model: 0,
            bounds: Vector::epsilon(2 * n),
            events,
        };
        let cycles = vec![initial(v.shifted(-model.cycle_time_s())), initial(v)];
        Self {
            models: vec![model],
            first_cycle: -1,
            cycles,
        }
    }

    /// The model that schedules new cycles.
    pub fn model(&self) -> &GaitModel {
        self.models.last().expect("at least one model")
    }

    /// The model that computed cycle `k`.
    pub fn model_of(&self, k: i64) -> Result<&GaitModel, ScheduleError> {
        Ok(&self.models[self.cycle_ref(k)?.model])
    }

    /// Which model computed cycle `k`: 0 the first, `i` the `i`-th switched to.
    pub fn model_index(&self, k: i64) -> Result<usize, ScheduleError> {
        Ok(self.cycle_ref(k)?.model)
    }

    /// Number of legs.
    pub fn n_legs(&self) -> usize {
        self.model().n_legs()
    }

    /// The first scheduled cycle (−1, the initial condition).
    pub fn first_cycle(&self) -> i64 {
        self.first_cycle
    }

    /// The last scheduled cycle.
    pub fn last_cycle(&self) -> i64 {
        self.first_cycle + self.cycles.len() as i64 - 1
    }

    /// The event times of cycle `k`.
    pub fn cycle(&self, k: i64) -> Result<&EventTimes, ScheduleError> {
        Ok(&self.cycle_ref(k)?.events)
    }

    fn cycle_ref(&self, k: i64) -> Result<&Cycle, ScheduleError> {
        self.index(k).map(|i| &self.cycles[i])
    }

    fn index(&self, k: i64) -> Result<usize, ScheduleError> {
        if k < self.first_cycle || k > self.last_cycle() {
            return Err(ScheduleError::CycleNotScheduled {
                cycle: k,
                first: self.first_cycle,
                last: self.last_cycle(),
            });
        }
        Ok((k - self.first_cycle) as usize)
    }

    /// Schedules cycles up to and including `k`.
    pub fn extend_to_cycle(&mut self, k: i64) -> Result<(), ScheduleError> {
        while self.last_cycle() < k {
            let model = self.models.len() - 1;
            let bounds = Vector::epsilon(2 * self.n_legs());
            let events =
                self.models[model].step(&self.cycles.last().expect("nonempty").events, &bounds)?;
            self.cycles.push(Cycle {
                model,
                bounds,
                events,
            });
        }
        Ok(())
    }

    /// Schedules cycles until every leg's phase at time `t_s` is known (every leg has a
    /// scheduled lift-off later than `t_s`).
    pub fn extend_until(&mut self, t_s: f64) -> Result<(), ScheduleError> {
        if !t_s.is_finite() {
            return Err(ScheduleError::NotFinite(t_s));
        }
        while self.cycles.last().expect("nonempty").events.first_liftoff() <= t_s {
            self.extend_to_cycle(self.last_cycle() + 1)?;
        }
        Ok(())
    }

    /// Switches to `model` from cycle `from_cycle` on (Lopes et al. 2010): scheduled cycles
    /// from there are recomputed with the new gait matrix, and every later cycle uses it.
    /// Cycle −1, the initial condition, cannot be changed.
    pub fn switch(&mut self, model: GaitModel, from_cycle: i64) -> Result<(), ScheduleError> {
        if model.n_legs() != self.n_legs() {
            return Err(ScheduleError::LegCountMismatch {
                current: self.n_legs(),
                new: model.n_legs(),
            });
        }
        if from_cycle <= self.first_cycle {
            return Err(ScheduleError::CycleNotScheduled {
                cycle: from_cycle,
                first: self.first_cycle,
                last: self.last_cycle(),
            });
        }
        self.models.push(model);
        let new = self.models.len() - 1;
        if from_cycle <= self.last_cycle() {
            let start = self.index(from_cycle)?;
            for c in &mut self.cycles[start..] {
                c.model = new;
            }
            self.recompute_from(start)?;
        }
        Ok(())
    }

    /// Feedback (Figure 2-5): the event `kind` of `leg` (from 0) in cycle `k` happened, or
    /// will happen, no earlier than `time_s`. The dependent events of cycle `k` and all later
    /// cycles are delayed as the gait's constraints require; a time earlier than scheduled
    /// changes nothing (observations delay the schedule, never advance it).
    pub fn observe(
        &mut self,
        k: i64,
        leg: usize,
        kind: EventKind,
        time_s: f64,
    ) -> Result<(), ScheduleError> {
        let n = self.n_legs();
        if leg >= n {
            return Err(ScheduleError::UnknownLeg {
                leg: leg + 1,
                n_legs: n,
            });
        }
        if !time_s.is_finite() {
            return Err(ScheduleError::NotFinite(time_s));
        }
        let idx = self.index(k)?;
        if idx == 0 {
            return Err(ScheduleError::CycleNotScheduled {
                cycle: k,
                first: self.first_cycle + 1,
                last: self.last_cycle(),
            });
        }
        let slot = match kind {
            EventKind::Touchdown => leg,
            EventKind::LiftOff => n + leg,
        };
        let bound = &mut self.cycles[idx].bounds[slot];
        *bound = bound.oplus(MaxPlus::new(time_s));
        self.recompute_from(idx)
    }

    fn recompute_from(&mut self, start: usize) -> Result<(), ScheduleError> {
        for i in start.max(1)..self.cycles.len() {
            let (before, after) = self.cycles.split_at_mut(i);
            let c = &mut after[0];
            c.events = self.models[c.model].step(&before[i - 1].events, &c.bounds)?;
        }
        Ok(())
    }

    /// Checks every constraint of the gait that scheduled cycle `k` against cycles `k` and
    /// `k − 1`, to within `tol_s`: each flight at least τ_f (Eq. 2-53), each stance at least
    /// τ_g (Eq. 2-57), no event earlier than its predecessor of the last cycle, and each
    /// lift-off after the touchdowns the gait's `P` and `Q` make it wait for (Eq. 2-54,
    /// 2-58, 2-61). Independent of the recursion that computed the events, so that tests
    /// and callers can confirm a schedule after switches and feedback.
    pub fn check_cycle(&self, k: i64, tol_s: f64) -> Result<(), ScheduleError> {
        let m = self.model_of(k)?;
        let cur = self.cycle(k)?;
        let prev = self.cycle(k - 1)?;
        let t = m.timing();
        let n = m.n_legs();
        let violated = |what: String| Err(ScheduleError::ConstraintViolated { cycle: k, what });
        for i in 0..n {
            if cur.touchdown[i] < cur.liftoff[i] + t.flight_time_s - tol_s {
                return violated(format!("leg {}: flight shorter than tau_f", i + 1));
            }
            if cur.liftoff[i] < prev.touchdown[i] + m.ground_time_s() - tol_s {
                return violated(format!("leg {}: stance shorter than tau_g", i + 1));
            }
            if cur.liftoff[i] < prev.liftoff[i] - tol_s
                || cur.touchdown[i] < prev.touchdown[i] - tol_s
            {
                return violated(format!("leg {}: events went back in time", i + 1));
            }
            // P: after this cycle's touchdowns, Q: after the last cycle's
            for (wait, touchdowns, whose) in [(m.p(), cur, "this"), (m.q(), prev, "the last")] {
                for j in 0..n {
                    let w = wait[(i, j)];
                    if w.is_finite() && cur.liftoff[i] < touchdowns.touchdown[j] + w.value() - tol_s
                    {
                        return violated(format!(
                            "leg {} lifted off too soon after leg {}'s touchdown of {whose} cycle",
                            i + 1,
                            j + 1
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The phase of `leg` (from 0) at time `t_s`.
    pub fn leg_phase(&self, leg: usize, t_s: f64) -> Result<LegPhase, ScheduleError> {
        let n = self.n_legs();
        if leg >= n {
            return Err(ScheduleError::UnknownLeg {
                leg: leg + 1,
                n_legs: n,
            });
        }
        let after = self
            .cycles
            .partition_point(|c| c.events.liftoff[leg] <= t_s);
        if after == 0 {
            return Err(self.outside(t_s));
        }
        let i = after - 1;
        let cycle = self.first_cycle + i as i64;
        let events = &self.cycles[i].events;
        if t_s < events.touchdown[leg] {
            return Ok(LegPhase {
                kind: PhaseKind::Flight,
                cycle,
                start_s: events.liftoff[leg],
                end_s: events.touchdown[leg],
            });
        }
        let next = self.cycles.get(i + 1).ok_or_else(|| self.outside(t_s))?;
        Ok(LegPhase {
            kind: PhaseKind::Stance,
            cycle: cycle + 1,
            start_s: events.touchdown[leg],
            end_s: next.events.liftoff[leg],
        })
    }

    /// The gait phase at `t_s` as a fraction of the cycle in `[0, 1)` (Eq. 2-71): with `L(k)`
    /// the earliest lift-off of cycle `k`, `(t - L(k)) / (L(k+1) - L(k))` for
    /// `L(k) ≤ t < L(k+1)`. In the steady state this is `(t / λ) mod 1`; after a switch or a
    /// delay it follows the actual cycles.
    pub fn phase(&self, t_s: f64) -> Result<f64, ScheduleError> {
        let after = self
            .cycles
            .partition_point(|c| c.events.first_liftoff() <= t_s);
        if after == 0 || after == self.cycles.len() {
            return Err(self.outside(t_s));
        }
        let l0 = self.cycles[after - 1].events.first_liftoff();
        let l1 = self.cycles[after].events.first_liftoff();
        Ok(((t_s - l0) / (l1 - l0)).clamp(0.0, 1.0 - f64::EPSILON))
    }

    fn outside(&self, t_s: f64) -> ScheduleError {
        let first = &self.cycles[0].events;
        ScheduleError::OutsideSchedule {
            t_s,
            start_s: first.first_liftoff(),
            end_s: self.cycles.last().expect("nonempty").events.first_liftoff(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Gait, Timing};

    fn tripod() -> Scheduler {
        Scheduler::new(GaitModel::new(Gait::named("tripod").unwrap(), Timing::default()).unwrap())
    }

    fn near(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn starts_in_the_steady_state() {
        let s = tripod();
        let before = s.cycle(-1).unwrap();
        assert!(near(before.touchdown[1], -0.2));
        let p = s.leg_phase(1, 0.0).unwrap();
        assert_eq!(p.kind, PhaseKind::Stance);
        assert!(near(p.start_s, -0.2) && near(p.end_s, 0.8));
        let p = s.leg_phase(0, 0.0).unwrap();
        assert_eq!(p.kind, PhaseKind::Flight);
        assert_eq!(p.cycle, 0);
    }

    #[test]
    fn recursion_advances_by_the_cycle_time() {
        let mut s = tripod();
        s.extend_to_cycle(9).unwrap();
        for k in 1..=9 {
            let prev = s.cycle(k - 1).unwrap().clone();
            let cur = s.cycle(k).unwrap();
            for i in 0..6 {
                assert!(near(cur.liftoff[i] - prev.liftoff[i], 1.6));
                assert!(near(cur.touchdown[i] - prev.touchdown[i], 1.6));
            }
        }
    }

    #[test]
    fn extend_until_covers_the_time() {
        let mut s = tripod();
        s.extend_until(16.0).unwrap();
        for leg in 0..6 {
            s.leg_phase(leg, 16.0).unwrap();
        }
        assert!(s.leg_phase(0, 1000.0).is_err());
    }

    #[test]
    fn phase_is_time_over_cycle_time_in_steady_state() {
        let mut s = tripod();
        s.extend_until(5.0).unwrap();
        for t in [0.0, 0.4, 1.59, 1.6, 3.3, 4.9] {
            let expected = (t / 1.6_f64).fract();
            let got = s.phase(t).unwrap();
            assert!(
                (got - expected).abs() < 1e-9 || (expected > 1.0 - 1e-9 && got < 1e-9),
                "{t}: {got}"
            );
        }
    }

    #[test]
    fn a_held_leg_holds_the_next_leg_set_on_the_ground() {
        let mut s = tripod();
        s.extend_to_cycle(3).unwrap();
        // Leg 1 is held in the air: it touches down at 1.1 s instead of 0.6 s.
        s.observe(0, 0, EventKind::Touchdown, 1.1).unwrap();
        let c0 = s.cycle(0).unwrap();
        for leg in [1, 2, 5] {
            assert!(
                near(c0.liftoff[leg], 1.3),
                "leg {} lifts off at {}",
                leg + 1,
                c0.liftoff[leg]
            );
            // ... so it is still standing when it would have lifted off.
            assert_eq!(s.leg_phase(leg, 1.0).unwrap().kind, PhaseKind::Stance);
        }
        for leg in [3, 4] {
            assert!(near(c0.touchdown[leg], 0.6)); // the rest of its set is unaffected
        }
        // The delay propagates: next cycle leg 1 needs τ_g on the ground (1.1 + 1.0) and
        // the others τ_Δ after set 2 touched down (1.9 + 0.2).
        let c1 = s.cycle(1).unwrap();
        for leg in [0, 3, 4] {
            assert!(near(c1.liftoff[leg], 2.1));
        }
        // An earlier observation changes nothing.
        let before = s.cycle(2).unwrap().clone();
        s.observe(2, 3, EventKind::Touchdown, 0.0).unwrap();
        assert_eq!(s.cycle(2).unwrap(), &before);
    }

    #[test]
    fn feedback_errors() {
        let mut s = tripod();
        assert!(matches!(
            s.observe(-1, 0, EventKind::LiftOff, 0.0),
            Err(ScheduleError::CycleNotScheduled { .. })
        ));
        assert!(matches!(
            s.observe(5, 0, EventKind::LiftOff, 0.0),
            Err(ScheduleError::CycleNotScheduled { .. })
        ));
        assert!(matches!(
            s.observe(0, 6, EventKind::LiftOff, 0.0),
            Err(ScheduleError::UnknownLeg { leg: 7, .. })
        ));
        assert!(matches!(
            s.observe(0, 0, EventKind::LiftOff, f64::NAN),
            Err(ScheduleError::NotFinite(_))
        ));
    }

    #[test]
    fn switching_errors() {
        let mut s = tripod();
        let biped =
            GaitModel::new(Gait::parse("{1} < {2}", 2).unwrap(), Timing::default()).unwrap();
        assert!(matches!(
            s.switch(biped, 1),
            Err(ScheduleError::LegCountMismatch { .. })
        ));
        let wave = GaitModel::new(Gait::named("wave").unwrap(), Timing::default()).unwrap();
        assert!(s.switch(wave, -1).is_err());
    }
}
