//! Gait switching whose stance legs keep together (beyond the thesis: its Section 2-2 switches
//! the max-plus model, Lopes et al. 2010, and leaves the references to Eq. 2-72).
//!
//! After a switch the stances of one cycle have different lengths (tripod → tetrapod: 1.8 s
//! and 2.6 s, where the tripod's are 1.0 s), so Eq. 2-72's linear stances turn at different
//! rates while their tips are anchored to the same ground, and the legs fight
//! (docs/future-work.md). Here every leg on the ground turns at one common rate through a
//! switch's transition window `[a, b]`: `a` the earliest touchdown of the cycle before the
//! switch, `b` the latest lift-off of the switch's cycle (before `a` every stance is the old
//! gait's, after `b` every stance began in the new gait). The common stance frequency `ρ`
//! (stances per second) is, with `d_i` the scheduled length of the stance leg `i` is in,
//!
//! ```text
//! ρ(s) = 1 / d_old                         s < a   (the old gait's steady stance, λ − τ_f)
//!      = mean of 1 / d_i over the legs     a ≤ s < b
//!        on the ground at s
//!      = 1 / d_new                         s ≥ b
//! ```
//!
//! so the rate passes from the old gait's stance rate to the new one's through the stances
//! of the transition (a blend linear in time from the old rate to the new measured worse: it
//! starts the transition's long stances at the old gait's faster rate). A stance `[t_d, t_l)`
//! that overlaps a window turns its leg by `Δφ ∫ ρ`, `Δφ` the generator's stance span
//! (`φ_l − φ_t` for Eq. 2-72), so every leg on the ground turns at `Δφ ρ(s)`. Its turn then
//! differs from `Δφ` by the excess `e = Δφ (∫_{t_d}^{t_l} ρ − 1)`, which the stance takes
//! [`TOUCHDOWN_SHARE`] of off its touchdown angle and the rest onto its lift-off angle:
//!
//! ```text
//! φ(t) = φ_start − 0.4 e + Δφ ∫_{t_d}^{t} ρ(s) ds
//! ```
//!
//! The flights next to it give that back linearly (the one before lands `0.4 e` early, the
//! one after starts `0.6 e` late and ends on the generator's angle), so the reference is
//! continuous. A stance that overlaps no window, and a flight next to none, is the
//! generator's, to the bit.

use gait::{LegPhase, PhaseKind, Reference, ReferenceGenerator, Scheduler};

/// One switch's window: the stance frequency before it, in it (piecewise constant: from
/// each `(start_s, hz)` to the next start, the last to `to_s`) and after it (1/s).
#[derive(Debug, Clone, PartialEq)]
struct Window {
    from_s: f64,
    to_s: f64,
    before_hz: f64,
    pieces: Vec<(f64, f64)>,
    after_hz: f64,
}

impl Window {
    /// The stance frequency at `s`.
    fn rate(&self, s: f64) -> f64 {
        if s < self.from_s {
            return self.before_hz;
        }
        if s >= self.to_s {
            return self.after_hz;
        }
        let i = self.pieces.partition_point(|&(start, _)| start <= s);
        self.pieces[i.saturating_sub(1)].1
    }

    /// `∫ ρ` over `[t0, t1] ∩ [from, to]` (the window's part of the integral).
    fn inside(&self, t0: f64, t1: f64) -> f64 {
        let mut total = 0.0;
        for (i, &(start, hz)) in self.pieces.iter().enumerate() {
            let end = self.pieces.get(i + 1).map_or(self.to_s, |p| p.0);
            let (lo, hi) = (t0.max(start), t1.min(end));
            if hi > lo {
                total += hz * (hi - lo);
            }
        }
        total
    }
}

/// The share of a transition stance's excess `e` taken off its touchdown angle (the rest is
/// added to its lift-off angle): 0.4, the best of 0, 0.2, 0.3, 0.35, 0.4, 0.45, 0.5, 0.6 on
/// configs/gait-switching.toml (docs/future-work.md, "Gait switching").
pub const TOUCHDOWN_SHARE: f64 = 0.4;

/// The stances of a gait's steady state per second: `1 / (λ − τ_f)`.
fn stance_hz(model: &gait::GaitModel) -> f64 {
    let steady = model.steady_state();
    1.0 / (model.cycle_time_s() - (steady.touchdown[0] - steady.liftoff[0]))
}

/// The stance of `leg` that ends with the lift-off of cycle `c` (None before the schedule).
fn stance(scheduler: &Scheduler, leg: usize, c: i64) -> Option<LegPhase> {
    Some(LegPhase {
        kind: PhaseKind::Stance,
        cycle: c,
        start_s: scheduler.cycle(c - 1).ok()?.touchdown[leg],
        end_s: scheduler.cycle(c).ok()?.liftoff[leg],
    })
}

/// The mean stance frequency `1/d` of the stances in `stances` at each time of `[from, to)`,
/// as pieces that start where a stance starts or ends.
fn pieces(stances: &[LegPhase], from_s: f64, to_s: f64) -> Vec<(f64, f64)> {
    let mut cuts: Vec<f64> = stances
        .iter()
        .flat_map(|p| [p.start_s, p.end_s])
        .filter(|&t| t > from_s && t < to_s)
        .collect();
    cuts.push(from_s);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    cuts.iter()
        .map(|&start| {
            let (n, sum) = stances
                .iter()
                .filter(|p| p.start_s <= start && start < p.end_s)
                .fold((0usize, 0.0), |(n, sum), p| {
                    (n + 1, sum + 1.0 / (p.end_s - p.start_s))
                });
            (start, if n == 0 { 0.0 } else { sum / n as f64 })
        })
        .collect()
}

/// The common stance rate of the legs on the ground through each switch of a schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct CommonStance {
    /// The cycles from which a new gait applies, in order.
    switch_cycles: Vec<i64>,
    /// Their windows as the schedule has them ([`CommonStance::refresh`]).
    windows: Vec<Window>,
}

impl CommonStance {
    /// For the switches of `scheduler` (every switch's cycle scheduled).
    pub fn new(scheduler: &Scheduler) -> Self {
        let switch_cycles = (scheduler.first_cycle() + 1..=scheduler.last_cycle())
            .filter(|&k| {
                scheduler.model_index(k).expect("scheduled")
                    != scheduler.model_index(k - 1).expect("scheduled")
            })
            .collect();
        let mut common = Self {
            switch_cycles,
            windows: Vec::new(),
        };
        common.refresh(scheduler);
        common
    }

    /// Takes the windows again from `scheduler` after feedback delayed its events (its later
    /// cycles change nothing: the windows' cycles are scheduled from the start).
    pub fn refresh(&mut self, scheduler: &Scheduler) {
        self.windows = self.windows(scheduler);
    }

    /// The windows as the schedule has them now; a window never begins before the one
    /// before it ends.
    fn windows(&self, scheduler: &Scheduler) -> Vec<Window> {
        let n = scheduler.n_legs();
        let mut windows: Vec<Window> = Vec::with_capacity(self.switch_cycles.len());
        for &k in &self.switch_cycles {
            let before = scheduler
                .cycle(k - 1)
                .expect("a switch's cycles are scheduled");
            let after = scheduler.cycle(k).expect("a switch's cycles are scheduled");
            let earliest = before
                .touchdown
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            let latest = after
                .liftoff
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max);
            let from_s = windows.last().map_or(earliest, |w| earliest.max(w.to_s));
            let to_s = latest.max(from_s);
            // the stances that can overlap the window: those ending with lift-offs k − 1 to k + 1
            let stances: Vec<LegPhase> = (k - 1..=k + 1)
                .flat_map(|c| (0..n).filter_map(move |leg| stance(scheduler, leg, c)))
                .collect();
            windows.push(Window {
                from_s,
                to_s,
                before_hz: stance_hz(scheduler.model_of(k - 1).expect("scheduled")),
                pieces: pieces(&stances, from_s, to_s),
                after_hz: stance_hz(scheduler.model_of(k).expect("scheduled")),
            });
        }
        windows
    }

    /// `∫_{t0}^{t1} ρ(s) ds`, `t0 ≤ t1`.
    fn turns(windows: &[Window], t0: f64, t1: f64) -> f64 {
        let mut total = 0.0;
        let mut from = t0;
        for w in windows {
            // the steady part before this window, at its rate before
            let steady_end = t1.min(w.from_s);
            if steady_end > from {
                total += w.before_hz * (steady_end - from);
            }
            total += w.inside(t0, t1);
            from = from.max(w.to_s);
        }
        if t1 > from {
            total += windows.last().map_or(0.0, |w| w.after_hz) * (t1 - from);
        }
        total
    }

    /// The common stance frequency at `s`.
    fn rate(windows: &[Window], s: f64) -> f64 {
        windows
            .iter()
            .find(|w| s < w.to_s)
            .unwrap_or_else(|| windows.last().expect("a switch"))
            .rate(s)
    }

    /// Replaces `out[leg]` (the generator's references for `phases` at `t_s`) where a leg's
    /// stance, or a stance next to its flight, overlaps a transition window.
    pub fn apply<R: ReferenceGenerator>(
        &self,
        scheduler: &Scheduler,
        generator: &R,
        phases: &[LegPhase],
        t_s: f64,
        out: &mut [Reference],
    ) {
        let windows = &self.windows;
        let overlaps = |p: &LegPhase| {
            windows
                .iter()
                .any(|w| p.start_s < w.to_s && p.end_s > w.from_s)
        };
        let excess = |leg: usize, stance: &LegPhase| {
            let (_, span) = Self::span(generator, leg, stance);
            span * (Self::turns(windows, stance.start_s, stance.end_s) - 1.0)
        };
        for (leg, (phase, r)) in phases.iter().zip(out.iter_mut()).enumerate() {
            match phase.kind {
                PhaseKind::Stance if overlaps(phase) => {
                    let (start, span) = Self::span(generator, leg, phase);
                    *r = Reference {
                        angle_rad: start - TOUCHDOWN_SHARE * excess(leg, phase)
                            + span * Self::turns(windows, phase.start_s, t_s),
                        rate_rad_s: span * Self::rate(windows, t_s),
                    };
                }
                PhaseKind::Flight => {
                    // the lift-off it starts from is late by `lead`, the touchdown it ends in
                    // early by `early`
                    let lead = stance(scheduler, leg, phase.cycle)
                        .filter(overlaps)
                        .map_or(0.0, |s| (1.0 - TOUCHDOWN_SHARE) * excess(leg, &s));
                    let early = stance(scheduler, leg, phase.cycle + 1)
                        .filter(overlaps)
                        .map_or(0.0, |s| TOUCHDOWN_SHARE * excess(leg, &s));
                    let progress = phase.progress(t_s);
                    r.angle_rad += lead * (1.0 - progress) - early * progress;
                    r.rate_rad_s -= (lead + early) / (phase.end_s - phase.start_s);
                }
                PhaseKind::Stance => {}
            }
        }
    }

    /// The generator's angle at the start of `stance` and the angle it turns through.
    fn span<R: ReferenceGenerator>(generator: &R, leg: usize, stance: &LegPhase) -> (f64, f64) {
        let start = generator.reference(leg, stance, stance.start_s).angle_rad;
        let end = generator.reference(leg, stance, stance.end_s).angle_rad;
        (start, end - start)
    }
}

#[cfg(test)]
mod tests {
    use gait::{EventAngles, LinearReference};
    use hexsim::N_LEGS;

    use crate::controller::tests::gait;
    use crate::controller::{Controller, GaitPlan};

    /// Tripod, tetrapod from 3 s, wave from 10 s (configs/gait-switching.toml's first two).
    fn controller(common_stance_rate: bool) -> Controller<LinearReference> {
        let plan = GaitPlan {
            switches: vec![(3.0, gait("tetrapod")), (10.0, gait("wave"))],
            common_stance_rate,
            ..GaitPlan::fixed(gait("tripod"))
        };
        Controller::new(
            plan,
            LinearReference::new(EventAngles::new(0.4, -0.4).unwrap()),
        )
    }

    /// The rates of the legs on the ground at `t` (by the schedule).
    fn stance_rates(c: &mut Controller<LinearReference>, t: f64) -> Vec<f64> {
        let refs = c.references(t);
        (0..N_LEGS)
            .filter(|&leg| c.scheduler().leg_phase(leg, t).unwrap().kind == gait::PhaseKind::Stance)
            .map(|leg| refs[leg].rate_rad_s)
            .collect()
    }

    #[test]
    fn the_legs_on_the_ground_share_one_rate_through_a_switch() {
        let (mut common, mut linear) = (controller(true), controller(false));
        let mut spread_linear: f64 = 0.0;
        for k in 0..2400 {
            let t = 0.01 * k as f64;
            let rates = stance_rates(&mut common, t);
            let (lo, hi) = rates
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
                    (a.min(r), b.max(r))
                });
            assert!(hi - lo < 1e-12, "t = {t}: stance rates {rates:?}");
            let rates = stance_rates(&mut linear, t);
            let (lo, hi) = rates
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
                    (a.min(r), b.max(r))
                });
            spread_linear = spread_linear.max(hi - lo);
        }
        // Eq. 2-72's stances in the same transitions do not (0.8 rad over 1.8 s and 2.6 s)
        assert!(spread_linear > 0.1, "{spread_linear}");
    }

    #[test]
    fn the_reference_is_continuous_and_the_generators_outside_the_transitions() {
        let (mut common, mut linear) = (controller(true), controller(false));
        let dt = 1e-4;
        let mut last = common.references(0.0);
        for k in 1..240_000 {
            let t = dt * k as f64;
            let refs = common.references(t);
            for leg in 0..N_LEGS {
                // a step of at most the flight's rate (9.1 rad/s), with room for the rate's
                // own steps at events
                let step = (refs[leg].angle_rad - last[leg].angle_rad).abs();
                assert!(step < 12.0 * dt, "t = {t}, leg {}: step {step}", leg + 1);
            }
            last = refs;
        }
        // before the first transition's flights (the window opens at the tripod's touchdowns
        // of 2.2 s, so the stances from 1.4 s to 2.4 s and the flights into them from 0.8 s
        // are in it) and long after the last every reference is Eq. 2-72's
        for t in [0.0, 0.5, 0.79, 40.0, 47.3] {
            assert_eq!(common.references(t), linear.references(t), "t = {t}");
        }
        // in the transition they differ
        assert_ne!(common.references(4.5), linear.references(4.5));
    }
}
