//! The adaptive scheme's controller (module docs of `integrate`, docs/simulator.md): Euler
//! paths of one, two and three sub-steps, the extrapolation, the error norm and the step size.

use super::audit::StepReport;
use super::check::SimError;
use super::evaluation::StateEval;
use super::evaluation::evaluate_into;
use super::evaluation::regime;
use super::events::EVENT_RESOLUTION_S;
use super::events::Event;
use super::events::Located;
use super::events::MAX_EVENT_SPLITS;
use super::implicit::implicit_step;
use super::scene::Scene;
use super::settings::Levels;
use super::settings::MIN_ADAPTIVE_DT_S;
use super::settings::Tolerance;
use super::settings::VELOCITY_ERROR_SCALE_S;
use crate::drive::LegRef;
use crate::kinematics::legs_into;
use crate::model::N_LEGS;
use crate::state::SimState;
use crate::state::Vec9;
use crate::state::phi;

/// The adaptive scheme's error norm: the largest coordinate difference (m, rad) or
/// velocity difference times [`VELOCITY_ERROR_SCALE_S`].
pub(super) fn error_norm(dq: &Vec9, dv: &Vec9) -> f64 {
    dq.amax().max(dv.amax() * VELOCITY_ERROR_SCALE_S)
}

/// The factor on the step after an error estimate `err` (in tolerances): the two-level
/// estimate (Euler's local error) grows as h², hence the square root; the three-level one as
/// h³, hence the cube root.
pub(super) fn growth(err: f64, levels: Levels) -> f64 {
    if err > 0.0 {
        let root = match levels {
            Levels::Two => err.sqrt(),
            Levels::Three => err.cbrt(),
        };
        (0.9 / root).clamp(0.2, 4.0)
    } else {
        4.0
    }
}

/// An Euler path across a step: its end, the velocities at its inner points (where a
/// sub-step starts, after the first), and whether every inner point is in the step start's
/// regime.
pub(super) struct Path<const N: usize> {
    pub(super) end: (Vec9, Vec9),
    pub(super) inner_v: [Vec9; N],
    pub(super) same_regime: bool,
}

/// Attempts per step before the shortest one is accepted (a guard).
pub(super) const MAX_ATTEMPTS: u32 = 64;

impl Scene<'_> {
    /// `N + 1` linearly-implicit Euler steps across `h` from `state` (forces in `e`), each
    /// sub-step linearized at its start; `inner` receives the evaluations at the inner points.
    #[inline(always)]
    pub(super) fn euler_path<const N: usize>(
        &self,
        (state, e, h): (&SimState, &StateEval, f64),
        inner: &mut [StateEval; N],
        refs: &mut impl FnMut(f64, &mut [LegRef; N_LEGS]),
    ) -> Result<Path<N>, SimError> {
        let sub = h / (N + 1) as f64;
        let (mut q, mut v) = implicit_step(self.model, state, e, sub)?;
        let mut inner_v = [Vec9::zeros(); N];
        let start = regime(e);
        let mut same_regime = true;
        for (k, ev) in inner.iter_mut().enumerate() {
            let point = SimState {
                t: state.t + (k + 1) as f64 * sub,
                q,
                v,
                anchors: state.anchors,
                next_dt_s: None,
            };
            ev.pitch = legs_into(self.model, &q, &v, &mut ev.kin);
            refs(point.t, &mut ev.refs);
            evaluate_into(self.model, self.terrain, ev, &q, &v, &state.anchors);
            inner_v[k] = v;
            same_regime &= regime(ev) == start;
            (q, v) = implicit_step(self.model, &point, ev, sub)?;
        }
        Ok(Path {
            end: (q, v),
            inner_v,
            same_regime,
        })
    }

    /// The sums over a path's inner points (their evaluations `inner`) of the electrical
    /// power and of the power of the non-conservative forces (W): what the step's energy
    /// needs, computed only for the step that is accepted.
    pub(super) fn path_powers<const N: usize>(
        &self,
        anchors: &[Option<f64>; N_LEGS],
        inner: &[StateEval; N],
        path: &Path<N>,
    ) -> (f64, f64) {
        inner
            .iter()
            .zip(&path.inner_v)
            .fold((0.0, 0.0), |(p, w), (ev, v)| {
                let electrical = self.model.params().electronics_power_w
                    + (0..N_LEGS)
                        .map(|i| ev.drives[i].power_w(self.model, v[phi(i)]))
                        .sum::<f64>();
                (p + electrical, w + self.energy_flows(anchors, v, ev).1)
            })
    }

    /// The end of an accepted step of length `h` from `state` (whose start `report` has),
    /// its mean power and its external work: the extrapolation of the halves (second order)
    /// or of the thirds (third order), whose energy is the same combination of the paths'
    /// rules; where a contact's normal force, its slip or a drive's voltage limit switched
    /// within the step, the paths were linearized in different regimes and their
    /// extrapolation can create energy (a standing robot hovers): the finest path stands,
    /// with its energy.
    #[allow(clippy::type_complexity)] // the paths' ends and extrapolations, as computed
    fn accepted_end(
        &self,
        (state, report, h): (&SimState, &StepReport, f64),
        (mid, thirds_at): (&[StateEval; 1], &[StateEval; 2]),
        (halves, thirds): (&Path<1>, Option<&Path<2>>),
        ((q2, v2), (q22, v22), third_order): (
            (Vec9, Vec9),
            (Vec9, Vec9),
            Option<(Vec9, Vec9, Vec9, Vec9)>,
        ),
    ) -> ((Vec9, Vec9), f64, f64) {
        let smooth = halves.same_regime && thirds.is_none_or(|t| t.same_regime);
        let (p0, w0) = (report.power_w, report.external_power_w);
        let halves_powers = || self.path_powers(&state.anchors, mid, halves);
        match (thirds, third_order, smooth) {
            // Richardson extrapolation, second order; its energy is the midpoint rule
            (None, _, true) => {
                let (p, w) = halves_powers();
                ((q22, v22), p, h * w)
            }
            (None, _, false) => {
                let (p, w) = halves_powers();
                ((q2, v2), 0.5 * (p0 + p), 0.5 * h * (w0 + w))
            }
            // third order, and its energy the same combination of the paths' rules
            (Some(t), Some((_, _, q33, v33)), true) => {
                let (p2, w2) = halves_powers();
                let (p3, w3) = self.path_powers(&state.anchors, thirds_at, t);
                ((q33, v33), 1.5 * p3 - 2.0 * p2, h * (1.5 * w3 - 2.0 * w2))
            }
            (Some(t), _, _) => {
                let (p3, w3) = self.path_powers(&state.anchors, thirds_at, t);
                (t.end, (p0 + p3) / 3.0, h / 3.0 * (w0 + w3))
            }
        }
    }

    /// One step of the adaptive scheme (module docs): from `state` towards `t_end`, at most
    /// `tol.max_dt_s` long, shortened to end just past the earliest event and until the
    /// error estimate is within the tolerance.
    pub(super) fn adaptive(
        &self,
        state: &mut SimState,
        t_end: f64,
        tol: Tolerance,
        refs: &mut impl FnMut(f64, &mut [LegRef; N_LEGS]),
        e: &mut StateEval,
        (mid, thirds_at): (&mut [StateEval; 1], &mut [StateEval; 2]),
    ) -> Result<StepReport, SimError> {
        let mut held = [None; N_LEGS];
        self.eval(state, refs, e, &held);
        let mut report = self.report(state, e, 0.0);
        let remaining = t_end - state.t;
        // `h_err` is the step the error control allows; `h` may be shorter, to end at an
        // event or at `t_end`.
        let mut h_err = state.next_dt_s.unwrap_or(tol.max_dt_s).min(tol.max_dt_s);
        let mut h = h_err.min(remaining);
        let (mut attempts, mut splits) = (0, 0);
        loop {
            attempts += 1;
            let (mut q1, mut v1) = implicit_step(self.model, state, e, h)?;
            if let Some(Located { event, h: at, end }) =
                self.locate_event(state, e, (h, &q1, &v1), report.body_clearance_m)?
            {
                splits += 1;
                if splits > MAX_EVENT_SPLITS {
                    return Err(SimError::BlowUp {
                        t_s: state.t,
                        reason: format!(
                            "{MAX_EVENT_SPLITS} events located in one step without end ({event:?} the last)"
                        ),
                        state: Box::new(state.clone()),
                    });
                }
                if at > EVENT_RESOLUTION_S {
                    h = at;
                    (q1, v1) = end;
                } else {
                    // The event is (all but) now: a tip changes contact at once.
                    let leg = match event {
                        Event::Touchdown(i) => Some((i, true)),
                        Event::LiftOff(i) => Some((i, false)),
                        Event::Normal { .. } | Event::Slip { .. } | Event::Body => None,
                    };
                    // (once per leg and step: a second flip would undo the first)
                    if let Some((i, contact)) = leg
                        && held[i].is_none()
                    {
                        held[i] = Some(contact);
                        self.eval(state, refs, e, &held);
                        continue;
                    }
                }
            }
            let halves = self.euler_path((state, e, h), mid, refs)?;
            let (q2, v2) = halves.end;
            let thirds = match tol.levels {
                Levels::Two => None,
                Levels::Three => Some(self.euler_path((state, e, h), thirds_at, refs)?),
            };
            // the second-order values: the halves' extrapolation, and the thirds'
            let (q22, v22) = (2.0 * q2 - q1, 2.0 * v2 - v1);
            let third_order = thirds.as_ref().map(|t| {
                let (q3, v3) = t.end;
                let (q32, v32) = (3.0 * q3 - 2.0 * q2, 3.0 * v3 - 2.0 * v2);
                (q32, v32, q32 + 0.5 * (q32 - q22), v32 + 0.5 * (v32 - v22))
            });
            let err = match third_order {
                None => error_norm(&(q2 - q1), &(v2 - v1)),
                Some((q32, v32, q33, v33)) => error_norm(&(q33 - q32), &(v33 - v32)),
            } / tol.tolerance;
            if err <= 1.0 || h <= MIN_ADAPTIVE_DT_S || attempts >= MAX_ATTEMPTS {
                let (end, power_w, work_j) = self.accepted_end(
                    (state, &report, h),
                    (mid, thirds_at),
                    (&halves, thirds.as_ref()),
                    ((q2, v2), (q22, v22), third_order),
                );
                (state.q, state.v) = end;
                report.power_w = power_w;
                report.external_work_j = Some(work_j);
                state.t += h;
                // a step cut short by an event or `t_end` says little about the next one
                let next = (h * growth(err, tol.levels)).max(if h < h_err { h_err } else { 0.0 });
                state.next_dt_s = Some(next.clamp(MIN_ADAPTIVE_DT_S, tol.max_dt_s));
                report.dt_s = h;
                report.substeps = attempts;
                return Ok(report);
            }
            h_err = (h * growth(err, tol.levels)).max(MIN_ADAPTIVE_DT_S);
            h = h_err;
        }
    }
}
