//! Time integration (thesis Section 4-3 asks for a simulator; the scheme is gaitlab's): an
//! adaptive linearly-implicit scheme with events (the default), the fixed-step
//! linearly-implicit Euler step it grew from, and classical RK4 as the reference.
//!
//! **Why implicit.** The ground contact (K = 1.5e5 N/m, D = 2200 N s/m at a leg tip) and the
//! PD's speed damping (`n K_t/R · K_d ≈ 7.6 N m s/rad` on a leg of inertia ≈ 1.8e-3 kg m²) give
//! modes near −1e4 1/s: explicit RK4 needs steps under about 0.1 ms. The stiff forces are
//! linear in the tip's position and velocity and in the leg speed, so the step linearizes
//! them and solves for the velocity change:
//!
//! `(M − h D − h² K) Δv = h f(t, q, v) + h² (K v + ∂f/∂t)`,  `v⁺ = v + Δv`,  `q⁺ = q + h v⁺`,
//!
//! with `D = ∂f/∂q̇` and `K = ∂f/∂q` of the contact spring-dampers (`−J_tipᵀ diag(·) J_tip`, by
//! leg) and of the drives (diagonal in φ), and `∂f/∂t` from the moving PD reference. Each
//! term couples only `x, z, β, φ_i` of one leg, so `M − hD − h²K` is an [`Arrowhead`] and the
//! solve costs a 3 × 3 factorization. The velocity-product and gravity forces stay explicit.
//!
//! **The adaptive scheme** ([`Integrator::Adaptive`], docs/simulator.md). Each step of
//! length `h` is taken once whole and once as two halves (the second half linearized at the
//! middle); their difference estimates the local error, and the step is accepted when it is
//! within the tolerance, else retried shorter (`h` follows the error's square root). An
//! accepted step keeps the Richardson extrapolation `2 y_{h/2} − y_h`, which is second order,
//! and whose electrical energy and external work are the midpoint rule. Where a contact's
//! normal force or a drive's voltage limit switched between the start and the middle, the
//! two paths were linearized in different regimes and the halves are kept instead. With a
//! friction limit the step is also taken as three thirds (the Euler sequence 1, 2, 3): the
//! third-order extrapolation is kept, the step controlled by the second-order value's error
//! (`h` follows its cube root), and across a switch the thirds are kept. Events are located in
//! time before the step is taken: a free tip's touchdown, a touching tip's lift-off, the
//! switch of a contact's normal force, and the body's first touch of the ground; the step is
//! shortened (regula falsi, Illinois variant, on the step length) to end within 5 µs past
//! the earliest. The search needs the legs' kinematics at the step's end only where an event
//! can happen: a free tip that cannot reach the ground within the step (a bound on how far
//! its tip moves, `Scene::stays_free`) is skipped, and so is a touching tip whose gap and
//! forces at the end, bounded by a Taylor expansion of its direction, cannot switch
//! (`Scene::keeps_contact`). The step size is proposed in the state
//! ([`SimState::next_dt_s`]), so that a saved state continues with the same steps.
//!
//! **Events of the fixed-step scheme.** A tip that crosses the ground within a step splits
//! the step at the crossing (located by linear interpolation of the gap), so the contact
//! starts at the right time with its anchor `x_0` at the touchdown point (Eq. 2-36). While a
//! tip in contact moves fast the step is cut into three sub-steps.
//!
//! **Contacts.** The thesis's law (Eq. 2-36..2-38) in every scheme, RK4 included: a contact
//! begins when the tip reaches the ground and ends when it is above it, or
//! [`crate::Contact::release_gap_m`] above it where a configuration sets that deviation.
//!
//! **The stages**, a file each: [`settings`], the [`scene`] a step works on, the
//! [`evaluation`] of the equations of motion, the [`contact`] force laws, the linearly-implicit
//! step ([`implicit`]) and the schemes built on it ([`fixed`], [`adaptive`]) or beside it
//! ([`rk4`]), the [`events`] they locate, what a step reports for the energy [`audit`], and
//! the blow-up [`check`]. Each imports only the stages before it (no module imports one that
//! imports it); this file is the facade.

mod adaptive;
mod audit;
mod check;
mod contact;
mod evaluation;
mod events;
mod fixed;
mod implicit;
mod rk4;
mod scene;
mod settings;

use std::sync::Arc;

use crate::drive::LegRef;
use crate::state::SimState;
use crate::{Model, N_LEGS, Terrain};

use evaluation::StateEval;
use implicit::MIN_SUBSTEP_S;
use scene::Scene;
use settings::{Levels, Tolerance};

pub use audit::StepReport;
pub use check::{SimError, check};
pub use settings::{
    DEFAULT_FRICTION_TOLERANCE, DEFAULT_MAX_DT_S, DEFAULT_TOLERANCE, Integrator,
    VELOCITY_ERROR_SCALE_S,
};

/// The robot on its terrain with an integrator: the facade that steps a [`SimState`]. It
/// holds only references to the immutable model and terrain, the integrator's settings and
/// its scratch space; everything a restart needs is in the state.
#[derive(Debug, Clone)]
pub struct Simulator {
    model: Arc<Model>,
    terrain: Arc<Terrain>,
    integrator: Integrator,
    scratch: StateEval,
    /// The adaptive scheme's evaluations inside a step: at the middle, and at the thirds
    /// where it takes three levels.
    mid: [StateEval; 1],
    thirds: [StateEval; 2],
}

impl Simulator {
    /// A simulator of `model` on `terrain` (shared, immutable); checks the integrator's
    /// settings.
    pub fn new(
        model: Arc<Model>,
        terrain: Arc<Terrain>,
        integrator: Integrator,
    ) -> Result<Self, SimError> {
        integrator.validate()?;
        Ok(Self {
            model,
            terrain,
            integrator,
            scratch: StateEval::default(),
            mid: Default::default(),
            thirds: Default::default(),
        })
    }

    /// The robot.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The ground.
    pub fn terrain(&self) -> &Arc<Terrain> {
        &self.terrain
    }

    /// The integration scheme.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Advances `state` by one step of the integrator that ends no later than `t_end`
    /// (a fixed step, or the adaptive scheme's choice); `refs(t, out)` writes the legs' references
    /// at time `t` (the continuous-time scheduler). Returns what happened in the step, or an
    /// error if the simulation blew up. Call it until `state.t` reaches `t_end`
    /// ([`Simulator::advance`] does).
    pub fn step(
        &mut self,
        state: &mut SimState,
        t_end: f64,
        mut refs: impl FnMut(f64, &mut [LegRef; N_LEGS]),
    ) -> Result<StepReport, SimError> {
        let env = Scene {
            model: &self.model,
            terrain: &self.terrain,
        };
        let e = &mut self.scratch;
        let remaining = t_end - state.t;
        let report = match self.integrator {
            Integrator::LinearlyImplicit { dt_s } => {
                env.implicit_with_events(state, dt_s.min(remaining), &mut refs, e)?
            }
            Integrator::Rk4 { dt_s } => env.rk4(state, dt_s.min(remaining), &mut refs, e)?,
            Integrator::Adaptive {
                tolerance,
                friction_tolerance,
                max_dt_s,
            } => {
                let (tolerance, levels) = if self.model.params().contact.friction.is_some() {
                    (friction_tolerance, Levels::Three)
                } else {
                    (tolerance, Levels::Two)
                };
                env.adaptive(
                    state,
                    t_end,
                    Tolerance {
                        tolerance,
                        max_dt_s,
                        levels,
                    },
                    &mut refs,
                    e,
                    (&mut self.mid, &mut self.thirds),
                )?
            }
        };
        if t_end - state.t < MIN_SUBSTEP_S {
            state.t = t_end;
        }
        check(&self.model, state)?;
        Ok(report)
    }

    /// Steps `state` to `t_end`, calling `observe(before, report, after)` after every step.
    pub fn advance(
        &mut self,
        state: &mut SimState,
        t_end: f64,
        mut refs: impl FnMut(f64, &mut [LegRef; N_LEGS]),
        mut observe: impl FnMut(&SimState, &StepReport, &SimState) -> Result<(), SimError>,
    ) -> Result<(), SimError> {
        while state.t < t_end {
            let before = state.clone();
            let report = self.step(state, t_end, &mut refs)?;
            observe(&before, &report, state)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::rk4::rk4_step;
    use super::*;
    use crate::kinematics::LegKinematics;
    use crate::state::{BETA, Vec9, X, Z, phi};
    use nalgebra::Vector2 as V2;

    #[test]
    fn rk4_integrates_a_harmonic_oscillator() {
        let f = |_t: f64, x: &V2<f64>| V2::new(x.y, -x.x);
        let mut x = V2::new(1.0, 0.0);
        let h = 0.01;
        for k in 0..500 {
            x = rk4_step(f, (k as f64 * h, &x, f(k as f64 * h, &x)), h);
        }
        let t = 5.0_f64;
        assert!((x.x - t.cos()).abs() < 1e-8 && (x.y + t.sin()).abs() < 1e-8);
    }

    #[test]
    fn each_tolerance_is_checked_by_name() {
        let bad = Integrator::Adaptive {
            tolerance: DEFAULT_TOLERANCE,
            friction_tolerance: 0.0,
            max_dt_s: DEFAULT_MAX_DT_S,
        };
        let msg = bad.validate().unwrap_err().to_string();
        assert!(msg.contains("friction_tolerance = 0"), "{msg}");
        assert!(Integrator::default().validate().is_ok());
    }

    #[test]
    fn blow_up_is_reported_with_time_and_state() {
        let m = Model::zebro();
        let mut s = SimState::at_rest(0.15);
        s.t = 1.25;
        s.v[Z] = f64::NAN;
        match check(&m, &s) {
            Err(SimError::BlowUp { t_s, state, .. }) => {
                assert_eq!(t_s, 1.25);
                assert!(state.v[Z].is_nan());
            }
            other => panic!("{other:?}"),
        }
        let mut s = SimState::at_rest(0.15);
        s.v[phi(3)] = 5000.0;
        let msg = check(&m, &s).unwrap_err().to_string();
        assert!(msg.contains("leg 4"), "{msg}");
    }

    /// Whenever the event search skips a free leg's end kinematics, the leg's tip is in fact
    /// above the ground at the end: random states and steps (up to 8 ms, any speed) on a rough
    /// profile. Most free legs are skipped, so the test sees the bound at work.
    #[test]
    fn a_leg_that_stays_free_is_above_the_ground() {
        use rand::{RngExt, SeedableRng};
        let model = Model::zebro();
        let terrain =
            Terrain::Profile(crate::terrain::Profile::rough(3, -3.0, 6.0, 0.02, 0.04).unwrap());
        let env = Scene {
            model: &model,
            terrain: &terrain,
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut free, mut skipped) = (0, 0);
        for _ in 0..20_000 {
            let mut q0 = Vec9::zeros();
            q0[X] = rng.random_range(-1.0..1.0);
            q0[Z] = rng.random_range(0.05..0.3);
            q0[BETA] = rng.random_range(-0.5..0.5);
            for i in 0..N_LEGS {
                q0[phi(i)] = rng.random_range(-20.0..20.0);
            }
            let v = Vec9::from_fn(|_, _| rng.random_range(-30.0..30.0));
            let q1 = q0 + rng.random_range(1e-6..8e-3) * v;
            for i in 0..N_LEGS {
                let k0 = LegKinematics::new(&model, &q0, &v, i);
                if env.gap(&k0) <= 0.0 {
                    continue;
                }
                free += 1;
                if env.stays_free(&k0, i, &q0, &q1) {
                    skipped += 1;
                    let k1 = LegKinematics::new(&model, &q1, &v, i);
                    assert!(env.gap(&k1) > 0.0, "leg {i}: q0 {q0:?}, q1 {q1:?}");
                }
            }
        }
        assert!(skipped > free / 2, "{skipped} of {free} skipped");
    }

    /// Whenever the event search skips a touching leg's end kinematics, the leg has in fact
    /// neither lifted off nor switched its normal force or slip at the end: random legs from
    /// 2 mm deep to 0.2 mm above a rough profile, random steps, with and without friction.
    /// Over a quarter are kept, so the test sees the bound at work.
    #[test]
    fn a_leg_that_keeps_contact_switches_nothing() {
        use rand::{RngExt, SeedableRng};
        let terrain =
            Terrain::Profile(crate::terrain::Profile::rough(5, -3.0, 6.0, 0.02, 0.04).unwrap());
        for friction in [None, Some(0.6)] {
            let mut params = crate::ModelParams::zebro();
            params.contact.friction = friction;
            let model = Model::new(params).unwrap();
            let env = Scene {
                model: &model,
                terrain: &terrain,
            };
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
            let (mut touching, mut kept) = (0, 0);
            for _ in 0..20_000 {
                let i = rng.random_range(0..N_LEGS);
                let mut q0 = Vec9::zeros();
                q0[X] = rng.random_range(-1.0..1.0);
                q0[Z] = 0.15;
                q0[BETA] = rng.random_range(-0.3..0.3);
                q0[phi(i)] = rng.random_range(-0.8..0.8)
                    + std::f64::consts::TAU * f64::from(rng.random_range(-3..3));
                // the tip from 2 mm deep to 0.2 mm above the ground
                let k = LegKinematics::new(&model, &q0, &Vec9::zeros(), i);
                q0[Z] -= env.gap(&k) + rng.random_range(-2e-3..2e-4);
                let scale = rng.random_range(0.01..1.0);
                let v = Vec9::from_fn(|_, _| scale * rng.random_range(-10.0..10.0));
                let q1 = q0 + rng.random_range(1e-6..4e-3) * v;
                let v1 = v + Vec9::from_fn(|_, _| scale * rng.random_range(-1.0..1.0));
                let mut e = StateEval::default();
                e.kin[i] = LegKinematics::new(&model, &q0, &v, i);
                let (k0, k1) = (e.kin[i], LegKinematics::new(&model, &q1, &v1, i));
                let x0 = k0.tip.x + rng.random_range(-1e-3..1e-3);
                let f0 = env.raw_normal_force(&k0);
                let m0 = env.friction_margin(&k0, x0);
                e.contact_k[i] =
                    V2::new(f64::from(u8::from(m0 > 0.0)), f64::from(u8::from(f0 > 0.0)));
                touching += 1;
                if env.keeps_contact(&e, i, x0, (&q1, &v1, libm::sincos(q1[BETA]))) {
                    kept += 1;
                    let at = format!("{friction:?}, leg {i}: q0 {q0:?}, q1 {q1:?}, v1 {v1:?}");
                    assert!(env.gap(&k1) < model.params().contact.release_gap_m, "{at}");
                    assert_eq!(env.raw_normal_force(&k1) > 0.0, f0 > 0.0, "{at}");
                    assert_eq!(env.friction_margin(&k1, x0) > 0.0, m0 > 0.0, "{at}");
                }
            }
            assert!(
                kept > touching / 4,
                "{friction:?}: {kept} of {touching} kept"
            );
        }
    }
}
