//! One episode: the controller drives the simulator for a given time from a start state
//! (Table 5-3), and the measures are accumulated.

use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use gait::{EventAngles, ReferenceGenerator, ReferenceKind, Scheduler};
use hexsim::{
    Accumulator, LegRef, Measures, Model, N_LEGS, SimError, SimState, Simulator, StepReport, Vec9,
};
use hexsim::{BETA, NQ, X, Z, phi};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use serde::{Deserialize, Serialize};

use crate::config::{EpisodeConfig, SimulateConfig, StartState};
use crate::controller::{Controller, Touchdowns};

/// The start state of Table 5-3: height `z0` (m), everything else zero; with a seed, the
/// velocities ẋ, ż, β̇ and each leg's speed are drawn from N(0, σ²) (Section 5-1: z and β are
/// not randomised because the loaded contact springs would launch the robot).
pub fn start_state(z0: f64, sigma: f64, seed: Option<u64>) -> SimState {
    let mut s = SimState::at_rest(z0);
    if let Some(seed) = seed {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let normal = Normal::new(0.0, sigma).expect("sigma is validated non-negative and finite");
        let mut v = Vec9::zeros();
        for idx in [X, Z, BETA].into_iter().chain((0..hexsim::N_LEGS).map(phi)) {
            v[idx] = normal.sample(&mut rng);
        }
        s.v = v;
    }
    s
}

/// Puts the legs of `state` on their references `refs` (angle and rate), lowers or raises
/// the body until the lowest tip just touches flat ground at height 0, and moves the body
/// forward at the speed at which that leg rolls without slipping; the velocities already in
/// `state` (a randomised start) are added.
pub fn place_on_reference(state: &mut SimState, model: &Model, refs: [LegRef; N_LEGS]) {
    let l = model.params().legs.length_m;
    let mut lowest = (f64::NEG_INFINITY, 0.0);
    for (i, r) in refs.iter().enumerate() {
        state.q[phi(i)] = r.angle_rad;
        state.v[phi(i)] += r.rate_rad_s;
        // the tip lies l cos φ below the hinge (β = 0); it rolls at l cos φ φ̇ backwards
        let reach = l * r.angle_rad.cos();
        if reach > lowest.0 {
            lowest = (reach, l * r.angle_rad.cos() * r.rate_rad_s);
        }
    }
    state.q[Z] = lowest.0;
    state.q[BETA] = 0.0;
    state.v[X] += lowest.1;
}

/// The start state of an episode of `controller` on `model`: Table 5-3's
/// ([`start_state`]), on the references at t = 0 with [`StartState::OnReference`].
pub fn initial_state<R: ReferenceGenerator>(
    episode: &EpisodeConfig,
    seed: Option<u64>,
    model: &Model,
    controller: &mut Controller<R>,
) -> SimState {
    let mut state = start_state(episode.start_height_m, episode.start_sigma, seed);
    if episode.start == StartState::OnReference {
        let refs = controller.references(state.t);
        place_on_reference(&mut state, model, refs);
    }
    state
}

/// Steps `state` to `t_end` under `controller` — its references drive the legs, and the
/// legs' contacts go back to its schedule after every step (which it uses only with feedback
/// on) — calling `observe(before, report, after)` after every step.
pub fn drive<R: ReferenceGenerator>(
    sim: &mut Simulator,
    controller: &mut Controller<R>,
    state: &mut SimState,
    t_end: f64,
    mut observe: impl FnMut(&SimState, &StepReport, &SimState) -> Result<(), SimError>,
) -> Result<(), SimError> {
    while state.t < t_end {
        let before = state.clone();
        let report = sim.step(state, t_end, |t, out| controller.references_into(t, out))?;
        observe(&before, &report, state)?;
        let normal_n = report.contact_forces.map(|f| f.y);
        controller.observe_contacts(
            state.t,
            state.anchors.map(|a| a.is_some()),
            normal_n,
            &state.q,
        );
        controller.observe_position(state.t, state.q[0]);
    }
    Ok(())
}

/// Simulates `duration_s` from `state`, setting the controller's angles at the times of
/// `changes` (in time order), calling `observe(before, report, after)` after each integrator
/// step, and returns the measures (steady-state ones from `settle_s` on).
pub fn run<R: ReferenceGenerator>(
    sim: &mut Simulator,
    controller: &mut Controller<R>,
    state: &mut SimState,
    duration_s: f64,
    settle_s: f64,
    changes: &[(f64, EventAngles)],
    mut observe: impl FnMut(&SimState, &StepReport, &SimState),
) -> Result<Measures, SimError> {
    let model = Arc::clone(sim.model());
    let mut acc = Accumulator::new(&model, state, settle_s);
    let t_end = state.t + duration_s;
    let mut changes = changes.iter();
    loop {
        let change = changes.next();
        let until = change.map_or(t_end, |(at_s, _)| *at_s);
        drive(sim, controller, state, until, |before, report, after| {
            acc.record(&model, before, report, after)?;
            observe(before, report, after);
            Ok(())
        })?;
        match change {
            Some((_, angles)) => controller.set_angles(*angles, state.t),
            None => break,
        }
    }
    Ok(acc.finish())
}

/// The trajectory columns of the generalized coordinates q, in order (the velocities follow
/// as `x_dot`, `z_dot`, `beta_dot`, `phi_dot1` … `phi_dot6`).
pub const Q_COLUMNS: [&str; NQ] = [
    "x", "z", "beta", "phi1", "phi2", "phi3", "phi4", "phi5", "phi6",
];

/// A trajectory as `trajectory.csv` text: t, q, q̇, reference angles, voltages, power, contact
/// flags, body clearance and the ground forces on the tips (N): a row at every multiple of
/// `interval_s` of simulated time, whatever the integrator's steps.
#[derive(Debug, Clone)]
pub struct Trajectory {
    csv: String,
    interval_s: f64,
    /// Rows written.
    n: u64,
    next_t: f64,
}

impl Trajectory {
    /// A recorder of a row every `interval_s` (s).
    pub fn new(interval_s: f64) -> Self {
        let mut cols = vec!["t".to_string()];
        cols.extend(Q_COLUMNS.map(String::from));
        let legs = |name: &'static str| (1..=hexsim::N_LEGS).map(move |i| format!("{name}{i}"));
        cols.extend(["x_dot".to_string(), "z_dot".into(), "beta_dot".into()]);
        cols.extend(legs("phi_dot"));
        cols.extend(legs("phi_ref"));
        cols.extend(legs("u"));
        cols.push("power".into());
        cols.extend(legs("contact"));
        cols.push("body_clearance".into());
        cols.extend(legs("fx"));
        cols.extend(legs("fz"));
        Self {
            csv: cols.join(",") + "\n",
            interval_s,
            n: 0,
            next_t: 0.0,
        }
    }

    /// Adds the rows due within the step from `before` to `after`: t, q and q̇ interpolated
    /// linearly to each row's time, the other columns from the step's report (its start).
    pub fn record(&mut self, before: &SimState, r: &StepReport, after: &SimState) {
        // a row due a hair after the step's end belongs to the next step
        while self.next_t < after.t - 1e-12 {
            let t = self.next_t;
            let w = ((t - before.t) / (after.t - before.t)).clamp(0.0, 1.0);
            self.row(
                t,
                &before.q.lerp(&after.q, w),
                &before.v.lerp(&after.v, w),
                r,
            );
            self.n += 1;
            self.next_t = self.n as f64 * self.interval_s;
        }
    }

    fn row(&mut self, t: f64, q: &Vec9, v: &Vec9, r: &StepReport) {
        let out = &mut self.csv;
        write!(out, "{t:.6}").expect("write to String");
        for k in 0..NQ {
            write!(out, ",{:.9}", q[k]).expect("write to String");
        }
        for k in 0..NQ {
            write!(out, ",{:.9}", v[k]).expect("write to String");
        }
        for x in r.references {
            write!(out, ",{x:.9}").expect("write to String");
        }
        for u in r.voltages_v {
            write!(out, ",{u:.6}").expect("write to String");
        }
        write!(out, ",{:.6}", r.power_w).expect("write to String");
        for c in r.in_contact {
            write!(out, ",{}", u8::from(c)).expect("write to String");
        }
        write!(out, ",{:.9}", r.body_clearance_m).expect("write to String");
        for f in r.contact_forces {
            write!(out, ",{:.4}", f.x).expect("write to String");
        }
        for f in r.contact_forces {
            write!(out, ",{:.4}", f.y).expect("write to String");
        }
        out.push('\n');
    }

    /// The CSV text.
    pub fn into_csv(self) -> String {
        self.csv
    }
}

/// How long after a leg's touchdown its motor's power counts as the touchdown's (s).
pub const TOUCHDOWN_WINDOW_S: f64 = 0.05;

/// The largest electrical power a leg's motor draws within [`TOUCHDOWN_WINDOW_S`] after
/// its touchdown (from contact, [`Touchdowns`]), over the steps from `from_s` on: the
/// impact's spike that impact-aware tracking is for.
#[derive(Debug, Clone)]
pub struct TouchdownPeak {
    from_s: f64,
    touchdowns: Touchdowns,
    peak_w: f64,
}

impl TouchdownPeak {
    /// Counting from `from_s` (s).
    pub fn new(from_s: f64) -> Self {
        Self {
            from_s,
            touchdowns: Touchdowns::default(),
            peak_w: 0.0,
        }
    }

    /// Takes one step's report.
    pub fn record(&mut self, r: &StepReport) {
        self.touchdowns.observe(r.t_s, r.in_contact);
        if r.t_s < self.from_s || r.t_s - self.touchdowns.latest_s() > TOUCHDOWN_WINDOW_S {
            return;
        }
        for leg in 0..N_LEGS {
            if r.t_s - self.touchdowns.last_s(leg) <= TOUCHDOWN_WINDOW_S {
                self.peak_w = self.peak_w.max(r.motor_power_w[leg]);
            }
        }
    }

    /// The peak (W).
    pub fn peak_w(&self) -> f64 {
        self.peak_w
    }
}

/// Each leg's contact changes over an episode: `(t, in contact after)` in time order.
#[derive(Debug, Clone)]
pub struct ContactLog {
    in_contact: [bool; N_LEGS],
    changes: [Vec<(f64, bool)>; N_LEGS],
}

impl Default for ContactLog {
    fn default() -> Self {
        Self {
            in_contact: [true; N_LEGS],
            changes: Default::default(),
        }
    }
}

impl ContactLog {
    /// Takes one step's report (its contacts are those at its start).
    pub fn record(&mut self, r: &StepReport) {
        for leg in 0..N_LEGS {
            if r.in_contact[leg] != self.in_contact[leg] {
                self.changes[leg].push((r.t_s, r.in_contact[leg]));
            }
        }
        self.in_contact = r.in_contact;
    }

    /// The first change of `leg` to `contact` in `[from_s, to_s)`.
    fn first(&self, leg: usize, contact: bool, from_s: f64, to_s: f64) -> Option<f64> {
        self.changes[leg]
            .iter()
            .find(|&&(t, c)| c == contact && t >= from_s && t < to_s)
            .map(|&(t, _)| t)
    }

    /// The last change of `leg` to `contact` in `(from_s, to_s]`.
    fn last(&self, leg: usize, contact: bool, from_s: f64, to_s: f64) -> Option<f64> {
        self.changes[leg]
            .iter()
            .rev()
            .find(|&&(t, c)| c == contact && t > from_s && t <= to_s)
            .map(|&(t, _)| t)
    }

    /// Whether `leg` is in contact at `t_s` (after the changes at it).
    fn at(&self, leg: usize, t_s: f64) -> bool {
        self.changes[leg]
            .iter()
            .rev()
            .find(|&&(t, _)| t <= t_s)
            .is_none_or(|&(_, c)| c)
    }

    /// The actual lift-off of a flight scheduled `[l, t)` after a touchdown scheduled at
    /// `landed_s`: where the tip is already off the ground at `l` (an unloaded leg leaves it
    /// early), the loss of contact that began that time in the air, after `landed_s`;
    /// otherwise the first loss of contact in `[l, t)`.
    fn liftoff(&self, leg: usize, landed_s: f64, l: f64, t: f64) -> Option<f64> {
        if self.at(leg, l) {
            self.first(leg, false, l, t)
        } else {
            self.last(leg, false, landed_s, l)
        }
    }
}

/// The columns of `events.csv`.
pub const EVENT_COLUMNS: [&str; 9] = [
    "cycle",
    "leg",
    "gait",
    "planned_liftoff_s",
    "liftoff_s",
    "actual_liftoff_s",
    "planned_touchdown_s",
    "touchdown_s",
    "actual_touchdown_s",
];

/// `events.csv`: for every cycle that starts before `until_s` and every leg, the lift-off
/// and touchdown as the open-loop schedule `planned` had them, as the schedule that ran
/// (`scheduled`: with feedback, delayed by the legs' actual touchdowns) commanded them, and
/// as contact saw them (`contacts`): the actual lift-off is the loss of contact that the tip
/// is in the air from at the scheduled lift-off (after the scheduled touchdown before it), or
/// else the first loss of contact until the scheduled touchdown, the actual touchdown the first
/// contact from the scheduled lift-off until the next one; empty where there was none. `gait` is 0 for `[gait]`, `i` for the `i`-th of
/// `[[gait.switches]]`.
pub fn event_table(
    mut planned: Scheduler,
    scheduled: &Scheduler,
    contacts: &ContactLog,
    until_s: f64,
) -> String {
    let mut csv = EVENT_COLUMNS.join(",") + "\n";
    planned
        .extend_until(until_s)
        .expect("a finite time and a valid gait model");
    let time = |t: Option<f64>| t.map_or(String::new(), |t| format!("{t:.6}"));
    let mut k = scheduled.first_cycle() + 1;
    while k < scheduled.last_cycle() {
        let (Ok(plan), Ok(ran), Ok(next)) =
            (planned.cycle(k), scheduled.cycle(k), scheduled.cycle(k + 1))
        else {
            break;
        };
        if ran.first_liftoff() >= until_s {
            break;
        }
        let before = scheduled.cycle(k - 1).ok();
        let gait = scheduled.model_index(k).expect("a scheduled cycle");
        for leg in 0..N_LEGS {
            let (l, t) = (ran.liftoff[leg], ran.touchdown[leg]);
            let landed_s = before.map_or(f64::NEG_INFINITY, |b| b.touchdown[leg]);
            let lifted = contacts.liftoff(leg, landed_s, l, t);
            let landed = contacts.first(leg, true, l, next.liftoff[leg]);
            writeln!(
                csv,
                "{k},{},{},{:.6},{l:.6},{},{:.6},{t:.6},{}",
                leg + 1,
                gait,
                plan.liftoff[leg],
                time(lifted),
                plan.touchdown[leg],
                time(landed)
            )
            .expect("write to String");
        }
        k += 1;
    }
    csv
}

/// One simulated episode's figures (what `gaitlab simulate --json` prints).
#[derive(Debug, Serialize, Deserialize)]
pub struct EpisodeSummary {
    #[serde(flatten)]
    /// The episode's measures.
    pub measures: Measures,
    /// The largest power of a leg's motor within 50 ms of its touchdown after the first
    /// cycle (W), [`TouchdownPeak`].
    #[serde(default)]
    pub touchdown_peak_power_w: f64,
    /// Cycle time of the gait (s); the first cycle is skipped by the steady-state measures.
    pub cycle_time: f64,
    /// Wall-clock time of the simulation (s).
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Seed of the start-state draw (`episode.seed`); none: the nominal start of Table 5-3.
    pub seed: Option<u64>,
}

/// Leg `leg`'s reference angle every `interval_s` over the episode of `config`, with its
/// policy changes, as generator `kind` makes it on the open-loop schedule (no simulation:
/// what each generator asks of the legs for the same actions).
pub fn reference_path(
    config: &SimulateConfig,
    kind: ReferenceKind,
    leg: usize,
    interval_s: f64,
) -> anyhow::Result<Vec<(f64, f64)>> {
    let mut plan = config.scenario.gait.plan()?;
    plan.feedback = false;
    let mut controller = Controller::new(plan, kind.generator(config.policy.angles()?, N_LEGS));
    let mut changes = config.changes()?.into_iter().peekable();
    let steps = (config.scenario.episode.duration_s / interval_s).floor() as usize;
    let mut path = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let t = k as f64 * interval_s;
        while let Some((_, angles)) = changes.next_if(|(at_s, _)| *at_s <= t) {
            controller.set_angles(angles, t);
        }
        path.push((t, controller.references(t)[leg].angle_rad));
    }
    Ok(path)
}

/// What `gaitlab simulate` writes beside its summary: the trajectory and the events.
#[derive(Debug, Clone)]
pub struct RecordedEpisode {
    /// `trajectory.csv`.
    pub trajectory: String,
    /// `events.csv` ([`event_table`]).
    pub events: String,
}

/// Runs the episode of a resolved configuration, changing the angles as it says; returns
/// the summary and, when `record`, the trajectory and the events.
pub fn simulate(
    config: &SimulateConfig,
    record: bool,
) -> anyhow::Result<(EpisodeSummary, Option<RecordedEpisode>)> {
    let model = Arc::new(config.scenario.model()?);
    let terrain = Arc::new(config.scenario.terrain.build()?);
    let cycle_time = config.scenario.gait.model()?.cycle_time_s();
    let mut controller = config.controller(&terrain)?;
    let changes = config.changes()?;
    let mut sim = Simulator::new(
        Arc::clone(&model),
        Arc::clone(&terrain),
        config.scenario.integrator,
    )
    .context("integrator")?;
    let e = &config.scenario.episode;
    let mut state = initial_state(e, e.seed, &model, &mut controller);
    let mut csv = record.then(|| Trajectory::new(e.record_interval_s));
    let mut peak = TouchdownPeak::new(cycle_time);
    let mut contacts = record.then(ContactLog::default);
    let started = Instant::now();
    let t_end = state.t + e.duration_s;
    let measures = run(
        &mut sim,
        &mut controller,
        &mut state,
        e.duration_s,
        cycle_time,
        &changes,
        |before, report, after| {
            peak.record(report);
            if let (Some(csv), Some(contacts)) = (csv.as_mut(), contacts.as_mut()) {
                csv.record(before, report, after);
                contacts.record(report);
            }
        },
    )?;
    let wall = started.elapsed().as_secs_f64();
    let summary = EpisodeSummary {
        real_time_factor: measures.duration_s / wall,
        measures,
        touchdown_peak_power_w: peak.peak_w(),
        cycle_time,
        wall_time_s: wall,
        seed: e.seed,
    };
    let record = csv.zip(contacts).map(|(csv, contacts)| RecordedEpisode {
        trajectory: csv.into_csv(),
        events: event_table(
            config.scenario.gait.plan().expect("validated").open_loop(),
            controller.scheduler(),
            &contacts,
            t_end,
        ),
    });
    Ok((summary, record))
}
