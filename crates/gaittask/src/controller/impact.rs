//! Impact-aware tracking (the thesis's Chapter 6, its future work; docs/future-work.md): the
//! legs' touchdowns as contact shows them, and the torque limit of the window that opens at
//! each.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use hexsim::N_LEGS;

/// Impact-aware tracking (the thesis's Chapter 6: "applying e.g. zero-torque control can
/// prevent large spikes"): from the moment a leg's tip touches the ground its drive's
/// torque is held within `limit_nm` for `hold_s`, or until the tip's normal force first
/// reaches `end_force_n` if that is sooner (the leg then carries the body), then the limit
/// rises linearly to `full_nm` over `ramp_s`, after which the PD acts alone again. With
/// `strike_gain_nm` the hold's limit grows with how far from the vertical the leg strikes
/// ([`ImpactWindow::hold_limit`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactWindow {
    /// How long the limit holds after touchdown (s).
    pub hold_s: f64,
    /// The torque limit while it holds (N m); 0: the leg coasts. With `strike_gain_nm`, the
    /// least limit.
    pub limit_nm: f64,
    /// The hold's limit per unit of `|tan θ|`, θ the leg's angle from the vertical when it
    /// touches down (N m); 0: `limit_nm` at every touchdown.
    pub strike_gain_nm: f64,
    /// How long the limit takes to rise back (s).
    pub ramp_s: f64,
    /// Where the rise ends (N m): the drive's stall torque at its voltage limit.
    pub full_nm: f64,
    /// The normal force that ends the hold (N); ∞: the hold lasts `hold_s`.
    pub end_force_n: f64,
}

impl ImpactWindow {
    /// The hold's limit of a leg that touches down at the absolute angle `theta_rad` (from
    /// pointing straight down, any turn): `max(limit_nm, strike_gain_nm · |tan θ|)`; none (∞,
    /// the PD alone) where that reaches `full_nm` or the leg is at or past the horizontal. A
    /// leg that lands far from the vertical, under a body riding low, must carry the body at
    /// once; one that lands near it may yield (docs/future-work.md).
    pub fn hold_limit(&self, theta_rad: f64) -> f64 {
        if self.strike_gain_nm == 0.0 {
            return self.limit_nm;
        }
        let from_vertical = ((theta_rad + PI).rem_euclid(TAU) - PI).abs();
        let lever = if from_vertical < FRAC_PI_2 {
            from_vertical.tan()
        } else {
            f64::INFINITY
        };
        let hold = (self.strike_gain_nm * lever).max(self.limit_nm);
        // a leg asked for the stall torque or more is not held at all: the PD alone
        if hold >= self.full_nm {
            f64::INFINITY
        } else {
            hold
        }
    }

    /// The torque limit `since_s` after a touchdown whose hold's limit is `hold_nm` and whose
    /// tip was first loaded to `end_force_n` `loaded_s` after it (∞: not yet).
    pub(super) fn limit(&self, since_s: f64, loaded_s: f64, hold_nm: f64) -> f64 {
        let rising = since_s - self.hold_s.min(loaded_s);
        if hold_nm == f64::INFINITY {
            // not held: nothing to ramp back from
            f64::INFINITY
        } else if rising < 0.0 {
            hold_nm
        } else if rising < self.ramp_s {
            hold_nm + (self.full_nm - hold_nm) * rising / self.ramp_s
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
