//! Classical RK4, the reference scheme: a step of any ODE, and the robot's step with the same
//! contact law as the other schemes.

use super::audit::StepReport;
use super::check::SimError;
use super::evaluation::StateEval;
use super::evaluation::evaluate_into;
use super::scene::Scene;
use crate::drive::LegRef;
use crate::kinematics::legs_into;
use crate::model::N_LEGS;
use crate::state::NQ;
use crate::state::SimState;
use crate::state::Vec9;
use nalgebra::SVector;

/// One classical RK4 step of `ẋ = f(t, x)` for any dimension, `k1 = f(t, x)` given (the
/// caller has it from the step's start).
pub(super) fn rk4_step<const N: usize>(
    mut f: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    (t, x, k1): (f64, &SVector<f64, N>, SVector<f64, N>),
    h: f64,
) -> SVector<f64, N> {
    let k2 = f(t + h / 2.0, &(x + h / 2.0 * k1));
    let k3 = f(t + h / 2.0, &(x + h / 2.0 * k2));
    let k4 = f(t + h, &(x + h * k3));
    x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
}

impl Scene<'_> {
    pub(super) fn rk4(
        &self,
        state: &mut SimState,
        dt: f64,
        refs: &mut impl FnMut(f64, &mut [LegRef; N_LEGS]),
        e: &mut StateEval,
    ) -> Result<StepReport, SimError> {
        self.eval(state, refs, e, &[None; N_LEGS]);
        let mut report = self.report(state, e, dt);
        report.substeps = 1;
        let mut x = SVector::<f64, { 2 * NQ }>::zeros();
        x.fixed_rows_mut::<NQ>(0).copy_from(&state.q);
        x.fixed_rows_mut::<NQ>(NQ).copy_from(&state.v);
        let anchors = state.anchors;
        let mut singular = false;
        let mut derivative = |v: &Vec9, e: &StateEval| {
            let a = e.mass.solve(&e.force).unwrap_or_else(|| {
                singular = true;
                Vec9::zeros()
            });
            let mut dx = SVector::<f64, { 2 * NQ }>::zeros();
            dx.fixed_rows_mut::<NQ>(0).copy_from(v);
            dx.fixed_rows_mut::<NQ>(NQ).copy_from(&a);
            dx
        };
        // the first stage is the evaluation at the step's start, which `eval` made
        let k1 = derivative(&state.v, e);
        let next = rk4_step(
            |t, x| {
                let q: Vec9 = x.fixed_rows::<NQ>(0).into_owned();
                let v: Vec9 = x.fixed_rows::<NQ>(NQ).into_owned();
                e.pitch = legs_into(self.model, &q, &v, &mut e.kin);
                refs(t, &mut e.refs);
                evaluate_into(self.model, self.terrain, e, &q, &v, &anchors);
                derivative(&v, e)
            },
            (state.t, &x, k1),
            dt,
        );
        if singular {
            return Err(SimError::Singular { t_s: state.t });
        }
        state.q = next.fixed_rows::<NQ>(0).into_owned();
        state.v = next.fixed_rows::<NQ>(NQ).into_owned();
        state.t += dt;
        Ok(report)
    }
}
