//! Model parameters of the robot (thesis Section 4-3, Tables 4-2..4-6; docs/conventions.md).
//!
//! [`ModelParams`] is the serializable description with the thesis's values as defaults;
//! [`Model`] is the validated, immutable model that the algorithms take by reference, with
//! the derived constants computed once.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Number of legs of the robot.
pub const N_LEGS: usize = 6;

/// The rigid body (Table 4-2): a uniform box centred at its centre of mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Body {
    /// Mass m_body (kg), Table 4-2.
    pub mass_kg: f64,
    /// Length l_body (m) along the body axis, Table 4-2.
    pub length_m: f64,
    /// Height h_body (m), Table 4-2.
    pub height_m: f64,
}

impl Default for Body {
    fn default() -> Self {
        Self {
            mass_kg: 10.0,
            length_m: 0.464,
            height_m: 0.060,
        }
    }
}

/// The legs (Table 4-2): thin uniform rods hinged on the body axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Legs {
    /// Mass m_leg of one leg (kg), Table 4-2.
    pub mass_kg: f64,
    /// Length l_leg (m), hinge to tip, Table 4-2.
    pub length_m: f64,
    /// Hinge position of each leg along the body axis from the body's centre of mass (m),
    /// positive forward: p_leg = 197.5 mm for legs 1, 2 (front), 0 for legs 3, 4, −197.5 mm
    /// for legs 5, 6 (Table 4-2, docs/conventions.md).
    pub hinge_offsets_m: [f64; N_LEGS],
}

impl Default for Legs {
    fn default() -> Self {
        Self {
            mass_kg: 0.1,
            length_m: 0.150,
            hinge_offsets_m: [0.1975, 0.1975, 0.0, 0.0, -0.1975, -0.1975],
        }
    }
}

/// How the back-EMF is reflected through the gearbox.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BackEmf {
    /// `n² K_t K_e / R` on the load side (the physics; docs/conventions.md). Default.
    Squared,
    /// `n K_t K_e / R`, as Eq. 2-33 writes it (the thesis's erratum).
    Thesis,
}

/// The DC motors (Table 4-3, Section 2-1-2). Inductance is neglected (Eq. 2-32).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Motor {
    /// Whether the drives act at all; off, the legs are free joints (used by the
    /// energy-conservation tests).
    pub enabled: bool,
    /// Armature resistance R (Ω), Table 4-3.
    pub resistance_ohm: f64,
    /// Torque constant K_t (N m / A), Table 4-3.
    pub torque_constant_nm_per_a: f64,
    /// Speed constant K_e (V s / rad), Table 4-3.
    pub speed_constant_v_s_per_rad: f64,
    /// Rotor inertia J_m (kg m²), Table 4-3.
    pub rotor_inertia_kg_m2: f64,
    /// Viscous motor damping b_m (N m s / rad), motor side; the thesis gives none.
    pub damping_nm_s_per_rad: f64,
    /// Voltage limit (V): commanded voltages are clipped to ±this; U_nom = 24 V, Table 4-3.
    pub voltage_limit_v: f64,
    /// Back-EMF reflection through the gearbox.
    pub back_emf: BackEmf,
}

impl Default for Motor {
    fn default() -> Self {
        Self {
            enabled: true,
            resistance_ohm: 0.611,
            torque_constant_nm_per_a: 2.59e-2,
            speed_constant_v_s_per_rad: 2.59e-2,
            rotor_inertia_kg_m2: 3.33e-6,
            damping_nm_s_per_rad: 0.0,
            voltage_limit_v: 24.0,
            back_emf: BackEmf::Squared,
        }
    }
}

/// The gearboxes (Table 4-4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Gearbox {
    /// Reduction n (motor turns per leg turn), Table 4-4.
    pub reduction: f64,
    /// Inertia J_g (kg m²), Table 4-4.
    pub inertia_kg_m2: f64,
    /// Viscous damping b_g (N m s / rad), load side; the thesis gives none.
    pub damping_nm_s_per_rad: f64,
}

impl Default for Gearbox {
    fn default() -> Self {
        Self {
            reduction: 18.0,
            inertia_kg_m2: 8e-8,
            damping_nm_s_per_rad: 0.0,
        }
    }
}

/// The spring-damper ground contact at each leg tip (Section 2-1-3, Eq. 2-36, Table 4-5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Contact {
    /// Whether the legs touch the ground at all (off: the robot falls through; tests).
    pub enabled: bool,
    /// Horizontal stiffness K_p,g,x (N/m), Table 4-5.
    pub stiffness_x_n_per_m: f64,
    /// Vertical stiffness K_p,g,z (N/m), Table 4-5.
    pub stiffness_z_n_per_m: f64,
    /// Horizontal damping K_d,g,x (N s/m), Table 4-5.
    pub damping_x_n_s_per_m: f64,
    /// Vertical damping K_d,g,z (N s/m), Table 4-5.
    pub damping_z_n_s_per_m: f64,
    /// Coulomb friction coefficient μ: the tangential force is at most μ times the normal
    /// force, and a tip pushed past it slides (its anchor follows). `None`: no limit, the
    /// thesis's spring-damper alone. Range (0, 10].
    pub friction: Option<f64>,
    /// A contact's release gap (m): a tip in contact keeps its anchor and its tangential
    /// spring-damper until it is this high above the ground (the normal force is zero over
    /// the gap). A deviation from the thesis's contact law (Eq. 2-36..2-38: a contact exists
    /// while the tip is at or below the ground), kept as an option for comparison
    /// (docs/deviations.md measures its effect); 0, the thesis's law, by default.
    /// Range [0, 1e-3].
    pub release_gap_m: f64,
}

impl Default for Contact {
    fn default() -> Self {
        Self {
            enabled: true,
            stiffness_x_n_per_m: 1.5e5,
            stiffness_z_n_per_m: 1.5e5,
            damping_x_n_s_per_m: 100.0,
            damping_z_n_s_per_m: 2200.0,
            friction: None,
            release_gap_m: 0.0,
        }
    }
}

/// The PD leg tracker (Eq. 4-44, Table 4-6):
/// `U_i = −K_d φ̇_i − K_p sin(φ_i − φ_ref,i)`; with `feed_forward` (beyond the thesis,
/// docs/future-work.md) `U_i = −K_d (φ̇_i − φ̇_ref,i) − K_p sin(φ_i − φ_ref,i) + (c/a) φ̇_ref,i`,
/// the reference's rate fed forward through the derivative term and the voltage that holds
/// the drive at that rate without torque (`a` the torque per volt, `c` the drive's damping:
/// back-EMF and friction), so that a leg following its reference needs no error to do so.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Pd {
    /// Proportional gain K_p (V/rad), Table 4-6.
    pub kp_v_per_rad: f64,
    /// Derivative gain K_d (V s/rad) on the leg speed, Table 4-6.
    pub kd_v_s_per_rad: f64,
    /// Feed the reference's rate forward (the thesis: no).
    pub feed_forward: bool,
}

impl Default for Pd {
    fn default() -> Self {
        Self {
            kp_v_per_rad: 300.0,
            kd_v_s_per_rad: 10.0,
            feed_forward: false,
        }
    }
}

/// Every parameter of the robot model, with the thesis's values as defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelParams {
    /// The body (Table 4-2).
    pub body: Body,
    /// The legs missing, numbered from 1.
    pub legs: Legs,
    /// The motors (Table 4-3).
    pub motor: Motor,
    /// The gearboxes (Table 4-4).
    pub gearbox: Gearbox,
    /// The ground contact (Table 4-5).
    pub contact: Contact,
    /// The PD trackers (Table 4-6).
    pub pd: Pd,
    /// Gravitational acceleration g (m/s²).
    pub gravity_m_s2: f64,
    /// Power drawn by the on-board electronics (W): P_min of Table 4-1.
    pub electronics_power_w: f64,
}

impl Default for ModelParams {
    /// The thesis's robot (Tables 4-2..4-6).
    fn default() -> Self {
        Self {
            body: Body::default(),
            legs: Legs::default(),
            motor: Motor::default(),
            gearbox: Gearbox::default(),
            contact: Contact::default(),
            pd: Pd::default(),
            gravity_m_s2: 9.81,
            electronics_power_w: 24.0,
        }
    }
}

impl ModelParams {
    /// The thesis's robot (Tables 4-2..4-6); the same as `default()`.
    pub fn zebro() -> Self {
        Self::default()
    }
}

/// A parameter that is out of its range; `field` is the path in the configuration.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("model parameter {field} = {value:?}: expected {expected}")]
pub struct ParamError {
    /// The setting's name.
    pub field: &'static str,
    /// The value given.
    pub value: f64,
    /// What was expected.
    pub expected: &'static str,
}

/// The validated, immutable robot model with derived constants.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    params: ModelParams,
    /// Total mass m_body + 6 m_leg (kg).
    pub(crate) total_mass_kg: f64,
    /// Body pitch inertia about its CoM (kg m²): m (l² + h²) / 12.
    pub(crate) body_inertia_kg_m2: f64,
    /// Leg inertia about its own CoM (kg m²): m l² / 12.
    pub(crate) leg_inertia_kg_m2: f64,
    /// The constant φ_i diagonal of M: m l²/4 + I_leg + n² J_m + J_g (kg m²).
    pub(crate) leg_diagonal_kg_m2: f64,
    /// Load-side torque per volt, n K_t / R (N m / V).
    pub(crate) torque_per_volt: f64,
    /// Load-side speed damping of the drive, n² K_t K_e / R + n b_m + b_g (N m s / rad).
    pub(crate) drive_damping: f64,
}

/// Checks every parameter's range (docs/limits.md): the error names the first one out of it.
fn validate(params: &ModelParams) -> Result<(), ParamError> {
    let positive = [
        ("body.mass_kg", params.body.mass_kg),
        ("body.length_m", params.body.length_m),
        ("body.height_m", params.body.height_m),
        ("legs.mass_kg", params.legs.mass_kg),
        ("legs.length_m", params.legs.length_m),
        ("motor.resistance_ohm", params.motor.resistance_ohm),
        ("gearbox.reduction", params.gearbox.reduction),
        ("motor.voltage_limit_v", params.motor.voltage_limit_v),
    ];
    for (field, value) in positive {
        if !(value.is_finite() && value > 0.0) {
            return Err(ParamError {
                field,
                value,
                expected: "a positive, finite number",
            });
        }
    }
    let non_negative = [
        (
            "motor.torque_constant_nm_per_a",
            params.motor.torque_constant_nm_per_a,
        ),
        (
            "motor.speed_constant_v_s_per_rad",
            params.motor.speed_constant_v_s_per_rad,
        ),
        (
            "motor.rotor_inertia_kg_m2",
            params.motor.rotor_inertia_kg_m2,
        ),
        (
            "motor.damping_nm_s_per_rad",
            params.motor.damping_nm_s_per_rad,
        ),
        ("gearbox.inertia_kg_m2", params.gearbox.inertia_kg_m2),
        (
            "gearbox.damping_nm_s_per_rad",
            params.gearbox.damping_nm_s_per_rad,
        ),
        (
            "contact.stiffness_x_n_per_m",
            params.contact.stiffness_x_n_per_m,
        ),
        (
            "contact.stiffness_z_n_per_m",
            params.contact.stiffness_z_n_per_m,
        ),
        (
            "contact.damping_x_n_s_per_m",
            params.contact.damping_x_n_s_per_m,
        ),
        (
            "contact.damping_z_n_s_per_m",
            params.contact.damping_z_n_s_per_m,
        ),
        ("pd.kp_v_per_rad", params.pd.kp_v_per_rad),
        ("pd.kd_v_s_per_rad", params.pd.kd_v_s_per_rad),
        ("gravity_m_s2", params.gravity_m_s2),
        ("electronics_power_w", params.electronics_power_w),
    ];
    for (field, value) in non_negative {
        if !(value.is_finite() && value >= 0.0) {
            return Err(ParamError {
                field,
                value,
                expected: "a non-negative, finite number",
            });
        }
    }
    if let Some(value) = params.contact.friction
        && !(value.is_finite() && value > 0.0 && value <= 10.0)
    {
        return Err(ParamError {
            field: "contact.friction",
            value,
            expected: "a friction coefficient in (0, 10]",
        });
    }
    let gap = params.contact.release_gap_m;
    if !(gap.is_finite() && (0.0..=1e-3).contains(&gap)) {
        return Err(ParamError {
            field: "contact.release_gap_m",
            value: gap,
            expected: "a gap in [0, 0.001] metres",
        });
    }
    for value in params.legs.hinge_offsets_m {
        if !value.is_finite() {
            return Err(ParamError {
                field: "legs.hinge_offsets_m",
                value,
                expected: "finite offsets in metres",
            });
        }
    }
    Ok(())
}

impl Model {
    /// Validates `params` and derives the constants.
    pub fn new(params: ModelParams) -> Result<Self, ParamError> {
        validate(&params)?;
        let b = params.body;
        let l = params.legs;
        let m = params.motor;
        let g = params.gearbox;
        let n = g.reduction;
        let leg_inertia = l.mass_kg * l.length_m * l.length_m / 12.0;
        let (rotor, torque_per_volt, drive_damping) = if m.enabled {
            let emf_factor = match m.back_emf {
                BackEmf::Squared => n * n,
                BackEmf::Thesis => n,
            };
            (
                n * n * m.rotor_inertia_kg_m2 + g.inertia_kg_m2,
                n * m.torque_constant_nm_per_a / m.resistance_ohm,
                emf_factor * m.torque_constant_nm_per_a * m.speed_constant_v_s_per_rad
                    / m.resistance_ohm
                    + n * m.damping_nm_s_per_rad
                    + g.damping_nm_s_per_rad,
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        Ok(Self {
            params,
            total_mass_kg: b.mass_kg + N_LEGS as f64 * l.mass_kg,
            body_inertia_kg_m2: b.mass_kg * (b.length_m.powi(2) + b.height_m.powi(2)) / 12.0,
            leg_inertia_kg_m2: leg_inertia,
            leg_diagonal_kg_m2: l.mass_kg * l.length_m * l.length_m / 4.0 + leg_inertia + rotor,
            torque_per_volt,
            drive_damping,
        })
    }

    /// The thesis's robot.
    pub fn zebro() -> Self {
        Self::new(ModelParams::zebro()).expect("the thesis's parameters are valid")
    }

    /// The parameters the model was built from.
    pub fn params(&self) -> &ModelParams {
        &self.params
    }

    /// Total mass (kg): 10.6 kg for Zebro.
    pub fn total_mass_kg(&self) -> f64 {
        self.total_mass_kg
    }

    /// Weight `m g` (N), the denominator of the specific resistance.
    pub fn weight_n(&self) -> f64 {
        self.total_mass_kg * self.params.gravity_m_s2
    }

    /// Load-side torque of one drive (N m) for voltage `u` (V) and leg speed `phi_dot`
    /// (rad/s), inductance neglected (Eq. 2-32, 2-33 with n² back-EMF, docs/conventions.md):
    /// `τ = n K_t / R · U − (n² K_t K_e / R + n b_m + b_g) φ̇`.
    pub fn drive_torque(&self, u: f64, phi_dot: f64) -> f64 {
        self.torque_per_volt * u - self.drive_damping * phi_dot
    }

    /// Armature current (A) at voltage `u` and leg speed `phi_dot`: `(U − n K_e φ̇) / R`.
    pub fn motor_current(&self, u: f64, phi_dot: f64) -> f64 {
        let m = &self.params.motor;
        if !m.enabled {
            return 0.0;
        }
        (u - self.params.gearbox.reduction * m.speed_constant_v_s_per_rad * phi_dot)
            / m.resistance_ohm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_constants_of_zebro() {
        let m = Model::zebro();
        assert!((m.total_mass_kg() - 10.6).abs() < 1e-12);
        // n Kt / R = 18 · 0.0259 / 0.611
        assert!((m.torque_per_volt - 0.763_011_456_628_478_2).abs() < 1e-12);
        // n² Kt Ke / R = 324 · 0.0259² / 0.611
        assert!((m.drive_damping - 324.0 * 0.0259 * 0.0259 / 0.611).abs() < 1e-12);
        // m l²/3 + n² J_m + J_g
        let expected = 0.1 * 0.15 * 0.15 / 3.0 + 324.0 * 3.33e-6 + 8e-8;
        assert!((m.leg_diagonal_kg_m2 - expected).abs() < 1e-15);
    }

    #[test]
    fn thesis_back_emf_is_selectable() {
        let mut p = ModelParams::zebro();
        p.motor.back_emf = BackEmf::Thesis;
        let m = Model::new(p).unwrap();
        assert!((m.drive_damping - 18.0 * 0.0259 * 0.0259 / 0.611).abs() < 1e-12);
    }

    #[test]
    fn invalid_parameters_name_the_field() {
        let mut p = ModelParams::zebro();
        p.legs.length_m = 0.0;
        assert_eq!(Model::new(p).unwrap_err().field, "legs.length_m");
        let mut p = ModelParams::zebro();
        p.contact.damping_z_n_s_per_m = -1.0;
        assert_eq!(
            Model::new(p).unwrap_err().field,
            "contact.damping_z_n_s_per_m"
        );
        for bad in [0.0, -0.5, f64::NAN, 11.0] {
            let mut p = ModelParams::zebro();
            p.contact.friction = Some(bad);
            assert_eq!(Model::new(p).unwrap_err().field, "contact.friction");
        }
        let mut p = ModelParams::zebro();
        p.contact.friction = Some(0.6);
        assert!(Model::new(p).is_ok());
    }

    #[test]
    fn motor_current_and_stall_torque() {
        let m = Model::zebro();
        assert!((m.motor_current(24.0, 0.0) - 24.0 / 0.611).abs() < 1e-12);
        // At the no-load speed the current vanishes.
        let no_load = 24.0 / (18.0 * 0.0259);
        assert!(m.motor_current(24.0, no_load).abs() < 1e-12);
    }
}
