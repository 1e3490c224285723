//! The PD leg tracker (Eq. 4-44) and the DC drives (Section 2-1-2): reference angles to
//! voltages to torques, currents and electrical power.

use crate::Model;

/// A leg's reference: angle (rad) and its rate (rad/s), from the continuous-time scheduler,
/// and a limit on the drive's torque (impact-aware tracking; infinite: the thesis's PD).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegRef {
    /// Reference angle φ_ref (rad).
    pub angle_rad: f64,
    /// Its rate (rad/s).
    pub rate_rad_s: f64,
    /// The largest load-side torque |τ| the drive may apply (N m, ≥ 0); 0 lets the leg
    /// coast, `f64::INFINITY` leaves the PD alone.
    pub torque_limit_nm: f64,
}

impl Default for LegRef {
    fn default() -> Self {
        Self {
            angle_rad: 0.0,
            rate_rad_s: 0.0,
            torque_limit_nm: f64::INFINITY,
        }
    }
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
    /// `U = −K_d φ̇ − K_p sin(φ − φ_ref)` (Eq. 4-44; with `pd.feed_forward` the reference's
    /// rate fed forward, [`crate::Pd`]), clipped; `τ = n K_t/R U − c φ̇`; with a finite
    /// torque limit the voltage is clipped further to where `|τ|` is within it.
    pub fn new(model: &Model, phi: f64, phi_dot: f64, r: LegRef) -> Self {
        let pd = Self::pd(model, phi, phi_dot, r);
        if r.torque_limit_nm < f64::INFINITY {
            pd.torque_limited(model, phi_dot, r.torque_limit_nm)
        } else {
            pd
        }
    }

    /// The thesis's PD and voltage limit.
    fn pd(model: &Model, phi: f64, phi_dot: f64, r: LegRef) -> Self {
        let p = model.params();
        if !p.motor.enabled {
            return Self::default();
        }
        let (se, ce) = libm::sincos(phi - r.angle_rad);
        let mut commanded = -p.pd.kd_v_s_per_rad * phi_dot - p.pd.kp_v_per_rad * se;
        if p.pd.feed_forward {
            commanded +=
                (p.pd.kd_v_s_per_rad + model.drive_damping / model.torque_per_volt) * r.rate_rad_s;
        }
        let limit = p.motor.voltage_limit_v;
        let voltage = commanded.clamp(-limit, limit);
        let a = model.torque_per_volt;
        let (du_dphidot, du_dphi) = if commanded.abs() > limit {
            (0.0, 0.0)
        } else {
            (-p.pd.kd_v_s_per_rad, -p.pd.kp_v_per_rad * ce.max(0.0))
        };
        Self {
            commanded_v: commanded,
            voltage_v: voltage,
            torque_nm: model.drive_torque(voltage, phi_dot),
            damping: a * du_dphidot - model.drive_damping,
            stiffness: a * du_dphi,
        }
    }

    /// The same with the voltage clipped to `|τ| ≤ limit`: `U ∈ [(c φ̇ − limit)/a, (c φ̇ +
    /// limit)/a]` (`a` the torque per volt, `c` the drive's damping); where that clips, the
    /// torque is the constant ±limit, so neither the leg's speed nor its angle moves it.
    fn torque_limited(self, model: &Model, phi_dot: f64, limit: f64) -> Self {
        let a = model.torque_per_volt;
        let coast = model.drive_damping * phi_dot / a;
        let band = limit / a;
        if (self.voltage_v - coast).abs() <= band {
            return self;
        }
        let voltage = self.voltage_v.clamp(coast - band, coast + band);
        Self {
            voltage_v: voltage,
            torque_nm: model.drive_torque(voltage, phi_dot),
            damping: 0.0,
            stiffness: 0.0,
            ..self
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
                ..LegRef::default()
            },
        );
        assert_eq!(far.voltage_v, 24.0);
        assert_eq!(far.stiffness, 0.0);
        // saturated: only the back-EMF damps
        assert!((far.damping + 324.0 * 0.0259 * 0.0259 / 0.611).abs() < 1e-12);
    }

    /// With the rate fed forward, a leg exactly on a moving reference is driven at it
    /// without torque beyond what holds its speed: no tracking error is needed.
    #[test]
    fn feed_forward_holds_a_leg_on_its_moving_reference() {
        let mut m = Model::zebro();
        let r = LegRef {
            angle_rad: 0.5,
            rate_rad_s: 3.0,
            ..LegRef::default()
        };
        let thesis = DriveOutput::new(&m, 0.5, 3.0, r);
        assert!(
            thesis.torque_nm < -1.0,
            "the thesis's PD brakes the leg: {thesis:?}"
        );
        let mut p = *m.params();
        p.pd.feed_forward = true;
        m = Model::new(p).unwrap();
        let ff = DriveOutput::new(&m, 0.5, 3.0, r);
        assert!(ff.torque_nm.abs() < 1e-12, "{ff:?}");
        // the feed-forward is a constant of the state: the law's derivatives are the PD's
        let (a, c) = (m.torque_per_volt, m.drive_damping);
        assert!((ff.damping - (-10.0 * a - c)).abs() < 1e-12);
        assert!((ff.stiffness - (-300.0 * a)).abs() < 1e-12);
        // at rest on a resting reference the two laws agree
        let still = LegRef {
            angle_rad: 0.2,
            ..LegRef::default()
        };
        assert_eq!(DriveOutput::new(&m, 0.0, 0.0, still).voltage_v, {
            let thesis = Model::zebro();
            DriveOutput::new(&thesis, 0.0, 0.0, still).voltage_v
        });
    }

    #[test]
    fn a_torque_limit_clips_the_torque_and_zero_lets_the_leg_coast() {
        let m = Model::zebro();
        let far = |limit| {
            DriveOutput::new(
                &m,
                0.0,
                2.0,
                LegRef {
                    angle_rad: 1.0,
                    torque_limit_nm: limit,
                    ..LegRef::default()
                },
            )
        };
        let free = far(f64::INFINITY);
        assert!(free.torque_nm > 1.0);
        let limited = far(1.0);
        assert!((limited.torque_nm - 1.0).abs() < 1e-12);
        assert_eq!((limited.damping, limited.stiffness), (0.0, 0.0));
        assert!(limited.voltage_v < free.voltage_v);
        let coasting = far(0.0);
        assert!(coasting.torque_nm.abs() < 1e-12);
        // coasting draws only what the motor's own friction takes
        assert!(coasting.power_w(&m, 2.0).abs() < 0.1 * free.power_w(&m, 2.0));
        // a limit above what the PD asks changes nothing
        assert_eq!(far(1e3), free);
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
                ..LegRef::default()
            },
        );
        assert!((d.power_w(&m, 0.0) - 24.0 * 24.0 / 0.611).abs() < 1e-9);
    }
}
