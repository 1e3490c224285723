//! The fixed-step linearly-implicit Euler scheme (module docs of `integrate`): the step split
//! at a tip's ground crossing and the other events.

use super::audit::StepReport;
use super::check::SimError;
use super::evaluation::StateEval;
use super::implicit::IMPACT_REFINEMENT;
use super::implicit::MAX_SUBSTEPS;
use super::implicit::MIN_SUBSTEP_S;
use super::implicit::impacting;
use super::implicit::implicit_step;
use super::scene::Scene;
use crate::drive::LegRef;
use crate::model::N_LEGS;
use crate::state::BETA;
use crate::state::SimState;
use crate::state::X;
use crate::state::Z;
use crate::state::phi;
use nalgebra::Vector2;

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
}
