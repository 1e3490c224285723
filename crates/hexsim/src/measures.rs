//! Episode measures: forward velocity, electrical power, cost of transport, the thesis's
//! specific resistance (Eq. 1-1 as evaluated in Section 5-2-1), tracking error, voltages and
//! body contacts, accumulated step by step from [`StepReport`]s.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::state::{SimState, X, phi};
use crate::{Model, N_LEGS, SimError, StepReport};

/// Energy the integrator may create before a run counts as blown up: the larger of this
/// (J, about the work of lifting Zebro by half its leg length) …
const CREATED_ENERGY_FLOOR_J: f64 = 10.0;
/// … and this share of the work done by the drives and the ground.
const CREATED_ENERGY_SHARE: f64 = 0.1;

/// The specific resistance `P / (m g ẋ)` (Eq. 1-1, 4-21) of the power `power_w` (W) at the
/// forward velocity `velocity` (m/s) of a robot of weight `weight_n` (N): the one formula of
/// the measures, the rewards and the reports.
pub fn specific_resistance(power_w: f64, weight_n: f64, velocity: f64) -> f64 {
    power_w / (weight_n * velocity)
}

/// What a stretch of an episode did, as sums over its steps: the record that the learning
/// task's rewards (thesis Section 4-1-3) are pure functions of, one per sample interval, and
/// the steady part of an episode's measures.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Interval {
    /// Time covered (s).
    pub duration_s: f64,
    /// Forward distance (m).
    pub distance_m: f64,
    /// Electrical energy (J).
    pub energy_j: f64,
    /// `∫ P / (m g ẋ) dt` (s): the time integral of the specific resistance.
    pub specific_resistance_s: f64,
    /// `∫ P / (m g ẋ³) dt` (s³/m²): the speed-weighted specific resistance of Eq. 4-22.
    pub speed_weighted_specific_resistance_s: f64,
    /// Whether the body touched the ground.
    pub body_touched: bool,
    /// The robot's weight m g (N), for the cost of transport.
    #[serde(default)]
    pub weight_n: f64,
}

impl Interval {
    /// Adds one step from `before` to `after` of a robot of weight `weight_n` (N); the
    /// velocity of the step is the one at its start.
    pub fn record(
        &mut self,
        weight_n: f64,
        before: &SimState,
        report: &StepReport,
        after: &SimState,
    ) {
        let dt = report.dt_s;
        let v = before.v[X];
        self.weight_n = weight_n;
        self.duration_s += dt;
        self.distance_m += after.q[X] - before.q[X];
        self.energy_j += report.power_w * dt;
        self.specific_resistance_s += specific_resistance(report.power_w, weight_n, v) * dt;
        self.speed_weighted_specific_resistance_s += report.power_w / (weight_n * v * v * v) * dt;
        self.body_touched |= report.body_clearance_m <= 0.0;
    }

    /// Distance over time (m/s).
    pub fn mean_velocity(&self) -> f64 {
        self.distance_m / self.duration_s
    }

    /// Energy over time (W).
    pub fn mean_power(&self) -> f64 {
        self.energy_j / self.duration_s
    }
}

/// Running sums over an episode.
#[derive(Debug, Clone)]
pub struct Accumulator {
    weight_n: f64,
    /// Steady-state measures start at this time (s): the thesis skips the first cycle.
    settle_s: f64,
    start_t: f64,
    start_x: f64,
    end_t: f64,
    end_x: f64,
    energy_j: f64,
    /// The steps after the first cycle.
    settled: Interval,
    max_tracking_error_rad: f64,
    settled_max_tracking_error_rad: f64,
    sum_sq_tracking: f64,
    /// Leg-seconds over which the tracking error was summed.
    tracking_samples: f64,
    max_commanded_v: f64,
    /// The largest electrical power of a step after the first cycle (W).
    peak_power_w: f64,
    saturated_s: f64,
    body_touched: bool,
    last_touching: bool,
    body_spans: Vec<[f64; 2]>,
    min_body_clearance_m: f64,
    steps: u64,
    substeps: u64,
    /// Energy audit: the previous step's energy, external power, external work (if the
    /// scheme gave it) and length.
    last_energy: Option<(f64, f64, Option<f64>, f64)>,
    created_j: f64,
    work_j: f64,
}

/// The measures of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measures {
    /// Simulated time (s).
    pub duration_s: f64,
    /// Distance over duration (m/s).
    pub mean_velocity: f64,
    /// Time-averaged electrical power, electronics plus motors (W).
    pub mean_power: f64,
    /// Time-averaged electrical power after the first cycle (W): the headline `mean_power`
    /// includes the start transient, which can dominate it; `null` for an episode shorter
    /// than a cycle.
    pub steady_power: Option<f64>,
    /// `P_mean / (m g v_mean)` after the first cycle (dimensionless); `null` when the robot
    /// did not advance.
    pub cost_of_transport: Option<f64>,
    /// The thesis's specific resistance: the time average of `P(t) / (m g ẋ(t))` after the
    /// first cycle (Section 5-2-1, footnote 8). Spikes where ẋ nears zero make it larger than
    /// the cost of transport; `null` if not finite (ẋ exactly zero at a sample).
    pub specific_resistance: Option<f64>,
    /// Largest |φ_i − φ_ref,i| over the legs and the episode (rad), the difference taken on
    /// the circle (in (−π, π]).
    pub max_tracking_error: f64,
    /// Root mean square of φ_i − φ_ref,i over time and legs (rad).
    pub rms_tracking_error: f64,
    /// Largest tracking error after the first cycle (rad): the start transient excluded.
    pub settled_max_tracking_error: f64,
    /// Largest |U| the PD asked for, before the limit (V).
    pub max_commanded_voltage: f64,
    /// The largest electrical power of an integrator step after the first cycle (W): the
    /// spikes at touchdown.
    #[serde(default)]
    pub peak_power: f64,
    /// Share of leg-time spent at the voltage limit.
    pub saturated_fraction: f64,
    /// Whether the body box touched the ground.
    pub body_touched: bool,
    /// How many times the body came down onto the ground.
    pub body_contacts: u32,
    /// When the body touched the ground: `[start, end]` of each contact (s). With the
    /// adaptive integrator a contact's start is located in time (to 5 µs), not sampled at
    /// step ends.
    pub body_contact_spans_s: Vec<[f64; 2]>,
    /// Least clearance between body and ground (m).
    pub min_body_clearance: f64,
    /// Integrator steps.
    pub steps: u64,
    /// Sub-steps, touchdown splits included.
    pub substeps: u64,
    /// Net mechanical energy the integrator created beyond the work of the drives and the
    /// ground (J): `E(t) − E(0) − W(0, t)`, `W` summed by the trapezoidal rule. Negative when
    /// the scheme dissipates (implicit Euler does, slightly); a run whose value passes
    /// max(10 J, 10% of the absolute work) is stopped as a blow-up.
    pub energy_created_j: f64,
}

impl Accumulator {
    /// Starts measuring at `state`; steady-state averages begin `settle_s` seconds later.
    pub fn new(model: &Model, state: &SimState, settle_s: f64) -> Self {
        Self {
            weight_n: model.weight_n(),
            settle_s: state.t + settle_s,
            start_t: state.t,
            start_x: state.q[X],
            end_t: state.t,
            end_x: state.q[X],
            energy_j: 0.0,
            settled: Interval::default(),
            max_tracking_error_rad: 0.0,
            settled_max_tracking_error_rad: 0.0,
            sum_sq_tracking: 0.0,
            tracking_samples: 0.0,
            max_commanded_v: 0.0,
            peak_power_w: 0.0,
            saturated_s: 0.0,
            body_touched: false,
            last_touching: false,
            body_spans: Vec::new(),
            min_body_clearance_m: f64::INFINITY,
            steps: 0,
            substeps: 0,
            last_energy: None,
            created_j: 0.0,
            work_j: 0.0,
        }
    }

    /// Adds one step: `before` is the state the step started from, `report` what it did,
    /// `after` the state it reached. Fails when the energy balance shows the integrator
    /// creating energy (runaway energy: an unstable step that the voltage limit keeps
    /// bounded, say), so that such a run is never taken as a result.
    pub fn record(
        &mut self,
        model: &Model,
        before: &SimState,
        report: &StepReport,
        after: &SimState,
    ) -> Result<(), SimError> {
        self.audit_energy(report, before)?;
        let dt = report.dt_s;
        self.steps += 1;
        self.substeps += u64::from(report.substeps);
        self.energy_j += report.power_w * dt;
        if report.t_s >= self.settle_s {
            self.settled.record(self.weight_n, before, report, after);
            self.peak_power_w = self.peak_power_w.max(report.power_w);
        }
        let limit = model.params().motor.voltage_limit_v;
        let settled = report.t_s >= self.settle_s;
        for i in 0..N_LEGS {
            // on the circle, as the PD sees it (Eq. 4-44's sin): a leg that slipped a whole
            // turn tracks again
            let d = before.q[phi(i)] - report.references[i];
            let e = d - TAU * (d / TAU).round();
            self.max_tracking_error_rad = self.max_tracking_error_rad.max(e.abs());
            if settled {
                self.settled_max_tracking_error_rad =
                    self.settled_max_tracking_error_rad.max(e.abs());
            }
            self.sum_sq_tracking += e * e * dt;
            self.tracking_samples += dt;
            let u = report.commanded_v[i].abs();
            self.max_commanded_v = self.max_commanded_v.max(u);
            if u > limit {
                self.saturated_s += dt / N_LEGS as f64;
            }
        }
        let touching = report.body_clearance_m <= 0.0;
        match self.body_spans.last_mut() {
            Some(span) if touching && self.last_touching => span[1] = after.t,
            _ if touching => self.body_spans.push([report.t_s, after.t]),
            _ => {}
        }
        self.body_touched |= touching;
        self.min_body_clearance_m = self.min_body_clearance_m.min(report.body_clearance_m);
        self.last_touching = touching;
        self.end_t = after.t;
        self.end_x = after.q[X];
        Ok(())
    }

    /// Checks `dE = W_ext` between the previous step's start and this one's, the work as
    /// the scheme gave it or else by the trapezoidal rule.
    fn audit_energy(&mut self, report: &StepReport, state: &SimState) -> Result<(), SimError> {
        if let Some((e0, p0, w0, h)) = self.last_energy {
            let work = w0.unwrap_or(0.5 * h * (p0 + report.external_power_w));
            self.created_j += report.energy_j - e0 - work;
            self.work_j += work.abs();
            let limit = CREATED_ENERGY_FLOOR_J.max(CREATED_ENERGY_SHARE * self.work_j);
            if self.created_j > limit {
                return Err(SimError::BlowUp {
                    t_s: report.t_s,
                    reason: format!(
                        "runaway energy: the integrator created {:.1} J beyond the {:.1} J of work done by the drives and the ground (limit {:.1} J); the step is too long for this scheme",
                        self.created_j, self.work_j, limit
                    ),
                    state: Box::new(state.clone()),
                });
            }
        }
        self.last_energy = Some((
            report.energy_j,
            report.external_power_w,
            report.external_work_j,
            report.dt_s,
        ));
        Ok(())
    }

    /// The least clearance between body and ground so far (m).
    pub fn min_body_clearance(&self) -> f64 {
        self.min_body_clearance_m
    }

    /// The measures so far.
    pub fn finish(&self) -> Measures {
        let duration = self.end_t - self.start_t;
        let mean_velocity = (self.end_x - self.start_x) / duration;
        let settled = &self.settled;
        let steady_power = (settled.duration_s > 0.0).then(|| settled.mean_power());
        let (cot, sr) = if settled.duration_s > 0.0 {
            let v = settled.mean_velocity();
            let sr = settled.specific_resistance_s / settled.duration_s;
            (
                (v > 0.0).then(|| specific_resistance(settled.mean_power(), self.weight_n, v)),
                sr.is_finite().then_some(sr),
            )
        } else {
            (None, None)
        };
        Measures {
            duration_s: duration,
            mean_velocity,
            mean_power: self.energy_j / duration,
            steady_power,
            cost_of_transport: cot,
            specific_resistance: sr,
            max_tracking_error: self.max_tracking_error_rad,
            rms_tracking_error: (self.sum_sq_tracking
                / self.tracking_samples.max(f64::MIN_POSITIVE))
            .sqrt(),
            settled_max_tracking_error: self.settled_max_tracking_error_rad,
            max_commanded_voltage: self.max_commanded_v,
            peak_power: self.peak_power_w,
            saturated_fraction: self.saturated_s / duration,
            body_touched: self.body_touched,
            body_contacts: self.body_spans.len() as u32,
            body_contact_spans_s: self.body_spans.clone(),
            min_body_clearance: self.min_body_clearance_m,
            steps: self.steps,
            substeps: self.substeps,
            energy_created_j: self.created_j,
        }
    }
}
