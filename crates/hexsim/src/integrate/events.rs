//! Event location for the adaptive scheme: which events may happen within a step
//! (touchdown, lift-off, normal-force and slip switches, the body's touch) and where.

use super::check::SimError;
use super::contact::raw_normal_force;
use super::contact::tangential_force;
use super::evaluation::StateEval;
use super::implicit::implicit_step;
use super::scene::Scene;
use crate::kinematics::LegKinematics;
use crate::kinematics::body_corners;
use crate::model::N_LEGS;
use crate::state::BETA;
use crate::state::SimState;
use crate::state::Vec9;
use crate::state::X;
use crate::state::Z;
use crate::state::phi;
use nalgebra::Vector2;

/// An event located within a step: where a tip touches down or lifts off, its normal force
/// or its slip switches, or the body first reaches the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Event {
    Touchdown(usize),
    LiftOff(usize),
    /// A touching tip's normal force switches off (`on` at the start) or on.
    Normal {
        leg: usize,
        on: bool,
    },
    /// A touching tip starts to slide at the friction limit (`sticking` at the start) or
    /// sticks again.
    Slip {
        leg: usize,
        sticking: bool,
    },
    Body,
}

/// An event located within a step: the event, the step length that ends just past it, and
/// the linearly-implicit Euler step's end `(q, q̇)` there.
pub(super) struct Located {
    pub(super) event: Event,
    pub(super) h: f64,
    pub(super) end: (Vec9, Vec9),
}

/// A normal-force switch or body touch predicted within this time (s) is taken as now.
pub(super) const NORMAL_EVENT_RESOLUTION_S: f64 = 5e-5;
/// An event predicted within this time (s) happens at once: a touching tip starts its
/// contact now (its damping force acts at once), a lifting one lets go now.
pub(super) const EVENT_RESOLUTION_S: f64 = 5e-6;
/// Added to the reach of a free tip in [`Scene::stays_free`] (m): far more than the rounding
/// of its kinematics.
pub(super) const REACH_MARGIN_M: f64 = 1e-9;
/// Added to the bound on a touching tip's speed in [`Scene::keeps_contact`] (m/s): far more
/// than the rounding of its kinematics.
pub(super) const SPEED_MARGIN_M_S: f64 = 1e-9;
/// Events that can be pending at once: three per touching leg and the body.
pub(super) const MAX_PENDING: usize = 3 * N_LEGS + 1;
/// Event locations per step (a guard against a loop; a step needs a few). A step that used
/// them up is an error, never a silently missed contact.
pub(super) const MAX_EVENT_SPLITS: u32 = 64;
/// Root-finding iterations per event location (a guard; it needs about five).
pub(super) const MAX_EVENT_ITERATIONS: u32 = 30;

impl Scene<'_> {
    /// Whether free leg `i`, with kinematics `k0` at the step's start `q0`, surely stays
    /// above the ground at the step's end `q1`: its tip moves at most
    /// `‖Δ(x, z)‖₁ + |p_i| |Δβ| + l |Δθ_i|` (a rotation moves a point by at most its radius
    /// times the angle), and the ground within that reach stays below it. The event search
    /// then needs no kinematics of the leg at the end (the same events, at less cost).
    pub(super) fn stays_free(&self, k0: &LegKinematics, i: usize, q0: &Vec9, q1: &Vec9) -> bool {
        let legs = &self.model.params().legs;
        let d_beta = (q1[BETA] - q0[BETA]).abs();
        let d_theta = (q1[BETA] - q1[phi(i)] - k0.theta).abs();
        let reach = (q1[X] - q0[X]).abs()
            + (q1[Z] - q0[Z]).abs()
            + legs.hinge_offsets_m[i].abs() * d_beta
            + legs.length_m * d_theta
            + REACH_MARGIN_M;
        k0.tip.y - reach
            > self
                .terrain
                .height_range(k0.tip.x - reach, k0.tip.x + reach)
                .1
    }

    /// Whether touching leg `i`, anchored at `x0`, surely neither lifts off nor switches
    /// its normal force or (with a friction limit) its slip (Eq. 2-36, 2-38) between the
    /// evaluation `e` at the step's start and the step's end `(q1, v1)` (`(sin β, cos β)` =
    /// `pitch1`), without the leg's kinematics at the end. The hinge there is exact; the leg's
    /// direction `d(θ₁)` is `d(θ₀) + d'(θ₀) Δθ` within `Δθ²/2` in each component (Taylor: sine
    /// and cosine have second derivatives of at most one), and so is `d'(θ₁)` (`d'' = −d`):
    /// the tip's position is known within `l Δθ²/2` and its velocity within `l |θ̇₁| Δθ²/2`,
    /// and the gap and the contact forces follow in intervals.
    pub(super) fn keeps_contact(
        &self,
        e: &StateEval,
        i: usize,
        x0: f64,
        (q1, v1, (sb, cb)): (&Vec9, &Vec9, (f64, f64)),
    ) -> bool {
        let p = self.model.params();
        let (k0, c) = (&e.kin[i], &p.contact);
        let (l, offset) = (p.legs.length_m, p.legs.hinge_offsets_m[i]);
        let theta_dot = v1[BETA] - v1[phi(i)];
        let d_theta = q1[BETA] - q1[phi(i)] - k0.theta;
        let remainder = 0.5 * l * d_theta * d_theta;
        let dir = k0.dir + k0.dir_perp * d_theta;
        let dir_perp = k0.dir_perp - k0.dir * d_theta;
        let tip = Vector2::new(q1[X] + offset * cb, q1[Z] + offset * sb) + l * dir;
        let reach = remainder + REACH_MARGIN_M;
        let speed_reach = remainder * theta_dot.abs() + SPEED_MARGIN_M_S;
        let (low, high) = self.terrain.height_range(tip.x - reach, tip.x + reach);
        let gap = (tip.y - reach - high, tip.y + reach - low);
        if gap.1 >= c.release_gap_m {
            return false;
        }
        // the forces fall with the gap (the tip's x) and the tip's speed
        let vz = v1[Z] + offset * cb * v1[BETA] + l * dir_perp.y * theta_dot;
        let fz = (
            raw_normal_force(c, gap.1, vz + speed_reach),
            raw_normal_force(c, gap.0, vz - speed_reach),
        );
        let normal_kept = if e.contact_k[i].y > 0.0 {
            fz.0 > 0.0
        } else {
            fz.1 < 0.0
        };
        let (true, Some(mu)) = (normal_kept, c.friction) else {
            return normal_kept;
        };
        let vx = v1[X] - offset * sb * v1[BETA] + l * dir_perp.x * theta_dot;
        let fx = (
            tangential_force(c, tip.x + reach, vx + speed_reach, x0),
            tangential_force(c, tip.x - reach, vx - speed_reach, x0),
        );
        let largest = fx.0.abs().max(fx.1.abs());
        let least = if fx.0 <= 0.0 && 0.0 <= fx.1 {
            0.0
        } else {
            fx.0.abs().min(fx.1.abs())
        };
        if e.contact_k[i].x > 0.0 {
            mu * fz.0.max(0.0) - largest > 0.0
        } else {
            mu * fz.1.max(0.0) - least < 0.0
        }
    }

    /// Leg `i`'s kinematics at `(q, v)` with `(sin β, cos β)` = `pitch`, kept in `cache`
    /// (the event search asks for a leg up to three times).
    pub(super) fn leg_at(
        &self,
        (q, v, pitch): (&Vec9, &Vec9, (f64, f64)),
        cache: &mut [Option<LegKinematics>; N_LEGS],
        i: usize,
    ) -> LegKinematics {
        *cache[i].get_or_insert_with(|| LegKinematics::with_pitch(self.model, q, v, i, pitch))
    }

    /// The body's clearance at `q` with `(sin β, cos β)` = `pitch`.
    pub(super) fn body_at(&self, q: &Vec9, pitch: (f64, f64)) -> f64 {
        self.terrain
            .body_clearance(&body_corners(self.model, q, pitch))
    }

    /// The events that can happen next from `state` (kinematics in `e`): a free tip's
    /// touchdown, a touching tip's lift-off, normal-force switch and (with friction) slip
    /// switch, the body reaching the ground.
    pub(super) fn pending_events(
        &self,
        state: &SimState,
        e: &StateEval,
    ) -> ([Event; MAX_PENDING], usize) {
        let c = &self.model.params().contact;
        let mut out = [Event::Body; MAX_PENDING];
        let mut n = 0;
        let mut push = |event| {
            out[n] = event;
            n += 1;
        };
        for (i, anchor) in state.anchors.iter().enumerate().filter(|_| c.enabled) {
            if anchor.is_none() {
                push(Event::Touchdown(i));
                continue;
            }
            push(Event::LiftOff(i));
            push(Event::Normal {
                leg: i,
                on: e.contact_k[i].y > 0.0,
            });
            if c.friction.is_some() {
                push(Event::Slip {
                    leg: i,
                    sticking: e.contact_k[i].x > 0.0,
                });
            }
        }
        push(Event::Body);
        (out, n)
    }

    /// Locates the earliest event within the linearly-implicit Euler step of length `h` from
    /// `state` (forces in `e`) to `(q1, v1)`: `None` if none happens before its last
    /// [`EVENT_RESOLUTION_S`], else
    /// the event, a step length that ends at most [`EVENT_RESOLUTION_S`] past it, found
    /// by the Illinois variant of regula falsi on the step length, and the Euler step's end
    /// there. The steps are Euler
    /// steps, which end where the accepted step ends to the order of the error tolerance.
    pub(super) fn locate_event(
        &self,
        state: &SimState,
        e: &StateEval,
        (h, q1, v1): (f64, &Vec9, &Vec9),
        body0: f64,
    ) -> Result<Option<Located>, SimError> {
        let mut earliest: Option<(Event, f64, f64, f64)> = None;
        let pitch1 = libm::sincos(q1[BETA]);
        let mut end_kin = [None; N_LEGS];
        let mut settled = [None; N_LEGS];
        let mut end = |i| self.leg_at((q1, v1, pitch1), &mut end_kin, i);
        let body1 = self.body_at(q1, pitch1);
        let (pending, n) = self.pending_events(state, e);
        for &event in &pending[..n] {
            let c0 = self.crossing(event, &state.anchors, &mut |i| e.kin[i], || body0);
            if c0 <= 0.0 {
                continue;
            }
            let unchanged = match event {
                Event::Touchdown(i) => self.stays_free(&e.kin[i], i, &state.q, q1),
                Event::LiftOff(i) | Event::Normal { leg: i, .. } | Event::Slip { leg: i, .. } => {
                    *settled[i].get_or_insert_with(|| {
                        let x0 = state.anchors[i].unwrap_or(e.kin[i].tip.x);
                        self.keeps_contact(e, i, x0, (q1, v1, pitch1))
                    })
                }
                Event::Body => false,
            };
            if unchanged {
                continue;
            }
            let c1 = self.crossing(event, &state.anchors, &mut end, || body1);
            if c1 <= 0.0 {
                let s = c0 / (c0 - c1);
                // A normal force that fades out approaches zero only asymptotically (Zeno):
                // within a coarser resolution it counts as switched, and the step takes it
                // as a switch of regime; so does the body's touch, which only is recorded.
                let passive = matches!(
                    event,
                    Event::Normal { .. } | Event::Slip { .. } | Event::Body
                );
                if passive && s * h < NORMAL_EVENT_RESOLUTION_S {
                    continue;
                }
                if earliest.is_none_or(|(_, best, _, _)| s < best) {
                    earliest = Some((event, s, c0, c1));
                }
            }
        }
        let Some((event, s, c0, c1)) = earliest else {
            return Ok(None);
        };
        if (1.0 - s) * h <= EVENT_RESOLUTION_S {
            return Ok(None);
        }
        // bracket [a, b]: the event has not happened at a, has at b
        let (mut a, mut ca, mut b, mut cb) = (0.0, c0, h, c1);
        let mut at_b = (*q1, *v1);
        let mut side = 0i8;
        for _ in 0..MAX_EVENT_ITERATIONS {
            if b - a <= EVENT_RESOLUTION_S {
                break;
            }
            let m = (a + (b - a) * ca / (ca - cb))
                .clamp(a + 0.25 * EVENT_RESOLUTION_S, b - 0.25 * EVENT_RESOLUTION_S);
            let (qm, vm) = implicit_step(self.model, state, e, m)?;
            // only the event's leg, or the body, at the trial point
            let pitch = libm::sincos(qm[BETA]);
            let mut kin = [None; N_LEGS];
            let cm = self.crossing(
                event,
                &state.anchors,
                &mut |i| self.leg_at((&qm, &vm, pitch), &mut kin, i),
                || self.body_at(&qm, pitch),
            );
            if cm <= 0.0 {
                (b, cb, at_b) = (m, cm, (qm, vm));
                if side == -1 {
                    ca *= 0.5;
                }
                side = -1;
            } else {
                (a, ca) = (m, cm);
                if side == 1 {
                    cb *= 0.5;
                }
                side = 1;
            }
        }
        Ok(Some(Located {
            event,
            h: b,
            end: at_b,
        }))
    }
}

impl Scene<'_> {
    /// The value whose sign change is `event` at a point of the step: positive before the
    /// event, zero or negative from it on. `kin(i)` gives leg `i`'s kinematics there and
    /// `body()` the body's clearance; only the one the event needs is asked for.
    #[inline(always)]
    pub(super) fn crossing(
        &self,
        event: Event,
        anchors: &[Option<f64>; N_LEGS],
        kin: &mut impl FnMut(usize) -> LegKinematics,
        body: impl FnOnce() -> f64,
    ) -> f64 {
        match event {
            Event::Touchdown(i) => self.gap(&kin(i)),
            Event::LiftOff(i) => self.model.params().contact.release_gap_m - self.gap(&kin(i)),
            Event::Normal { leg, on } => {
                let f = self.raw_normal_force(&kin(leg));
                if on { f } else { -f }
            }
            Event::Slip { leg, sticking } => {
                let k = kin(leg);
                let margin = self.friction_margin(&k, anchors[leg].unwrap_or(k.tip.x));
                if sticking { margin } else { -margin }
            }
            Event::Body => body(),
        }
    }
}
