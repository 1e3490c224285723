//! The hexapod learning task (thesis Section 4-1): an [`enac::Environment`] whose agent sets
//! the lift-off and touchdown angles at a fixed sampling rate while the gait scheduler, the
//! reference generator and the PD trackers run inside.
//!
//! - Observation (Eq. 4-9): `[z, β, φ̄, ẋ, ż, β̇, φ̄̇, φ]`, the virtual leg `φ̄` being the mean of
//!   the six leg angles and `φ` the gait phase as an angle, `2π · fraction` (Eq. 2-71). `φ̄` and
//!   `φ` are the periodic states.
//! - Action (Eq. 4-10): `[φ_l, φ_t]`, held until the next sample (zero-order hold); as in the
//!   thesis both angles of every leg change whenever the policy acts. With the timing
//!   learned (`[policy.timing]`, beyond the thesis) `[φ_l, φ_t, τ_f, τ_Δ]`, the first
//!   action's timing scheduling the whole episode's gait.
//! - Reward (Section 4-1-3): a pure function ([`crate::reward`]) of the sample interval's
//!   record ([`hexsim::Interval`]), its terms in the step's info.

use std::f64::consts::TAU;
use std::sync::Arc;

use enac::{Environment, Transition};
use gait::{EventAngles, ReferenceKind};
use hexsim::{
    Accumulator, Integrator, Interval, Model, N_LEGS, SimError, SimState, Simulator, Terrain,
};
use hexsim::{BETA, X, Z, phi};
use nalgebra::DVector;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::config::{ConstantPolicy, EpisodeConfig};
use crate::controller::{Controller, GaitPlan, ImpactWindow};
use crate::episode::{Trajectory, drive, initial_state};
use crate::reward::{Reward, RewardTerms};

/// Names of the observed states, in order (Eq. 4-9).
pub const STATE_NAMES: [&str; 8] = [
    "z",
    "beta",
    "phi_bar",
    "x_dot",
    "z_dot",
    "beta_dot",
    "phi_bar_dot",
    "phase",
];
/// The units of the observed states, in order.
pub const STATE_UNITS: [&str; 8] = ["m", "rad", "rad", "m/s", "m/s", "rad/s", "rad/s", "rad"];
/// Which observed states are periodic (angles): the virtual leg and the gait phase.
pub const PERIODIC: [bool; 8] = [false, false, true, false, false, false, false, true];

/// What one sample interval did, reward terms separately.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// Time at the end of the interval (s).
    pub t_s: f64,
    /// The reward r_k.
    pub reward: f64,
    /// Velocity term of the weighted average, (ẋ − ẋ_min)/(ẋ_max − ẋ_min) (0 for the others).
    pub velocity_term: f64,
    /// Power term of the weighted average, (P_max − P)/(P_max − P_min).
    pub power_term: f64,
    /// Mean forward velocity over the interval (m/s).
    pub mean_velocity: f64,
    /// Mean electrical power over the interval (W).
    pub mean_power: f64,
    /// The body touched the ground in the interval (the reward is the penalty).
    pub body_touched: bool,
    /// The action had φ_t ≥ φ_l.
    pub constraint_violated: bool,
}

/// Why an episode of the task failed.
#[derive(Debug, Error)]
pub enum TaskError {
    /// The simulation blew up or could not go on.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The policy produced an action that is not a number.
    #[error("t = {t_s:.3} s: the policy's action (phi_l {phi_l}, phi_t {phi_t}) is not finite")]
    NonFiniteAction {
        /// Simulated time (s).
        t_s: f64,
        /// Lift-off angle φ_l (rad).
        phi_l: f64,
        /// Touchdown angle φ_t (rad).
        phi_t: f64,
    },
    /// The reward of a sample interval is not a number (a ratio reward whose velocity was
    /// zero): never averaged in.
    #[error(
        "t = {t_s:.3} s: the reward of the sample interval is {reward} (the specific resistance divides by the instantaneous velocity, which is 0 at a start from rest: use [reward] kind = \"cost_of_transport\" or [episode] warm_up_s)"
    )]
    NonFiniteReward {
        /// Simulated time at the interval's end (s).
        t_s: f64,
        /// The reward.
        reward: f64,
    },
}

/// The task's settings.
#[derive(Debug, Clone)]
pub struct TaskSettings {
    /// The gait.
    pub gait: GaitPlan,
    /// The reference generator.
    pub reference: ReferenceKind,
    /// Impact-aware tracking, when on.
    pub impact: Option<ImpactWindow>,
    /// The reward (a configuration's: a [`crate::reward::RewardConfig`]).
    pub reward: Arc<dyn Reward>,
    /// The integrator.
    pub integrator: Integrator,
    /// Episode length, sampling (Table 5-4: 1.25 Hz; Table 5-6: 3.75 Hz; with
    /// `sample_jitter` each sample time after the first moves within ± that share of the
    /// period: at a rate locked to the gait the samples otherwise repeat the same phases,
    /// docs/learning.md), the start state and its randomisation (σ, Table 5-2).
    pub episode: EpisodeConfig,
    /// A sample interval in which the body came closer to the ground than this (m) earns
    /// the reward's body-contact penalty as if the body had touched (`experiment.body_margin_m`;
    /// 0, the thesis's rule: only a touch is penalised). Range [0, 0.05].
    pub body_margin_m: f64,
    /// The actions' third and fourth entries are the gait's τ_f and τ_Δ (`[policy.timing]`).
    pub learn_timing: bool,
}

/// The `samples + 1` boundaries of an episode's sample intervals: `k / rate`, each inner one
/// moved by `U(−jitter, jitter) / rate` drawn from `seed`, the last at `duration_s`.
fn sample_times(samples: usize, rate_hz: f64, duration_s: f64, jitter: f64, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5A3F_1E7C_0D2B_9A41);
    let mut times: Vec<f64> = (0..=samples)
        .map(|k| {
            let u: f64 = if jitter > 0.0 && k > 0 && k < samples {
                rng.random_range(-jitter..jitter)
            } else {
                0.0
            };
            (k as f64 + u) / rate_hz
        })
        .collect();
    times[samples] = duration_s.max(times[samples - 1]);
    times
}

/// The reference before the episode's first action replaces it: the thesis's initial
/// angles.
/// The controller at the start of an episode, before the first action sets its angles.
fn initial_controller(s: &TaskSettings) -> Controller {
    controller(s, s.gait.clone())
}

/// The controller of `plan` with the settings' reference generator (at the thesis's initial
/// angles) and impact-aware tracking.
fn controller(s: &TaskSettings, plan: GaitPlan) -> Controller {
    Controller::new(plan, s.reference.generator(initial_angles(), N_LEGS)).with_impact(s.impact)
}

/// The thesis's initial angles.
fn initial_angles() -> EventAngles {
    ConstantPolicy::default()
        .angles()
        .expect("the default angles are valid")
}

/// Where the episodes of a [`HexapodEnv`] start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Starts {
    /// Every episode from Table 5-3's state.
    Nominal,
    /// The start velocities drawn from each reset's seed (Section 5-1).
    Random,
}

/// The hexapod environment. It shares the (immutable) model and terrain.
pub struct HexapodEnv {
    sim: Simulator,
    settings: TaskSettings,
    controller: Controller,
    state: SimState,
    measures: Accumulator,
    samples: usize,
    /// The sample times of this episode: action k is held over `[times[k], times[k+1])`.
    times: Vec<f64>,
    k: usize,
    /// The sum of the episode's rewards so far without the body-contact penalty.
    unpenalized_sum: f64,
    starts: Starts,
    /// Interval of trajectory rows when recording (s).
    record_interval_s: Option<f64>,
    trajectory: Option<Trajectory>,
    /// Interval of the states kept for frames when filming (s), the states since the last
    /// `take_frames`, and the time of the next.
    frame_interval_s: Option<f64>,
    frames: Vec<SimState>,
    next_frame_s: f64,
}

impl HexapodEnv {
    /// The task on `model` and `terrain`, its episodes starting as `starts` says.
    pub fn new(
        model: Arc<Model>,
        terrain: Arc<Terrain>,
        settings: TaskSettings,
        starts: Starts,
    ) -> Result<Self, SimError> {
        let measures = Accumulator::new(
            &model,
            &SimState::at_rest(settings.episode.start_height_m),
            settings.gait.initial.cycle_time_s(),
        );
        let sim = Simulator::new(model, terrain, settings.integrator)?;
        let e = &settings.episode;
        let samples = ((e.duration_s * e.sample_rate_hz).round() as usize).max(1);
        let state = SimState::at_rest(e.start_height_m);
        let controller = initial_controller(&settings);
        Ok(Self {
            measures,
            sim,
            controller,
            state,
            samples,
            times: Vec::new(),
            k: 0,
            unpenalized_sum: 0.0,
            starts,
            record_interval_s: None,
            trajectory: None,
            frame_interval_s: None,
            frames: Vec::new(),
            next_frame_s: 0.0,
            settings,
        })
    }

    /// Records the trajectory of each episode, a row every `interval_s`.
    pub fn recording(mut self, interval_s: f64) -> Self {
        self.record_interval_s = Some(interval_s);
        self
    }

    /// Keeps the state every `interval_s` of simulated time (and at each reset), for frames
    /// of a video at `1 / interval_s` frames per second.
    pub fn filming(mut self, interval_s: f64) -> Self {
        self.frame_interval_s = Some(interval_s);
        self
    }

    /// The states kept for frames since the last call, in time order.
    pub fn take_frames(&mut self) -> Vec<SimState> {
        std::mem::take(&mut self.frames)
    }

    /// The trajectory of the last episode as `trajectory.csv` text, when recording.
    pub fn take_trajectory(&mut self) -> Option<String> {
        self.trajectory.take().map(Trajectory::into_csv)
    }

    /// The robot's state now.
    pub fn state(&self) -> &SimState {
        &self.state
    }

    /// The simulator (its model and terrain).
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// The task's settings.
    pub fn settings(&self) -> &TaskSettings {
        &self.settings
    }

    /// Number of samples (actions) per episode.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The measures of the episode so far (velocity, power, specific resistance, …).
    pub fn measures(&self) -> hexsim::Measures {
        self.measures.finish()
    }

    /// At the episode's first action with the timing learned: the gait rescheduled with the
    /// action's τ_f and τ_Δ (the state has not moved yet, so the episode starts in it);
    /// false, and `[gait]`'s timing kept, where the gait cannot have that timing.
    fn set_timing(&mut self, action: &DVector<f64>) -> bool {
        let s = &self.settings;
        let timing = gait::Timing {
            flight_time_s: action[2],
            double_stance_s: action[3],
        };
        let Ok(model) = gait::GaitModel::new(s.gait.initial.gait().clone(), timing) else {
            return false;
        };
        let cycle_time_s = model.cycle_time_s();
        let plan = GaitPlan {
            initial: model,
            ..s.gait.clone()
        };
        self.controller = controller(s, plan);
        if s.episode.start == crate::config::StartState::OnReference {
            let refs = self.controller.references(self.state.t);
            crate::episode::place_on_reference(&mut self.state, self.sim.model(), refs);
        }
        self.measures = Accumulator::new(self.sim.model(), &self.state, cycle_time_s);
        true
    }

    fn observe(&mut self) -> DVector<f64> {
        let s = &self.state;
        let (mut leg, mut leg_rate) = (0.0, 0.0);
        for i in 0..N_LEGS {
            leg += s.q[phi(i)];
            leg_rate += s.v[phi(i)];
        }
        let n = N_LEGS as f64;
        let phase = TAU * self.controller.phase(s.t);
        DVector::from_vec(vec![
            s.q[Z],
            s.q[BETA],
            leg / n,
            s.v[X],
            s.v[Z],
            s.v[BETA],
            leg_rate / n,
            phase,
        ])
    }

    /// A sample interval's reward terms, which judge the body against the margin, and its
    /// reward as if the body had kept clear (for a learner that models the return beyond
    /// the cliff: `Environment::unpenalized_average_reward`).
    fn rewards(&self, interval: &Interval, clearance: f64, t_end: f64) -> (RewardTerms, f64) {
        let judged = Interval {
            body_touched: interval.body_touched || clearance < self.settings.body_margin_m,
            ..*interval
        };
        let clear = Interval {
            body_touched: false,
            ..*interval
        };
        let reward = &self.settings.reward;
        let ground_time_s = self.settings.gait.initial.ground_time_s();
        let (terms, unpenalized) = (
            reward.evaluate(&judged, ground_time_s),
            reward.evaluate(&clear, ground_time_s),
        );
        match t_end <= self.settings.episode.warm_up_s {
            true => (
                terms.in_warm_up(judged.body_touched),
                unpenalized.in_warm_up(false).reward,
            ),
            false => (terms, unpenalized.reward),
        }
    }
}

impl Environment for HexapodEnv {
    type Info = StepInfo;
    type Error = TaskError;

    fn observation_dim(&self) -> usize {
        STATE_NAMES.len()
    }

    fn action_dim(&self) -> usize {
        if self.settings.learn_timing { 4 } else { 2 }
    }

    fn reset(&mut self, seed: u64) -> Result<DVector<f64>, TaskError> {
        let s = &self.settings;
        self.controller = initial_controller(s);
        let e = &s.episode;
        self.state = initial_state(
            e,
            (self.starts == Starts::Random).then_some(seed),
            self.sim.model(),
            &mut self.controller,
        );
        self.measures =
            Accumulator::new(self.sim.model(), &self.state, s.gait.initial.cycle_time_s());
        self.trajectory = self.record_interval_s.map(Trajectory::new);
        if let Some(interval) = self.frame_interval_s {
            self.frames = vec![self.state.clone()];
            self.next_frame_s = self.state.t + interval;
        }
        self.times = sample_times(
            self.samples,
            e.sample_rate_hz,
            e.duration_s,
            e.sample_jitter,
            seed,
        );
        self.k = 0;
        self.unpenalized_sum = 0.0;
        Ok(self.observe())
    }

    fn step(&mut self, action: &DVector<f64>) -> Result<Transition<StepInfo>, TaskError> {
        let (phi_l, phi_t) = (action[0], action[1]);
        let timing_kept = self.k > 0 || !self.settings.learn_timing || self.set_timing(action);
        let angles =
            EventAngles::unchecked(phi_l, phi_t).map_err(|_| TaskError::NonFiniteAction {
                t_s: self.state.t,
                phi_l,
                phi_t,
            })?;
        self.controller.set_angles(angles, self.state.t);
        let model = Arc::clone(self.sim.model());
        let weight = model.weight_n();
        let mut interval = Interval::default();
        let mut clearance = f64::INFINITY;
        let t_end = self.times[self.k + 1];
        let (measures, trajectory) = (&mut self.measures, &mut self.trajectory);
        // a frame: the state at the end of the step that passes its time (steps are 8 ms at
        // the most, a frame at 30 fps 33 ms)
        let mut film = self
            .frame_interval_s
            .map(|interval| (interval, &mut self.frames, &mut self.next_frame_s));
        drive(
            &mut self.sim,
            &mut self.controller,
            &mut self.state,
            t_end,
            |before, report, after| {
                measures.record(&model, before, report, after)?;
                if let Some(t) = trajectory.as_mut() {
                    t.record(before, report, after);
                }
                if let Some((interval, frames, next)) = film.as_mut()
                    && after.t >= **next
                {
                    frames.push(after.clone());
                    **next += *interval * (((after.t - **next) / *interval).floor() + 1.0);
                }
                interval.record(weight, before, report, after);
                clearance = clearance.min(report.body_clearance_m);
                Ok(())
            },
        )?;
        // the reward judges the body against the margin; the info reports the touch itself
        let (terms, unpenalized) = self.rewards(&interval, clearance, t_end);
        if !terms.reward.is_finite() {
            return Err(TaskError::NonFiniteReward {
                t_s: self.state.t,
                reward: terms.reward,
            });
        }
        self.k += 1;
        self.unpenalized_sum += unpenalized;
        let info = StepInfo {
            t_s: self.state.t,
            reward: terms.reward,
            velocity_term: terms.velocity_term,
            power_term: terms.power_term,
            mean_velocity: interval.mean_velocity(),
            mean_power: interval.mean_power(),
            body_touched: interval.body_touched,
            constraint_violated: phi_t >= phi_l || !timing_kept,
        };
        Ok(Transition {
            observation: self.observe(),
            reward: terms.reward,
            terminated: false,
            truncated: self.k >= self.samples,
            info,
        })
    }

    /// The body's least clearance above the margin so far (m): negative where the body came
    /// closer to the ground than `body_margin_m` (the reward's penalty applied).
    fn constraint(&self) -> Option<f64> {
        Some(self.measures.min_body_clearance() - self.settings.body_margin_m)
    }

    /// The average of the episode's rewards so far without the body-contact penalty (the
    /// velocity and power terms of every interval, the body's contacts and the margin
    /// ignored).
    fn unpenalized_average_reward(&self) -> Option<f64> {
        Some(self.unpenalized_sum / self.k.max(1) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_times_are_seeded_ordered_and_end_on_time() {
        let fixed = sample_times(20, 1.25, 16.0, 0.0, 5);
        assert_eq!(fixed, (0..=20).map(|k| k as f64 / 1.25).collect::<Vec<_>>());
        let a = sample_times(20, 1.25, 16.0, 0.3, 5);
        assert_eq!(
            a,
            sample_times(20, 1.25, 16.0, 0.3, 5),
            "the seed fixes them"
        );
        assert_ne!(
            a,
            sample_times(20, 1.25, 16.0, 0.3, 6),
            "another seed moves them"
        );
        assert_eq!((a[0], a[20]), (0.0, 16.0));
        for (k, w) in a.windows(2).enumerate() {
            assert!(w[1] > w[0], "ordered at {k}");
        }
        // each inner time within ±0.3 periods of its grid time, and not all on it
        for (k, t) in a.iter().enumerate() {
            assert!((t - k as f64 / 1.25).abs() <= 0.3 / 1.25 + 1e-12);
        }
        assert!(a.iter().zip(&fixed).any(|(x, y)| (x - y).abs() > 0.01));
    }
}
