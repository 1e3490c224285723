//! One episode: the controller drives the simulator for a given time from a start state
//! (Table 5-3), and the measures are accumulated.

use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use gait::ReferenceGenerator;
use hexsim::{
    Accumulator, LegRef, Measures, Model, N_LEGS, SimError, SimState, Simulator, StepReport, Vec9,
};
use hexsim::{BETA, NQ, X, Z, phi};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use serde::{Deserialize, Serialize};

use crate::config::{EpisodeConfig, SimulateConfig, StartState};
use crate::controller::Controller;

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
        let report = sim.step(state, t_end, |t| controller.references(t))?;
        observe(&before, &report, state)?;
        controller.observe_contacts(state.t, state.anchors.map(|a| a.is_some()));
    }
    Ok(())
}

/// Simulates `duration_s` from `state`, calling `observe(before, report, after)` after each
/// integrator step, and returns the measures (steady-state ones from `settle_s` on).
pub fn run<R: ReferenceGenerator>(
    sim: &mut Simulator,
    controller: &mut Controller<R>,
    state: &mut SimState,
    duration_s: f64,
    settle_s: f64,
    mut observe: impl FnMut(&SimState, &StepReport, &SimState),
) -> Result<Measures, SimError> {
    let model = Arc::clone(sim.model());
    let mut acc = Accumulator::new(&model, state, settle_s);
    let t_end = state.t + duration_s;
    drive(sim, controller, state, t_end, |before, report, after| {
        acc.record(&model, before, report, after)?;
        observe(before, report, after);
        Ok(())
    })?;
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

/// One simulated episode's figures (what `gaitlab simulate --json` prints).
#[derive(Debug, Serialize, Deserialize)]
pub struct EpisodeSummary {
    #[serde(flatten)]
    /// The episode's measures.
    pub measures: Measures,
    /// Cycle time of the gait (s); the first cycle is skipped by the steady-state measures.
    pub cycle_time: f64,
    /// Wall-clock time of the simulation (s).
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Seed of the heights.
    pub seed: Option<u64>,
}

/// Runs the episode of a resolved configuration; returns the summary and, when `record`,
/// the trajectory CSV.
pub fn simulate(
    config: &SimulateConfig,
    record: bool,
) -> anyhow::Result<(EpisodeSummary, Option<String>)> {
    let model = config.scenario.model()?;
    let terrain = config.scenario.terrain.build()?;
    let gait = config.scenario.gait.plan()?;
    let cycle_time = gait.initial.cycle_time_s();
    let mut controller = Controller::new(gait, config.policy.reference()?);
    let mut sim = Simulator::new(
        Arc::new(model),
        Arc::new(terrain),
        config.scenario.integrator,
    )
    .context("integrator")?;
    let e = &config.scenario.episode;
    let mut state = initial_state(e, e.seed, sim.model(), &mut controller);
    let mut csv = record.then(|| Trajectory::new(e.record_interval_s));
    let started = Instant::now();
    let measures = run(
        &mut sim,
        &mut controller,
        &mut state,
        e.duration_s,
        cycle_time,
        |before, report, after| {
            if let Some(csv) = csv.as_mut() {
                csv.record(before, report, after);
            }
        },
    )?;
    let wall = started.elapsed().as_secs_f64();
    let summary = EpisodeSummary {
        real_time_factor: measures.duration_s / wall,
        measures,
        cycle_time,
        wall_time_s: wall,
        seed: e.seed,
    };
    Ok((summary, csv.map(Trajectory::into_csv)))
}
