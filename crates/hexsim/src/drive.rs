//! The PD leg tracker (Eq. 4-44) and the DC drives (Section 2-1-2): reference angles to
//! voltages to torques, currents and electrical power.

use crate::Model;

/// A leg's reference: angle (rad) and its rate (rad/s), from the continuous-time scheduler,
/// and how its drive is commanded now.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LegRef {
    /// Reference angle φ_ref (rad).
    pub angle_rad: f64,
    /// Its rate (rad/s).
    pub rate_rad_s: f64,
    /// The drive's mode at this instant (the controller's impact window).
    pub mode: DriveMode,
}

/// How a drive is commanded (thesis Chapter 6: "applying e.g. zero-torque control can prevent
/// large spikes" of power at impact).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum DriveMode {
    /// The PD of Eq. 4-44, clipped at the motor's voltage limit.
    #[default]
    Track,
    /// The PD clipped at this lower voltage (V): a torque limit.
    Limited(f64),
    /// No armature current: the voltage equals the back-EMF, so the motor gives no torque
    /// and draws no power (the gearbox's friction still acts).
    Coast,
}

/// What one drive does at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveOutput {
    /// The PD's voltage before the limit (V), Eq. 4-44.
    pub commanded_v: f64,
    /// The voltage applied, clipped to ±`voltage_limit_v` (V).
    pub voltage_v: f64,
    /// Load-side torque on φ (N m), Eq. 2-33.
    pub torque_nm: f64,
    /// `∂τ/∂φ̇` (N m s/rad, ≤ 0): the drive's damping as the integrator sees it.
    pub damping: f64,
    /// `∂τ/∂φ` (N m/rad, ≤ 0): the PD's stiffness, floored at zero.
    pub stiffness: f64,
}

impl DriveOutput {
    /// The drive of a leg at angle `phi` (rad), speed `phi_dot` (rad/s), tracking `r`.
    /// `U = −K_d φ̇ − K_p sin(φ − φ_ref)` (Eq. 4-44), clipped (at the mode's limit; in
    /// [`DriveMode::Coast`] `U = n K_e φ̇`); `τ = n K_t/R U − c φ̇`.
    pub fn new(model: &Model, phi: f64, phi_dot: f64, r: LegRef) -> Self {
        let p = model.params();
        if !p.motor.enabled {
            return Self::default();
        }
        let (se, ce) = libm::sincos(phi - r.angle_rad);
        let commanded = -p.pd.kd_v_s_per_rad * phi_dot - p.pd.kp_v_per_rad * se;
        let limit = match r.mode {
            DriveMode::Limited(v) => v.min(p.motor.voltage_limit_v),
            _ => p.motor.voltage_limit_v,
        };
        let a = model.torque_per_volt;
        let (voltage, du_dphidot, du_dphi) = if r.mode == DriveMode::Coast {
            let emf = p.gearbox.reduction * p.motor.speed_constant_v_s_per_rad;
            (emf * phi_dot, emf, 0.0)
        } else if commanded.abs() > limit {
            (commanded.clamp(-limit, limit), 0.0, 0.0)
        } else {
            (
                commanded,
                -p.pd.kd_v_s_per_rad,
                -p.pd.kp_v_per_rad * ce.max(0.0),
            )
        };
        Self {
            commanded_v: commanded,
            voltage_v: voltage,
            torque_nm: model.drive_torque(voltage, phi_dot),
            damping: a * du_dphidot - model.drive_damping,
            stiffness: a * du_dphi,
        }
    }

    /// Electrical power drawn by the motor, `U I` (W); negative when it regenerates.
    pub fn power_w(&self, model: &Model, phi_dot: f64) -> f64 {
        self.voltage_v * model.motor_current(self.voltage_v, phi_dot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pd_law_and_clipping() {
        let m = Model::zebro();
        let r = LegRef {
            angle_rad: 0.1,
            rate_rad_s: 0.0,
            ..LegRef::default()
        };
        let d = DriveOutput::new(&m, 0.0, 1.0, r);
        let expected = -10.0 * 1.0 - 300.0 * (-0.1f64).sin();
        assert!((d.commanded_v - expected).abs() < 1e-12);
        assert_eq!(d.voltage_v, d.commanded_v);
        assert!(d.damping < 0.0 && d.stiffness < 0.0);
        let far = DriveOutput::new(
            &m,
            0.0,
            0.0,
            LegRef {
                angle_rad: 1.0,
                rate_rad_s: 0.0,
                ..LegRef::default()
            },
        );
        assert_eq!(far.voltage_v, 24.0);
        assert_eq!(far.stiffness, 0.0);
        // saturated: only the back-EMF damps
        assert!((far.damping + 324.0 * 0.0259 * 0.0259 / 0.611).abs() < 1e-12);
    }

    #[test]
    fn power_is_voltage_times_current() {
        let m = Model::zebro();
        let d = DriveOutput::new(
            &m,
            0.0,
            0.0,
            LegRef {
                angle_rad: 1.0,
                rate_rad_s: 0.0,
                ..LegRef::default()
            },
        );
        assert!((d.power_w(&m, 0.0) - 24.0 * 24.0 / 0.611).abs() < 1e-9);
    }

    #[test]
    fn a_limited_drive_is_clipped_lower_and_a_coasting_one_draws_no_current() {
        let m = Model::zebro();
        let far = |mode| {
            DriveOutput::new(
                &m,
                0.0,
                2.0,
                LegRef {
                    angle_rad: 1.0,
                    rate_rad_s: 0.0,
                    mode,
                },
            )
        };
        let limited = far(DriveMode::Limited(3.0));
        assert_eq!((limited.voltage_v, limited.stiffness), (3.0, 0.0));
        let coast = far(DriveMode::Coast);
        assert!(m.motor_current(coast.voltage_v, 2.0).abs() < 1e-12);
        assert!(coast.power_w(&m, 2.0).abs() < 1e-12);
        // only the friction of motor and gearbox is left of the drive's torque
        let friction = m.drive_torque(coast.voltage_v, 2.0);
        assert!(friction <= 0.0 && friction > -0.1, "{friction}");
        assert_eq!(coast.torque_nm, friction);
    }
}
