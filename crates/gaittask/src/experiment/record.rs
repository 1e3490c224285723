//! What a run records: each update's summary, the deterministic evaluations, the run's
//! status and its record (the checkpoint).

use enac::LearnerRecord;
use enac::PolicyParams;
use hexsim::Integrator;
use serde::{Deserialize, Serialize};

/// What one parameter update left, as reported (Section 5-2-2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UpdateSummary {
    /// Update index from 0.
    pub update: usize,
    /// Average reward of every episode of the update (Figure 5-4's curves).
    pub episode_returns: Vec<f64>,
    /// Their mean.
    pub mean_return: f64,
    /// Return of the deterministic policy after the update, from the nominal start.
    pub deterministic_return: f64,
    /// Mean velocity of that deterministic episode (m/s).
    pub deterministic_velocity: f64,
    /// Episodes used.
    pub episodes: usize,
    /// Angle between the last gradient estimates (degrees).
    pub angle_deg: Option<f64>,
    /// Whether the angle criterion was met.
    pub converged: bool,
    /// Policy weights after the update (φ_l's features, then φ_t's).
    pub weights: Vec<f64>,
    /// Standard deviations after the update.
    pub sigma: Vec<f64>,
    /// Steps the safeguard rejected in this update (each is in the learner's record).
    #[serde(default)]
    pub rejected_steps: usize,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum RunStatus {
    /// All updates done and the deterministic policy keeps φ_t < φ_l.
    Valid,
    /// The deterministic policy violated φ_t < φ_l in the evaluation episode (Section 5-1).
    Discarded {
        /// Why.
        reason: String,
    },
    /// A simulation blew up; the run is not counted.
    Failed {
        /// The error.
        error: String,
    },
    /// Not finished yet (a checkpoint).
    InProgress,
}

/// Evaluation of a deterministic policy from the nominal start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Average reward per sample.
    pub average_return: f64,
    /// Mean forward velocity (m/s).
    pub mean_velocity: f64,
    /// Mean electrical power over the episode and after the first cycle (W).
    #[serde(default)]
    pub mean_power: f64,
    #[serde(default)]
    /// Mean power after the first cycle (W).
    pub steady_power: Option<f64>,
    /// The thesis's specific resistance (time average after the first cycle).
    pub specific_resistance: Option<f64>,
    /// Cost of transport after the first cycle.
    pub cost_of_transport: Option<f64>,
    /// Whether the body touched the ground.
    pub body_touched: bool,
    /// Least clearance between body and ground (m).
    #[serde(default)]
    pub min_body_clearance_m: f64,
    /// Samples at which the action had φ_t ≥ φ_l.
    pub constraint_violations: usize,
    /// The actions (φ_l, φ_t) of the episode.
    pub actions: Vec<[f64; 2]>,
    /// The gait's timing (τ_f, τ_Δ) the episode's first action set, where the policy
    /// learns it (`[policy.timing]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<[f64; 2]>,
}

/// A run's record; also its checkpoint. `R` is the learner's update record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound(deserialize = "R: serde::de::DeserializeOwned"))]
pub struct RunRecord<R = LearnerRecord> {
    /// Run index, from 0.
    pub run: usize,
    /// The run's seed (from `experiment.seed` and the run index): every draw of the run
    /// derives from it.
    pub seed: u64,
    #[serde(flatten)]
    /// How it ended (or that it is in progress).
    pub status: RunStatus,
    /// The deterministic initial policy's evaluation.
    pub initial: Evaluation,
    /// After the last update (for finished runs).
    pub final_evaluation: Option<Evaluation>,
    /// What each update left.
    pub updates: Vec<UpdateSummary>,
    /// The learner's records (for eNAC: baseline, gradients, trust region), needed to
    /// resume.
    pub learner: Vec<R>,
    /// The policy now.
    pub policy: PolicyParams,
    /// The final policy re-simulated with the reference integrator, when asked for.
    #[serde(default)]
    pub reference_check: Option<ReferenceCheck>,
    /// The run stopped before its last update by `experiment.return_criterion`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub stopped_by_return_criterion: bool,
}

impl<R> RunRecord<R> {
    /// Episodes used so far.
    pub fn episodes(&self) -> usize {
        self.updates.iter().map(|u| u.episodes).sum()
    }
}

/// The final deterministic policy of a run re-simulated with the reference integrator
/// (RK4 at 10 µs by default) from the nominal start and from seeded random starts: does the
/// learned gait rely on integration error, or on the one start it was judged from?
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceCheck {
    /// The reference integrator.
    pub integrator: Integrator,
    /// The return with it, from the nominal start.
    pub average_return: f64,
    /// Whether the body touched the ground with it, from the nominal start.
    pub body_touched: bool,
    /// |return − reference| / |reference|, from the nominal start.
    pub return_rel_error: f64,
    /// The body-contact verdicts agree, from the nominal start.
    pub body_verdict_agrees: bool,
    /// The body's least clearance with the reference, from the nominal start (m).
    #[serde(default)]
    pub min_body_clearance_m: f64,
    /// The same from each random start.
    #[serde(default)]
    pub starts: Vec<StartCheck>,
}

/// The reference check of a final policy from one random start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartCheck {
    /// The start's seed (the thesis's start distribution, Section 5-1).
    pub seed: u64,
    /// Whether the reference integrator judged this start (the experiment's own kept the
    /// body less than `experiment.reference_band_m` above the ground); else its own did.
    pub by_reference: bool,
    /// The return with the integrator that judged it.
    pub average_return: f64,
    /// |return of the experiment's integrator − reference| / |reference| from this start;
    /// 0 where the experiment's integrator judged it alone.
    pub return_rel_error: f64,
    /// Whether the body touched the ground.
    pub body_touched: bool,
    /// The body's least clearance (m).
    pub min_body_clearance_m: f64,
}

impl StartCheck {
    /// The gait holds from this start: its return within [`REFERENCE_RETURN_TOLERANCE`] of
    /// the reference's, and no body contact there.
    pub fn holds(&self) -> bool {
        self.return_rel_error <= REFERENCE_RETURN_TOLERANCE && !self.body_touched
    }
}

impl ReferenceCheck {
    /// The gait holds from the nominal start (as [`StartCheck::holds`]).
    pub fn holds(&self) -> bool {
        self.return_rel_error <= REFERENCE_RETURN_TOLERANCE && !self.body_touched
    }

    /// It holds from the nominal start and from every random start.
    pub fn holds_robustly(&self) -> bool {
        self.holds() && self.starts.iter().all(StartCheck::holds)
    }

    /// The least body clearance over the nominal and the random starts (m).
    pub fn min_clearance_m(&self) -> f64 {
        self.starts
            .iter()
            .map(|s| s.min_body_clearance_m)
            .fold(self.min_body_clearance_m, f64::min)
    }

    /// The spread of the reference's returns over the starts, (max − min) / |nominal|.
    pub fn return_spread(&self) -> f64 {
        let returns = self.starts.iter().map(|s| s.average_return);
        let (lo, hi) = returns.fold((self.average_return, self.average_return), |(a, b), r| {
            (a.min(r), b.max(r))
        });
        (hi - lo) / self.average_return.abs()
    }
}

/// A return within this share of the reference's counts as agreeing.
pub const REFERENCE_RETURN_TOLERANCE: f64 = 0.01;
