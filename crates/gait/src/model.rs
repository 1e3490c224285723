//! The max-plus gait model: timing, `P`, `Q`, `A0`, `A1`, `A_g`, cycle time and steady state
//! (Eq. 2-53..2-70).

use maxplus::{Matrix, MaxPlus, MaxPlusError, Vector};
use thiserror::Error;

use crate::Gait;

/// The gait's timing parameters (Section 2-2-2; Table 5-1 gives the thesis's values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Flight time `τ_f` (s): how long a leg is in the air (Eq. 2-53). Must be positive.
    pub flight_time_s: f64,
    /// Double stance time `τ_Δ` (s): the least time between the touchdown of one leg set and
    /// the lift-off of the next (Eq. 2-57). Zero or negative values (overlapping flights) are
    /// accepted as long as the ground time stays positive.
    pub double_stance_s: f64,
}

impl Default for Timing {
    /// The thesis's values, Table 5-1: `τ_f = 0.6 s`, `τ_Δ = 0.2 s`.
    fn default() -> Self {
        Self {
            flight_time_s: 0.6,
            double_stance_s: 0.2,
        }
    }
}

impl Timing {
    /// The ground time `τ_g = m (τ_f + τ_Δ) - τ_f` (s) for `m` leg sets (Eq. 2-56).
    pub fn ground_time_s(&self, n_sets: usize) -> f64 {
        n_sets as f64 * (self.flight_time_s + self.double_stance_s) - self.flight_time_s
    }

    /// Checks the parameters for a gait of `n_sets` leg sets: τ_f in (0, 10⁴] s, τ_Δ in
    /// [−10⁴, 10⁴] s, and a positive ground time (Eq. 2-56).
    pub fn validate(&self, n_sets: usize) -> Result<(), ModelError> {
        if !(self.flight_time_s > 0.0 && self.flight_time_s <= MAX_TIME_S) {
            return Err(ModelError::InvalidTiming {
                field: "flight_time",
                value: self.flight_time_s,
                expected: "a time in (0, 10000] seconds",
            });
        }
        if !(-MAX_TIME_S..=MAX_TIME_S).contains(&self.double_stance_s) {
            return Err(ModelError::InvalidTiming {
                field: "double_stance",
                value: self.double_stance_s,
                expected: "a time in [-10000, 10000] seconds",
            });
        }
        let ground = self.ground_time_s(n_sets);
        if ground <= 1e-12 {
            return Err(ModelError::NonPositiveGroundTime {
                ground_time_s: ground,
                double_stance_s: self.double_stance_s,
                n_sets,
                min_double_stance_s: -self.flight_time_s * (n_sets as f64 - 1.0) / n_sets as f64,
            });
        }
        Ok(())
    }
}

/// The longest flight or double stance time the model accepts (s): event times stay far
/// from overflowing whatever the number of cycles asked for.
pub const MAX_TIME_S: f64 = 1e4;

/// Why a gait model could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    #[error("invalid {field}: {value:?}; expected {expected}")]
    /// A timing that is not a usable time.
    InvalidTiming {
        /// The timing field.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    #[error(
        "double_stance {double_stance_s} s gives a ground time of {ground_time_s} s for {n_sets} leg set(s) (Eq. 2-56): the double stance time must exceed {min_double_stance_s} s"
    )]
    /// The timing leaves no time on the ground (Eq. 2-56).
    NonPositiveGroundTime {
        /// The ground time it gives (s).
        ground_time_s: f64,
        /// The double stance time τ_Δ (s).
        double_stance_s: f64,
        /// Leg sets of the gait.
        n_sets: usize,
        /// The least double stance time for a positive ground time (s).
        min_double_stance_s: f64,
    },
    #[error("max-plus: {0}")]
    /// The max-plus algebra failed.
    MaxPlus(#[from] MaxPlusError),
    #[error("the gait matrix has no single cycle time; per-node values {0:?}")]
    /// The gait matrix has no single cycle time (its cycle means).
    NoCycleTime(Vec<f64>),
}

/// Touchdown and lift-off times (s) of every leg in one event cycle `k`: the state
/// `x(k) = [t(k); l(k)]` of Eq. 2-59.
#[derive(Debug, Clone, PartialEq)]
pub struct EventTimes {
    /// `t_i(k)`, leg `i` from 0.
    pub touchdown: Vec<f64>,
    /// `l_i(k)`, leg `i` from 0.
    pub liftoff: Vec<f64>,
}

impl EventTimes {
    /// From the stacked max-plus state `[t; l]`.
    pub fn from_state(x: &Vector) -> Self {
        let values = x.to_f64();
        let n = values.len() / 2;
        Self {
            touchdown: values[..n].to_vec(),
            liftoff: values[n..].to_vec(),
        }
    }

    /// The stacked max-plus state `[t; l]`.
    pub fn to_state(&self) -> Vector {
        let mut v: Vec<f64> = self.touchdown.clone();
        v.extend_from_slice(&self.liftoff);
        Vector::from_f64(&v)
    }

    /// All times shifted by `dt` seconds.
    pub fn shifted(&self, dt: f64) -> Self {
        Self {
            touchdown: self.touchdown.iter().map(|t| t + dt).collect(),
            liftoff: self.liftoff.iter().map(|t| t + dt).collect(),
        }
    }

    /// The earliest lift-off of the cycle.
    pub fn first_liftoff(&self) -> f64 {
        self.liftoff.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

/// A gait with its timing, as the matrices of the Switching Max-Plus-linear model.
///
/// Immutable once built; a gait switch builds a new model.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitModel {
    gait: Gait,
    timing: Timing,
    p: Matrix,
    q: Matrix,
    a0: Matrix,
    a1: Matrix,
    gait_matrix: Matrix,
    cycle_time_s: f64,
    steady_state: EventTimes,
}

impl GaitModel {
    /// Builds `P`, `Q` (Eq. 2-65..2-67), `A0`, `A1` (Eq. 2-61), `A_g = A0* ⊗ A1` (Eq. 2-63),
    /// the cycle time `λ` (eigenvalue of `A_g`, Eq. 2-48) and the steady-state event times
    /// (its eigenvector, shifted so that the earliest lift-off is at 0 s).
    pub fn new(gait: Gait, timing: Timing) -> Result<Self, ModelError> {
        let n = gait.n_legs();
        let m = gait.n_sets();
        timing.validate(m)?;
        let tau_f = MaxPlus::new(timing.flight_time_s);
        let tau_d = MaxPlus::new(timing.double_stance_s);
        let tau_g = MaxPlus::new(timing.ground_time_s(m));

        let (p, q) = synchronisation_matrices(&gait, tau_d);

        // A0 = [ℰ, τ_f E; P, ℰ],  A1 = [E, ℰ; τ_g E ⊕ Q, E]   (Eq. 2-61)
        let mut a0 = Matrix::epsilon(2 * n, 2 * n);
        let mut a1 = Matrix::epsilon(2 * n, 2 * n);
        let tg_q = Matrix::diagonal(n, tau_g).oplus(&q)?;
        for i in 0..n {
            a0[(i, n + i)] = tau_f;
            a1[(i, i)] = MaxPlus::E;
            a1[(n + i, n + i)] = MaxPlus::E;
            for j in 0..n {
                a0[(n + i, j)] = p[(i, j)];
                a1[(n + i, j)] = tg_q[(i, j)];
            }
        }
        let gait_matrix = Matrix::explicit_form(&a0, &a1)?;

        let eigen = gait_matrix.eigen()?;
        let cycle_time_s = eigen.cycle_time().ok_or_else(|| {
            ModelError::NoCycleTime(eigen.eigenvalues.iter().map(|l| l.value()).collect())
        })?;
        let raw = EventTimes::from_state(&eigen.eigenvector);
        let steady_state = raw.shifted(-raw.first_liftoff());
        Ok(Self {
            gait,
            timing,
            p,
            q,
            a0,
            a1,
            gait_matrix,
            cycle_time_s,
            steady_state,
        })
    }

    /// The gait.
    pub fn gait(&self) -> &Gait {
        &self.gait
    }

    /// The timing parameters.
    pub fn timing(&self) -> Timing {
        self.timing
    }

    /// Number of legs `n`.
    pub fn n_legs(&self) -> usize {
        self.gait.n_legs()
    }

    /// The ground time `τ_g` (s), Eq. 2-56.
    pub fn ground_time_s(&self) -> f64 {
        self.timing.ground_time_s(self.gait.n_sets())
    }

    /// `P` (`n × n`): `[P]_{L_{j+1}, L_j} = τ_Δ` (Eq. 2-65, 2-67).
    pub fn p(&self) -> &Matrix {
        &self.p
    }

    /// `Q` (`n × n`): `[Q]_{L_1, L_m} = τ_Δ` (Eq. 2-66, 2-67).
    pub fn q(&self) -> &Matrix {
        &self.q
    }

    /// `A0` (`2n × 2n`) of the implicit system, Eq. 2-61, 2-62.
    pub fn a0(&self) -> &Matrix {
        &self.a0
    }

    /// `A1` (`2n × 2n`) of the implicit system, Eq. 2-61, 2-62.
    pub fn a1(&self) -> &Matrix {
        &self.a1
    }

    /// The gait matrix `A_g = A0* ⊗ A1` (`2n × 2n`), Eq. 2-63.
    pub fn gait_matrix(&self) -> &Matrix {
        &self.gait_matrix
    }

    /// The cycle time `λ` (s): the max-plus eigenvalue of `A_g` (Eq. 2-48, 2-70).
    pub fn cycle_time_s(&self) -> f64 {
        self.cycle_time_s
    }

    /// The steady-state event times of one cycle (the eigenvector of `A_g`), shifted so that
    /// the earliest lift-off is at 0 s.
    pub fn steady_state(&self) -> &EventTimes {
        &self.steady_state
    }

    /// One step of the implicit system with lower bounds: the least `x(k)` with
    /// `x(k) = A0 ⊗ x(k) ⊕ A1 ⊗ x(k-1) ⊕ d`, i.e. `A_g ⊗ x(k-1) ⊕ A0* ⊗ d`. `d` holds event
    /// times known to be no earlier than given (feedback, Figure 2-5), `ε` elsewhere.
    pub fn step(&self, previous: &EventTimes, bounds: &Vector) -> Result<EventTimes, ModelError> {
        let rhs = self.a1.otimes_vec(&previous.to_state())?.oplus(bounds)?;
        Ok(EventTimes::from_state(&self.a0.solve_implicit(&rhs)?))
    }
}

/// `P` and `Q` of Eq. 2-65..2-67: every leg of set `j+1` waits `τ_Δ` for every leg of set
/// `j`; every leg of set 1 waits `τ_Δ` for every leg of set `m` of the previous cycle.
fn synchronisation_matrices(gait: &Gait, tau_d: MaxPlus) -> (Matrix, Matrix) {
    let n = gait.n_legs();
    let sets = gait.sets();
    let mut p = Matrix::epsilon(n, n);
    for pair in sets.windows(2) {
        for &later in &pair[1] {
            for &earlier in &pair[0] {
                p[(later, earlier)] = tau_d;
            }
        }
    }
    let mut q = Matrix::epsilon(n, n);
    for &first in &sets[0] {
        for &last in &sets[sets.len() - 1] {
            q[(first, last)] = tau_d;
        }
    }
    (p, q)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tripod() -> GaitModel {
        GaitModel::new(Gait::named("tripod").unwrap(), Timing::default()).unwrap()
    }

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
    }

    #[test]
    fn tripod_times_match_the_thesis() {
        // Section 5-1: τ_f = 0.6 s, τ_Δ = 0.2 s, tripod: τ_g = 1.0 s, cycle time 1.6 s.
        let m = tripod();
        assert!((m.ground_time_s() - 1.0).abs() < 1e-12);
        assert!((m.cycle_time_s() - 1.6).abs() < 1e-12);
        let s = m.steady_state();
        assert!(close(&s.liftoff, &[0.0, 0.8, 0.8, 0.0, 0.0, 0.8]));
        assert!(close(&s.touchdown, &[0.6, 1.4, 1.4, 0.6, 0.6, 1.4]));
    }

    #[test]
    fn p_and_q_encode_the_leg_sets() {
        let m = tripod();
        // [P]_{L2, L1} = τ_Δ for every pair: legs 2,3,6 wait for legs 1,4,5.
        for later in [1, 2, 5] {
            for earlier in [0, 3, 4] {
                assert_eq!(m.p()[(later, earlier)], MaxPlus::new(0.2));
                assert_eq!(m.q()[(earlier, later)], MaxPlus::new(0.2));
                assert!(m.p()[(earlier, later)].is_epsilon());
            }
        }
        assert!(m.p().is_nilpotent().unwrap());
        assert!(m.a0().is_nilpotent().unwrap());
    }

    #[test]
    fn eq_2_69_gives_the_same_steady_state_for_the_tripod() {
        // v = A_g ⊗ 0 (Eq. 2-69) and λ = max(A_g ⊗ v - v) (Eq. 2-70).
        let m = tripod();
        let v = m.gait_matrix().otimes_vec(&Vector::zeros(12)).unwrap();
        let ev = EventTimes::from_state(&v);
        let shifted = ev.shifted(-ev.first_liftoff());
        assert!(close(&shifted.liftoff, &m.steady_state().liftoff));
        assert!(close(&shifted.touchdown, &m.steady_state().touchdown));
        let av = m.gait_matrix().otimes_vec(&v).unwrap();
        let lambda = av
            .to_f64()
            .iter()
            .zip(v.to_f64())
            .map(|(a, b)| a - b)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((lambda - 1.6).abs() < 1e-12);
    }

    #[test]
    fn cycle_time_of_other_gaits_is_m_times_flight_plus_double_stance() {
        let timing = Timing {
            flight_time_s: 0.5,
            double_stance_s: 0.1,
        };
        for (name, m_sets) in [("tetrapod", 3), ("wave", 6), ("ripple", 6), ("pronk", 1)] {
            let model = GaitModel::new(Gait::named(name).unwrap(), timing).unwrap();
            let expected = m_sets as f64 * 0.6;
            assert!(
                (model.cycle_time_s() - expected).abs() < 1e-9,
                "{name}: {}",
                model.cycle_time_s()
            );
        }
        let biped = GaitModel::new(Gait::parse("{1} < {2}", 2).unwrap(), timing).unwrap();
        assert!((biped.cycle_time_s() - 1.2).abs() < 1e-12);
        assert!(close(&biped.steady_state().liftoff, &[0.0, 0.6]));
        let trot = GaitModel::new(Gait::parse("{1,4} < {2,3}", 4).unwrap(), timing).unwrap();
        assert!(close(&trot.steady_state().touchdown, &[0.5, 1.1, 1.1, 0.5]));
    }

    #[test]
    fn steady_state_is_an_eigenvector() {
        let m = GaitModel::new(Gait::named("tetrapod").unwrap(), Timing::default()).unwrap();
        let x0 = m.steady_state().to_state();
        let x1 = m.gait_matrix().otimes_vec(&x0).unwrap();
        assert!(close(
            &x1.to_f64(),
            &x0.scale(MaxPlus::new(m.cycle_time_s())).to_f64()
        ));
    }

    #[test]
    fn invalid_timings_are_rejected() {
        let gait = Gait::named("tripod").unwrap();
        for (tf, td, field) in [
            (0.0, 0.2, "flight_time"),
            (-0.1, 0.2, "flight_time"),
            (f64::NAN, 0.2, "flight_time"),
            (0.6, f64::INFINITY, "double_stance"),
        ] {
            let t = Timing {
                flight_time_s: tf,
                double_stance_s: td,
            };
            match GaitModel::new(gait.clone(), t) {
                Err(ModelError::InvalidTiming { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{other:?}"),
            }
        }
        // τ_g = 2 (0.6 - 0.35) - 0.6 < 0
        let t = Timing {
            flight_time_s: 0.6,
            double_stance_s: -0.35,
        };
        assert!(matches!(
            GaitModel::new(gait.clone(), t),
            Err(ModelError::NonPositiveGroundTime { .. })
        ));
        // pronk with τ_Δ = 0: τ_g = 0
        let t = Timing {
            flight_time_s: 0.6,
            double_stance_s: 0.0,
        };
        assert!(GaitModel::new(Gait::named("pronk").unwrap(), t).is_err());
        // a negative double stance with a positive ground time is allowed
        let t = Timing {
            flight_time_s: 0.6,
            double_stance_s: -0.1,
        };
        let m = GaitModel::new(gait, t).unwrap();
        assert!((m.cycle_time_s() - 1.0).abs() < 1e-12);
    }
}
