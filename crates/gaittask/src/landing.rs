//! Landing on schedule (beyond the thesis; docs/future-work.md, "Feedback of actual events"):
//! each leg's event angles shift by how far its reference had gone past the touchdown angle
//! when its tip last met the ground.
//!
//! With the thesis's walk the tip is still above the ground when the reference reaches
//! `φ_t = −0.4 rad` at the scheduled touchdown (at the body's height the legs reach the ground
//! nearer the vertical), so it lands about 0.09 s late, and event feedback (Figure 2-5) waits
//! for it every cycle. Here leg `i` tracks the generator's reference plus a shift `δ_i`: after
//! its touchdown of cycle `k`, at which its reference stood `e = φ_ref(t_c) − (φ_end + δ_i)`
//! past the flight's end angle (negative when it landed early), the flight of cycle `k + 1`
//! moves `δ_i` to `δ_i + g e` (linearly with the flight's progress, so the reference stays
//! continuous; `g` = 1 at the first landing, [`GAIN`] after it), and its stance keeps it: the
//! leg then lands where its tip met the ground before, on schedule. `|δ_i| ≤`
//! [`MAX_SHIFT_RAD`]. A contact regained in the second half of a stance is a tip that lost
//! the ground and found it again, not a landing, and a flight's first landing counts (a bounce
//! does not).

use gait::{LegPhase, PhaseKind};
use hexsim::N_LEGS;

/// The share of a landing's error that the next flight corrects after the first landing
/// (which is corrected whole): 0.5, the best of 0.3, 0.5, 0.7 and 1 on the feed-forward walk
/// (docs/future-work.md; 1 overshoots and oscillates, 0.3 converges slower).
pub const GAIN: f64 = 0.5;
/// The largest shift of a leg's event angles (rad).
pub const MAX_SHIFT_RAD: f64 = 0.5;

/// One leg's shift: the flight of `cycle` moves it from `from` to `to`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Shift {
    cycle: i64,
    from: f64,
    to: f64,
}

impl Shift {
    /// The shift in `phase` at `t_s`.
    fn at(&self, phase: &LegPhase, t_s: f64) -> f64 {
        match phase.kind {
            PhaseKind::Flight if phase.cycle == self.cycle => {
                self.from + (self.to - self.from) * phase.progress(t_s).clamp(0.0, 1.0)
            }
            PhaseKind::Flight if phase.cycle > self.cycle => self.to,
            // the stance that ends with lift-off `cycle` comes before the flight
            PhaseKind::Stance if phase.cycle > self.cycle => self.to,
            _ => self.from,
        }
    }
}

/// The six legs' shifts.
#[derive(Debug, Clone, PartialEq)]
pub struct Landing {
    shifts: [Shift; N_LEGS],
}

impl Default for Landing {
    fn default() -> Self {
        Self {
            shifts: [Shift {
                cycle: i64::MIN,
                from: 0.0,
                to: 0.0,
            }; N_LEGS],
        }
    }
}

impl Landing {
    /// The shift of `leg` in `phase` at `t_s` (rad).
    pub fn shift(&self, leg: usize, phase: &LegPhase, t_s: f64) -> f64 {
        self.shifts[leg].at(phase, t_s)
    }

    /// The rate of that shift (rad/s): nonzero in the flight that moves it.
    pub fn rate(&self, leg: usize, phase: &LegPhase) -> f64 {
        let s = &self.shifts[leg];
        if phase.kind == PhaseKind::Flight && phase.cycle == s.cycle {
            (s.to - s.from) / (phase.end_s - phase.start_s)
        } else {
            0.0
        }
    }

    /// `leg`'s tip met the ground after the flight of `flight_cycle`, whose end angle the
    /// generator puts at `end_rad`, while its reference stood at `reference_rad`: the next
    /// flight moves its shift by the difference.
    pub fn touched_down(
        &mut self,
        leg: usize,
        flight_cycle: i64,
        end_rad: f64,
        reference_rad: f64,
    ) {
        let s = &mut self.shifts[leg];
        if s.cycle == flight_cycle + 1 {
            // that flight's landing is known (the tip bounced)
            return;
        }
        let aimed = if flight_cycle >= s.cycle {
            s.to
        } else {
            s.from
        };
        // the reference holds the shift aimed at, so it stood `e` past the touchdown angle
        let e = reference_rad - (end_rad + aimed);
        let gain = if s.cycle == i64::MIN { 1.0 } else { GAIN };
        *s = Shift {
            cycle: flight_cycle + 1,
            from: aimed,
            to: (aimed + gain * e).clamp(-MAX_SHIFT_RAD, MAX_SHIFT_RAD),
        };
    }
}
