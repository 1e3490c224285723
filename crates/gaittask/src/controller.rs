//! The gait controller of Figure 4-1: the max-plus gait scheduler, the continuous-time
//! scheduler (any [`ReferenceGenerator`]; the thesis's is `gait::LinearReference`) and the
//! hand-over of references to the PD trackers that live inside the simulator; with the
//! scheduler's gait switching and, as options, the feedback of actual touchdowns and
//! lift-offs (Figure 2-5) and impact-aware tracking (the thesis's Chapter 6;
//! docs/future-work.md). The episode's gait plan is in controller/plan.rs, the feedback's
//! late touchdowns in controller/late.rs, the touchdowns and the impact window in
//! controller/impact.rs.

use gait::{
    AnyReference, EventAngles, EventKind, LegPhase, PhaseKind, Reference, ReferenceGenerator,
    Scheduler,
};
use hexsim::{BETA, LegRef, N_LEGS, Vec9, phi};

use crate::landing::Landing;
pub use crate::terrain_rule::TerrainRule;
use crate::terrain_rule::TerrainSwitcher;
use crate::transition::CommonStance;

mod impact;
mod late;
mod plan;

pub use impact::{ImpactWindow, MIN_FLIGHT_S, Touchdowns};
use late::Late;
pub use plan::GaitPlan;

/// A reference before the generator fills it in.
const UNSET: Reference = Reference {
    angle_rad: 0.0,
    rate_rad_s: 0.0,
};

/// Scheduler plus reference generator, driven by time.
#[derive(Debug, Clone)]
pub struct Controller<R: ReferenceGenerator = AnyReference> {
    scheduler: Scheduler,
    reference: R,
    /// The earliest lift-off of the last scheduled cycle: times before it need no extension.
    scheduled_until_s: f64,
    /// Each leg's last phase, reused while the time stays inside it (the simulator asks
    /// many times per phase).
    phases: [Option<LegPhase>; N_LEGS],
    /// With feedback: whether each leg has touched the ground since its last scheduled
    /// lift-off.
    landed: Option<[bool; N_LEGS]>,
    /// With feedback: each leg's last late touchdown.
    late: [Option<Late>; N_LEGS],
    /// With feedback: the flight cycle in which each leg's tip was last seen off the ground.
    lifted: [Option<i64>; N_LEGS],
    /// With feedback: each leg's last late lift-off, by flight cycle, and when it was due.
    lift_due: [Option<(i64, f64)>; N_LEGS],
    /// With feedback: the longest wait for a touchdown (s).
    max_delay_s: f64,
    /// With feedback: the rate at which a late leg seeks the ground (rad/s), if it does.
    seek_rate_rad_s: Option<f64>,
    /// Impact-aware tracking, when on.
    impact: Option<ImpactWindow>,
    /// The legs' touchdowns, from contact.
    touchdowns: Touchdowns,
    /// With impact-aware tracking: how long after its last touchdown each leg's normal force
    /// first reached the window's `end_force_n` (∞: not yet).
    loaded_s: [f64; N_LEGS],
    /// With impact-aware tracking: each leg's hold limit since its last touchdown (N m).
    hold_nm: [f64; N_LEGS],
    /// The common stance rate through switches, when on and the plan switches.
    common_stance: Option<CommonStance>,
    /// The legs' shifts that land them on schedule, when on.
    landing: Option<Landing>,
    /// The terrain rule's state, when the plan has one.
    terrain: Option<TerrainSwitcher>,
}

impl<R: ReferenceGenerator> Controller<R> {
    /// A controller in the steady state of the plan's first gait (legs of the first set lift
    /// off at t = 0), switching as planned, with the reference generator `reference`.
    pub fn new(plan: GaitPlan, reference: R) -> Self {
        let (feedback, max_delay_s, seek_rate_rad_s) =
            (plan.feedback, plan.max_delay_s, plan.seek_rate_rad_s);
        let scheduler = plan.open_loop();
        let common_stance = (plan.common_stance_rate
            && (!plan.switches.is_empty() || plan.terrain_rule.is_some()))
        .then(|| CommonStance::new(&scheduler));
        let scheduled_until_s = scheduler
            .cycle(scheduler.last_cycle())
            .expect("the last cycle is scheduled")
            .first_liftoff();
        Self {
            scheduler,
            reference,
            scheduled_until_s,
            phases: [None; N_LEGS],
            // at the start every leg stands
            landed: feedback.then_some([true; N_LEGS]),
            late: [None; N_LEGS],
            lifted: [None; N_LEGS],
            lift_due: [None; N_LEGS],
            max_delay_s,
            seek_rate_rad_s,
            impact: None,
            touchdowns: Touchdowns::default(),
            loaded_s: [f64::INFINITY; N_LEGS],
            hold_nm: [f64::INFINITY; N_LEGS],
            common_stance,
            landing: plan.land_on_schedule.then(Landing::default),
            terrain: plan
                .terrain_rule
                .map(|rule| TerrainSwitcher::new(rule, plan.initial.clone())),
        }
    }

    /// The same with impact-aware tracking.
    pub fn with_impact(mut self, impact: Option<ImpactWindow>) -> Self {
        self.impact = impact;
        self
    }

    /// New lift-off and touchdown angles from `t_s` on, as the thesis's policy sets them at
    /// each sample (Section 5-4); the reference generator decides what they change.
    pub fn set_angles(&mut self, angles: EventAngles, t_s: f64) {
        self.extend(t_s);
        let phases: [LegPhase; N_LEGS] = std::array::from_fn(|leg| self.leg_phase(leg, t_s));
        self.reference.retarget(angles, t_s, &phases);
    }

    /// Tells the controller which legs touch the ground at `t_s` (after each step), the tips'
    /// normal forces (N) and the coordinates `q`: with impact-aware tracking it notes each
    /// touchdown, its hold's limit (by the leg's absolute angle `θ = β − φ_i`) and when the
    /// tip is loaded, with feedback on it tells the schedule.
    pub fn observe_contacts(
        &mut self,
        t_s: f64,
        in_contact: [bool; N_LEGS],
        normal_n: [f64; N_LEGS],
        q: &Vec9,
    ) {
        if self.impact.is_none() && self.landing.is_none() {
            self.feed_back(t_s, in_contact);
            return;
        }
        let before: [f64; N_LEGS] = std::array::from_fn(|leg| self.touchdowns.last_s(leg));
        self.touchdowns.observe(t_s, in_contact);
        let landed: [bool; N_LEGS] =
            std::array::from_fn(|leg| self.touchdowns.last_s(leg) != before[leg]);
        if let Some(w) = self.impact {
            for (leg, loaded) in self.loaded_s.iter_mut().enumerate() {
                if landed[leg] {
                    *loaded = f64::INFINITY;
                    self.hold_nm[leg] = w.hold_limit(q[BETA] - q[phi(leg)]);
                }
                if loaded.is_infinite() && in_contact[leg] && normal_n[leg] >= w.end_force_n {
                    *loaded = t_s - self.touchdowns.last_s(leg);
                }
            }
        }
        if self.landing.is_some() && landed.contains(&true) {
            self.shift_landings(t_s, landed);
        }
        self.feed_back(t_s, in_contact);
    }

    /// Tells [`Landing`] where the references of the legs that have just `landed` stood.
    fn shift_landings(&mut self, t_s: f64, landed: [bool; N_LEGS]) {
        let refs = self.references(t_s);
        for leg in (0..N_LEGS).filter(|&leg| landed[leg]) {
            let phase = self.leg_phase(leg, t_s);
            let flight_cycle = match phase.kind {
                PhaseKind::Flight => phase.cycle,
                // a late landing, not a tip that lost the ground mid-stance and found it again
                PhaseKind::Stance if phase.progress(t_s) < 0.5 => phase.cycle - 1,
                PhaseKind::Stance => continue,
            };
            let Ok(events) = self.scheduler.cycle(flight_cycle) else {
                continue;
            };
            let flight = LegPhase {
                kind: PhaseKind::Flight,
                cycle: flight_cycle,
                start_s: events.liftoff[leg],
                end_s: events.touchdown[leg],
            };
            let end_rad = self
                .reference
                .reference(leg, &flight, flight.end_s)
                .angle_rad;
            if let Some(landing) = &mut self.landing {
                landing.touched_down(leg, flight_cycle, end_rad, refs[leg].angle_rad);
            }
        }
    }

    /// With feedback on: a leg still in the air after its scheduled touchdown delays that
    /// touchdown to `t_s`, and with it the events that depend on it (Figure 2-5: a leg
    /// stopped in the air keeps the legs that follow it on the ground), and its reference
    /// keeps moving towards the ground ([`Late`]); a leg whose tip has not left the ground
    /// since its scheduled lift-off delays that lift-off to `t_s` (and so its touchdown, by
    /// τ_f at least). Each waits at most `max_delay_s`. Observations only ever delay the
    /// schedule.
    fn feed_back(&mut self, t_s: f64, in_contact: [bool; N_LEGS]) {
        let Some(mut landed) = self.landed else {
            return;
        };
        self.extend(t_s);
        let mut delayed = false;
        for (leg, &contact) in in_contact.iter().enumerate() {
            let phase = self
                .scheduler
                .leg_phase(leg, t_s)
                .expect("schedule extended past t");
            match phase.kind {
                PhaseKind::Flight => {
                    landed[leg] = contact;
                    if !contact {
                        self.lifted[leg] = Some(phase.cycle);
                    } else if self.lifted[leg] != Some(phase.cycle) {
                        // the tip has not left the ground since the scheduled lift-off
                        let due = match self.lift_due[leg] {
                            Some((cycle, due)) if cycle == phase.cycle => due,
                            _ => phase.start_s,
                        };
                        self.lift_due[leg] = Some((phase.cycle, due));
                        if t_s - due <= self.max_delay_s {
                            self.scheduler
                                .observe(phase.cycle, leg, EventKind::LiftOff, t_s)
                                .expect("a scheduled cycle and a finite time");
                            delayed = true;
                        }
                    }
                }
                PhaseKind::Stance if landed[leg] || contact => {
                    landed[leg] = true;
                    if contact {
                        self.touched(leg, &phase, t_s);
                    }
                }
                // the initial condition's events are given, not scheduled
                PhaseKind::Stance if phase.cycle - 1 <= self.scheduler.first_cycle() => {}
                PhaseKind::Stance => {
                    // the touchdown of the flight before this stance is late
                    let flight_cycle = phase.cycle - 1;
                    let late = match self.late[leg] {
                        Some(l) if l.flight_cycle == flight_cycle => l,
                        _ => Late {
                            flight_cycle,
                            due_s: phase.start_s,
                            rate_rad_s: self.seek_rate_rad_s.unwrap_or_else(|| {
                                (self.reference.reference(leg, &phase, t_s).rate_rad_s).max(0.0)
                            }),
                            touched: None,
                        },
                    };
                    self.late[leg] = Some(late);
                    if t_s - late.due_s > self.max_delay_s {
                        // waited long enough: the leg counts as landed
                        landed[leg] = true;
                        continue;
                    }
                    self.scheduler
                        .observe(flight_cycle, leg, EventKind::Touchdown, t_s)
                        .expect("a scheduled cycle and a finite time");
                    delayed = true;
                }
            }
        }
        self.landed = Some(landed);
        if delayed {
            if let Some(common) = &mut self.common_stance {
                common.refresh(&self.scheduler);
            }
            self.phases = [None; N_LEGS];
            self.scheduled_until_s = f64::NEG_INFINITY;
            self.extend(t_s);
        }
    }

    /// A seeking leg's tip has touched the ground in its stance `phase` at `t_s`: its lead
    /// from then on is given back ([`Late::seeking`]).
    fn touched(&mut self, leg: usize, phase: &LegPhase, t_s: f64) {
        let Some(late) = self.late[leg] else {
            return;
        };
        if self.seek_rate_rad_s.is_none()
            || late.touched.is_some()
            || late.flight_cycle != phase.cycle - 1
        {
            return;
        }
        let phases: [LegPhase; N_LEGS] = std::array::from_fn(|l| self.leg_phase(l, t_s));
        let mut generated = [UNSET; N_LEGS];
        self.generate(&phases, t_s, &mut generated);
        let (lead, _) = late.seeking(phase, t_s, &generated[leg]);
        self.late[leg] = Some(Late {
            touched: Some((t_s, lead)),
            ..late
        });
    }

    /// Tells the controller where the body's centre is (`x_m`, m) at `t_s` (after each step):
    /// with a terrain rule, a change of the ground ahead switches the gait from the first
    /// cycle that has not begun.
    pub fn observe_position(&mut self, t_s: f64, x_m: f64) {
        let Some(terrain) = &mut self.terrain else {
            return;
        };
        let Some(gait) = terrain.decide(&self.scheduler, t_s, x_m) else {
            return;
        };
        self.extend(t_s);
        let mut k = self.scheduler.first_cycle() + 1;
        while self
            .scheduler
            .cycle(k)
            .map_or(true, |c| c.first_liftoff() <= t_s)
        {
            self.scheduler
                .extend_to_cycle(k + 1)
                .expect("a valid gait model");
            k += 1;
        }
        self.scheduler
            .switch(gait, k)
            .expect("the rule's gaits have the robot's legs");
        self.scheduler
            .extend_to_cycle(k + 1)
            .expect("a valid gait model");
        if let Some(t) = &mut self.terrain {
            t.switched_at(k);
        }
        if self.common_stance.is_some() {
            self.common_stance = Some(CommonStance::new(&self.scheduler));
        }
        self.phases = [None; N_LEGS];
        self.scheduled_until_s = f64::NEG_INFINITY;
        self.extend(t_s);
    }

    /// The schedule.
    pub fn scheduler(&self) -> &Scheduler {
        &self.scheduler
    }

    /// The gait phase at `t_s` in [0, 1) (Eq. 2-71).
    pub fn phase(&mut self, t_s: f64) -> f64 {
        self.extend(t_s);
        self.scheduler.phase(t_s).expect("schedule extended past t")
    }

    fn extend(&mut self, t_s: f64) {
        if t_s < self.scheduled_until_s {
            return;
        }
        // Simulation times are finite (the simulator reports a blow-up otherwise) and the gait
        // model is valid, so extending cannot fail.
        self.scheduler
            .extend_until(t_s)
            .expect("finite time and a valid gait model");
        self.scheduled_until_s = self
            .scheduler
            .cycle(self.scheduler.last_cycle())
            .expect("the last cycle is scheduled")
            .first_liftoff();
    }

    /// The references of the six legs at `t_s` (Eq. 2-72).
    pub fn references(&mut self, t_s: f64) -> [LegRef; N_LEGS] {
        let mut refs = [LegRef::default(); N_LEGS];
        self.references_into(t_s, &mut refs);
        refs
    }

    /// [`Controller::references`] written into `refs` (the simulator's evaluation: no copy).
    pub fn references_into(&mut self, t_s: f64, refs: &mut [LegRef; N_LEGS]) {
        self.extend(t_s);
        // filled in place (an array built by `from_fn` is copied out whole)
        let mut phases = [self.leg_phase(0, t_s); N_LEGS];
        for (leg, p) in phases.iter_mut().enumerate().skip(1) {
            *p = self.leg_phase(leg, t_s);
        }
        let mut generated = [UNSET; N_LEGS];
        self.generate(&phases, t_s, &mut generated);
        for (r, g) in refs.iter_mut().zip(&generated) {
            *r = LegRef {
                angle_rad: g.angle_rad,
                rate_rad_s: g.rate_rad_s,
                torque_limit_nm: f64::INFINITY,
            };
        }
        // the options' work only where they are on
        if let Some(landing) = &self.landing {
            for (leg, r) in refs.iter_mut().enumerate() {
                r.angle_rad += landing.shift(leg, &phases[leg], t_s);
                r.rate_rad_s += landing.rate(leg, &phases[leg]);
            }
        }
        if self.landed.is_some() {
            for (leg, r) in refs.iter_mut().enumerate() {
                match (self.late[leg], self.seek_rate_rad_s) {
                    (Some(late), Some(_)) => {
                        let (lead, rate) = late.seeking(&phases[leg], t_s, &generated[leg]);
                        r.angle_rad += lead;
                        r.rate_rad_s += rate;
                    }
                    (Some(late), None) => r.angle_rad += late.lead(&phases[leg], t_s),
                    (None, _) => {}
                }
            }
        }
        if let Some(w) = self.impact {
            for (leg, r) in refs.iter_mut().enumerate() {
                let since_s = t_s - self.touchdowns.last_s(leg);
                r.torque_limit_nm = w.limit(since_s, self.loaded_s[leg], self.hold_nm[leg]);
            }
        }
    }

    /// The generator's references for `phases` at `t_s`, with the common stance rate through
    /// switches where it is on: what the options' leads and limits are added to.
    fn generate(&self, phases: &[LegPhase; N_LEGS], t_s: f64, out: &mut [Reference; N_LEGS]) {
        self.reference.references(phases, t_s, out);
        if let Some(common) = &self.common_stance {
            common.apply(&self.scheduler, &self.reference, phases, t_s, out);
        }
    }

    /// The scheduled phase of `leg` at `t_s` (the schedule extended past it), cached.
    fn leg_phase(&mut self, leg: usize, t_s: f64) -> LegPhase {
        match self.phases[leg] {
            Some(p) if p.start_s <= t_s && t_s < p.end_s => p,
            _ => {
                let p = self
                    .scheduler
                    .leg_phase(leg, t_s)
                    .expect("schedule extended past t");
                self.phases[leg] = Some(p);
                p
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests;
