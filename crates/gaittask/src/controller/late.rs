//! Event feedback's late touchdowns (the thesis's Figure 2-5, the actual touchdowns fed back
//! to the schedule; docs/future-work.md): the lead a late leg's reference takes over the
//! generator's, by its stance's rate or seeking the ground.

use gait::{LegPhase, PhaseKind, Reference};
use std::f64::consts::TAU;

/// A touchdown that feedback is waiting for: the flight of cycle `flight_cycle` was due to
/// end at `due_s`; until the leg lands its reference keeps turning at `rate_rad_s` (its
/// stance's rate) past the flight's end angle, so that a leg held above the ground reaches
/// it, and the stance after gives that lead back evenly by its lift-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Late {
    pub(super) flight_cycle: i64,
    pub(super) due_s: f64,
    pub(super) rate_rad_s: f64,
    /// Seeking the ground ([`Late::seeking`]): when the tip touched in the stance, and the
    /// lead then; None: not yet (or not seeking).
    pub(super) touched: Option<(f64, f64)>,
}

impl Late {
    /// The lead (rad) over the generator's reference of a leg in `phase` at `t_s`.
    pub(super) fn lead(&self, phase: &LegPhase, t_s: f64) -> f64 {
        match phase.kind {
            PhaseKind::Flight if phase.cycle == self.flight_cycle => {
                self.rate_rad_s * (t_s - self.due_s).max(0.0)
            }
            PhaseKind::Stance if phase.cycle == self.flight_cycle + 1 => {
                let landed = self.rate_rad_s * (phase.start_s - self.due_s).max(0.0);
                landed * (1.0 - phase.progress(t_s))
            }
            _ => 0.0,
        }
    }

    /// The lead (rad) and its rate (rad/s) of a leg that seeks the ground at `rate_rad_s`,
    /// in `phase` at `t_s`, `generated` the generator's reference there: it grows from the
    /// due touchdown on until the tip touches, but never takes the reference past pointing
    /// straight down (`2π k` in the stance that ends with lift-off `k`, where the tip is
    /// lowest: turning on would lift it), and after the touch it is given back linearly by
    /// the stance's lift-off.
    pub(super) fn seeking(&self, phase: &LegPhase, t_s: f64, generated: &Reference) -> (f64, f64) {
        let grown = |t: f64| self.rate_rad_s * (t - self.due_s).max(0.0);
        match phase.kind {
            PhaseKind::Flight if phase.cycle == self.flight_cycle => (
                grown(t_s),
                if t_s > self.due_s {
                    self.rate_rad_s
                } else {
                    0.0
                },
            ),
            PhaseKind::Stance if phase.cycle == self.flight_cycle + 1 => match self.touched {
                Some((touched_s, lead)) => {
                    let left = phase.end_s - touched_s;
                    (lead * ((phase.end_s - t_s) / left).max(0.0), -lead / left)
                }
                None => {
                    let down = (TAU * phase.cycle as f64 - generated.angle_rad).max(0.0);
                    if grown(t_s) <= down {
                        (grown(t_s), self.rate_rad_s)
                    } else {
                        // held pointing down while the stance's reference comes up to it
                        (
                            down,
                            if down > 0.0 {
                                -generated.rate_rad_s
                            } else {
                                0.0
                            },
                        )
                    }
                }
            },
            _ => (0.0, 0.0),
        }
    }
}
