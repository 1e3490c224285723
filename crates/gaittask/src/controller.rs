//! The gait controller of Figure 4-1: the max-plus gait scheduler, the continuous-time
//! scheduler (any [`ReferenceGenerator`]; the thesis's is `gait::LinearReference`) and the
//! hand-over of references to the PD trackers that live inside the simulator; with the
//! scheduler's gait switching and, as options, the feedback of actual touchdowns and
//! lift-offs (Figure 2-5) and impact-aware tracking (the thesis's Chapter 6;
//! docs/future-work.md).

use gait::{
    AnyReference, EventAngles, EventKind, GaitModel, LegPhase, PhaseKind, Reference,
    ReferenceGenerator, Scheduler,
};
use hexsim::{LegRef, N_LEGS};
use std::f64::consts::TAU;

use crate::landing::Landing;
pub use crate::terrain_rule::TerrainRule;
use crate::terrain_rule::TerrainSwitcher;
use crate::transition::CommonStance;

/// The gaits of an episode: the first, the switches `(from time, gait)` in time order, and
/// whether actual touchdowns are fed back.
#[derive(Debug, Clone)]
pub struct GaitPlan {
    /// The gait at the start.
    pub initial: GaitModel,
    /// Each applies from the first cycle whose first lift-off is at or after its time (s).
    pub switches: Vec<(f64, GaitModel)>,
    /// Feed actual touchdowns and lift-offs back ([`Controller::observe_contacts`]).
    pub feedback: bool,
    /// With feedback, the longest an event is waited for (s): a leg that has not landed by
    /// then counts as landed, a lift-off is no longer held, so that a leg that cannot reach
    /// the ground (over a dip, or the body held too high) or leave it does not stop the gait.
    pub max_delay_s: f64,
    /// With feedback, the rate (rad/s) at which a leg still in the air after its scheduled
    /// touchdown seeks the ground ([`Late::seeking`]); None: its stance's rate ([`Late::lead`]).
    pub seek_rate_rad_s: Option<f64>,
    /// Through each switch's transition the legs on the ground turn at one common rate
    /// ([`CommonStance`]); false: each stance is the generator's (Eq. 2-72).
    pub common_stance_rate: bool,
    /// Each leg's event angles shift by where its tip last met the ground ([`Landing`]), so
    /// that it lands on schedule; false: the generator's angles.
    pub land_on_schedule: bool,
    /// Switching decided by the ground ahead ([`TerrainRule`]); None: only `switches`.
    pub terrain_rule: Option<TerrainRule>,
}

impl GaitPlan {
    /// The plan's schedule before any feedback: the first gait's steady state, each switch
    /// from the first cycle whose first lift-off is at or after its time.
    pub fn open_loop(&self) -> Scheduler {
        let mut scheduler = Scheduler::new(self.initial.clone());
        for (at_s, gait) in &self.switches {
            // the plan's times are finite and its gaits valid and of the same legs
            scheduler.extend_until(*at_s).expect("a finite switch time");
            let mut k = scheduler.first_cycle() + 1;
            while scheduler
                .cycle(k)
                .map_or(true, |c| c.first_liftoff() < *at_s)
            {
                if k >= scheduler.last_cycle() {
                    scheduler
                        .extend_to_cycle(k + 1)
                        .expect("a valid gait model");
                }
                k += 1;
            }
            scheduler
                .switch(gait.clone(), k)
                .expect("the plan's gaits have the robot's legs");
            // the stances a switch's transition can overlap end by the cycle after it
            scheduler
                .extend_to_cycle(k + 1)
                .expect("a valid gait model");
        }
        scheduler
    }

    /// One gait throughout, open loop (the thesis).
    pub fn fixed(gait: GaitModel) -> Self {
        Self {
            initial: gait,
            switches: Vec::new(),
            feedback: false,
            max_delay_s: 0.5,
            seek_rate_rad_s: None,
            common_stance_rate: false,
            land_on_schedule: false,
            terrain_rule: None,
        }
    }
}

/// Impact-aware tracking (the thesis's Chapter 6: "applying e.g. zero-torque control can
/// prevent large spikes"): from the moment a leg's tip touches the ground its drive's
/// torque is held within `limit_nm` for `hold_s`, or until the tip's normal force first
/// reaches `end_force_n` if that is sooner (the leg then carries the body), then the limit
/// rises linearly to `full_nm` over `ramp_s`, after which the PD acts alone again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactWindow {
    /// How long the limit holds after touchdown (s).
    pub hold_s: f64,
    /// The torque limit while it holds (N m); 0: the leg coasts.
    pub limit_nm: f64,
    /// How long the limit takes to rise back (s).
    pub ramp_s: f64,
    /// Where the rise ends (N m): the drive's stall torque at its voltage limit.
    pub full_nm: f64,
    /// The normal force that ends the hold (N); ∞: the hold lasts `hold_s`.
    pub end_force_n: f64,
}

impl ImpactWindow {
    /// The torque limit `since_s` after a touchdown whose tip was first loaded to
    /// `end_force_n` `loaded_s` after it (∞: not yet).
    fn limit(&self, since_s: f64, loaded_s: f64) -> f64 {
        let rising = since_s - self.hold_s.min(loaded_s);
        if rising < 0.0 {
            self.limit_nm
        } else if rising < self.ramp_s {
            self.limit_nm + (self.full_nm - self.limit_nm) * rising / self.ramp_s
        } else {
            f64::INFINITY
        }
    }
}

/// The shortest time out of contact before a contact counts as a touchdown (s): shorter
/// ones are bounces (a loaded leg skips along the ground as it lifts off, a landing leg
/// rebounds).
pub const MIN_FLIGHT_S: f64 = 0.1;

/// Each leg's last touchdown as contact shows it: a contact that begins after at least
/// [`MIN_FLIGHT_S`] in the air. At the start every leg stands and none has touched down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touchdowns {
    in_contact: [bool; N_LEGS],
    lifted_s: [f64; N_LEGS],
    last_s: [f64; N_LEGS],
    latest_s: f64,
}

impl Default for Touchdowns {
    fn default() -> Self {
        Self {
            in_contact: [true; N_LEGS],
            lifted_s: [f64::NEG_INFINITY; N_LEGS],
            last_s: [f64::NEG_INFINITY; N_LEGS],
            latest_s: f64::NEG_INFINITY,
        }
    }
}

impl Touchdowns {
    /// The contacts at `t_s`.
    pub fn observe(&mut self, t_s: f64, in_contact: [bool; N_LEGS]) {
        for (leg, &contact) in in_contact.iter().enumerate() {
            match (self.in_contact[leg], contact) {
                (true, false) => self.lifted_s[leg] = t_s,
                (false, true) if t_s - self.lifted_s[leg] >= MIN_FLIGHT_S => {
                    self.last_s[leg] = t_s;
                    self.latest_s = t_s;
                }
                _ => {}
            }
        }
        self.in_contact = in_contact;
    }

    /// When `leg` last touched down (s; −∞: not yet).
    pub fn last_s(&self, leg: usize) -> f64 {
        self.last_s[leg]
    }

    /// The latest touchdown of any leg (s; −∞: none yet).
    pub fn latest_s(&self) -> f64 {
        self.latest_s
    }
}

/// A touchdown that feedback is waiting for: the flight of cycle `flight_cycle` was due to
/// end at `due_s`; until the leg lands its reference keeps turning at `rate_rad_s` (its
/// stance's rate) past the flight's end angle, so that a leg held above the ground reaches
/// it, and the stance after gives that lead back evenly by its lift-off.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Late {
    flight_cycle: i64,
    due_s: f64,
    rate_rad_s: f64,
    /// Seeking the ground ([`Late::seeking`]): when the tip touched in the stance, and the
    /// lead then; None: not yet (or not seeking).
    touched: Option<(f64, f64)>,
}

impl Late {
    /// The lead (rad) over the generator's reference of a leg in `phase` at `t_s`.
    fn lead(&self, phase: &LegPhase, t_s: f64) -> f64 {
        match phase.kind {
            PhaseKind::Flight if phase.cycle == self.flight_cycle => {
                self.rate_rad_s * (t_s - self.due_s).max(0.0)
            }
            PhaseKind::Stance if phase.cycle == self.flight_cycle + 1 => {
                let landed = self.rate_rad_s * (phase.start_s - self.due_s).max(0.0);
                landed * (1.0 - phase.progress(t_s))
            }
            _ => 0.0,
        }
    }

    /// The lead (rad) and its rate (rad/s) of a leg that seeks the ground at `rate_rad_s`,
    /// in `phase` at `t_s`, `generated` the generator's reference there: it grows from the
    /// due touchdown on until the tip touches, but never takes the reference past pointing
    /// straight down (`2π k` in the stance that ends with lift-off `k`, where the tip is
    /// lowest: turning on would lift it), and after the touch it is given back linearly by
    /// the stance's lift-off.
    fn seeking(&self, phase: &LegPhase, t_s: f64, generated: &Reference) -> (f64, f64) {
        let grown = |t: f64| self.rate_rad_s * (t - self.due_s).max(0.0);
        match phase.kind {
            PhaseKind::Flight if phase.cycle == self.flight_cycle => (
                grown(t_s),
                if t_s > self.due_s {
                    self.rate_rad_s
                } else {
                    0.0
                },
            ),
            PhaseKind::Stance if phase.cycle == self.flight_cycle + 1 => match self.touched {
                Some((touched_s, lead)) => {
                    let left = phase.end_s - touched_s;
                    (lead * ((phase.end_s - t_s) / left).max(0.0), -lead / left)
                }
                None => {
                    let down = (TAU * phase.cycle as f64 - generated.angle_rad).max(0.0);
                    if grown(t_s) <= down {
                        (grown(t_s), self.rate_rad_s)
                    } else {
                        // held pointing down while the stance's reference comes up to it
                        (
                            down,
                            if down > 0.0 {
                                -generated.rate_rad_s
                            } else {
                                0.0
                            },
                        )
                    }
                }
            },
            _ => (0.0, 0.0),
        }
    }
}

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

    /// Tells the controller which legs touch the ground at `t_s` (after each step) and the
    /// tips' normal forces (N): with impact-aware tracking it notes each touchdown and when
    /// the tip is loaded, with feedback on it tells the schedule.
    pub fn observe_contacts(
        &mut self,
        t_s: f64,
        in_contact: [bool; N_LEGS],
        normal_n: [f64; N_LEGS],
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
                r.torque_limit_nm = w.limit(since_s, self.loaded_s[leg]);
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
