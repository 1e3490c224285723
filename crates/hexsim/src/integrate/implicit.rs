//! The fixed-step linearly-implicit Euler scheme (module docs of `integrate`): one step, and
//! the step split at a tip's ground crossing.

use super::*;

/// Shortest sub-step an event may split off (s); a crossing closer than this starts the
/// contact at once.
pub(super) const MIN_SUBSTEP_S: f64 = 1e-7;

/// Sub-steps after which a step finishes without looking for more touchdowns (a guard:
/// six touchdowns and the impact refinement need far fewer).
pub(super) const MAX_SUBSTEPS: u32 = 32;

/// A tip in contact moving faster than this (m/s) is an impact: the step is split into
/// [`IMPACT_REFINEMENT`] sub-steps while it lasts.
pub(super) const IMPACT_SPEED_M_S: f64 = 0.01;
pub(super) const IMPACT_REFINEMENT: u32 = 3;

/// Whether a tip in contact moves fast enough to call for shorter sub-steps.
pub(super) fn impacting(e: &StateEval, anchors: &[Option<f64>; N_LEGS]) -> bool {
    e.kin
        .iter()
        .zip(anchors)
        .any(|(k, a)| a.is_some() && k.tip_vel.norm_squared() > IMPACT_SPEED_M_S * IMPACT_SPEED_M_S)
}

/// One linearly-implicit Euler step of length `h` from `state` (module docs): the new
/// coordinates and velocities.
pub(super) fn implicit_step(
    model: &Model,
    state: &SimState,
    e: &StateEval,
    h: f64,
) -> Result<(Vec9, Vec9), SimError> {
    let l = model.params().legs.length_m;
    // M with the implicit terms, copied leg by leg (a copy of the whole matrix at once is a
    // library call that costs twice as much)
    let mut lhs = Arrowhead {
        a: e.mass.a,
        b: [Vector3::zeros(); N_LEGS],
        d: [0.0; N_LEGS],
    };
    let mut stiff = Vec9::zeros(); // K v + ∂f/∂t
    for i in 0..N_LEGS {
        let d = &e.drives[i];
        lhs.b[i] = e.mass.b[i];
        lhs.d[i] = e.mass.d[i] - (h * d.damping + h * h * d.stiffness);
        stiff[phi(i)] += d.stiffness * (state.v[phi(i)] - e.refs[i].rate_rad_s);
        if state.anchors[i].is_some() {
            let k = &e.kin[i];
            let w = h * e.contact_d[i] + h * h * e.contact_k[i];
            lhs.add_point(i, k.beta_jacobian(l), k.leg_jacobian(l), w);
            let kv = -e.contact_k[i].component_mul(&k.tip_vel);
            add_point_force(&mut stiff, i, k, l, kv);
        }
    }
    let rhs = h * e.force + h * h * stiff;
    let dv = lhs.solve(&rhs).ok_or(SimError::Singular { t_s: state.t })?;
    let v = state.v + dv;
    Ok((state.q + h * v, v))
}

impl Scene<'_> {
    pub(super) fn implicit_with_events(
        &self,
        state: &mut SimState,
        dt: f64,
        refs: &mut impl FnMut(f64, &mut [LegRef; N_LEGS]),
        e: &mut StateEval,
    ) -> Result<StepReport, SimError> {
        let mut held = [None; N_LEGS];
        self.eval(state, refs, e, &held);
        let mut report = self.report(state, e, dt);
        let end = state.t + dt;
        let mut remaining = dt;
        let enabled = self.model.params().contact.enabled;
        let l = self.model.params().legs.length_m;
        loop {
            report.substeps += 1;
            let h = if impacting(e, &state.anchors) {
                remaining.min(dt / IMPACT_REFINEMENT as f64)
            } else {
                remaining
            };
            let (q1, v1) = implicit_step(self.model, state, e, h)?;
            // The earliest new touchdown within the step, as a fraction of it.
            let mut earliest: Option<(usize, f64)> = None;
            if enabled && report.substeps < MAX_SUBSTEPS {
                for i in (0..N_LEGS).filter(|&i| state.anchors[i].is_none()) {
                    let k = &e.kin[i];
                    let g0 = self.gap(k);
                    // The tip at the end of the step, to first order in h: exact enough to
                    // find the crossing, which is then located by interpolation.
                    let vel = Vector2::new(v1[X], v1[Z])
                        + k.beta_jacobian(l) * v1[BETA]
                        + k.leg_jacobian(l) * v1[phi(i)];
                    let tip = k.tip + h * vel;
                    let g1 = tip.y - self.terrain.height(tip.x);
                    if g0 > 0.0 && g1 <= 0.0 {
                        let s = g0 / (g0 - g1);
                        if earliest.is_none_or(|(_, best)| s < best) {
                            earliest = Some((i, s));
                        }
                    }
                }
            }
            match earliest {
                None => {
                    (state.q, state.v) = (q1, v1);
                    state.t += h;
                    remaining -= h;
                }
                Some((leg, s)) => {
                    let sub = s * h;
                    if sub >= MIN_SUBSTEP_S {
                        (state.q, state.v) = implicit_step(self.model, state, e, sub)?;
                        state.t += sub;
                        remaining -= sub;
                    }
                    held[leg] = Some(true);
                }
            }
            if remaining <= MIN_SUBSTEP_S {
                state.t = end;
                return Ok(report);
            }
            self.eval(state, refs, e, &held);
        }
    }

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
