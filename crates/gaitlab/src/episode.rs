//! One episode: the controller drives the simulator for a given time from a start state
//! (Table 5-3), and the measures are accumulated.

use hexsim::state::{BETA, X, Z, phi};
use hexsim::{Accumulator, Measures, Model, SimError, SimState, Simulator, StepReport, Vec9};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::controller::Controller;

/// The start state of Table 5-3: height `z0` (m), everything else zero; with a seed, the
/// velocities ẋ, ż, β̇ and each leg's speed are drawn from N(0, σ²) (Section 5-1: z and β are
/// not randomised because the loaded contact springs would launch the robot).
pub fn start_state(z0: f64, sigma: f64, seed: Option<u64>) -> SimState {
    let mut s = SimState::at_rest(z0);
    if let Some(seed) = seed {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let normal = Normal::new(0.0, sigma).expect("sigma is validated non-negative and finite");
        let mut v = Vec9::zeros();
        for idx in [X, Z, BETA].into_iter().chain((0..hexsim::N_LEGS).map(phi)) {
            v[idx] = normal.sample(&mut rng);
        }
        s.v = v;
    }
    s
}

/// Runs `steps` integrator steps, calling `observe(before, report, after)` after each, and
/// returns the measures (steady-state ones from `settle_s` on).
pub fn run(
    sim: &mut Simulator,
    controller: &mut Controller,
    state: &mut SimState,
    duration_s: f64,
    settle_s: f64,
    mut observe: impl FnMut(&SimState, &StepReport, &SimState),
) -> Result<Measures, SimError> {
    let model: &Model = sim.model;
    let mut acc = Accumulator::new(model, state, settle_s);
    let steps = (duration_s / sim.integrator.dt_s()).round() as u64;
    for _ in 0..steps {
        let before = state.clone();
        let report = sim.step(state, |t| controller.references(t))?;
        acc.record(model, &before, &report, state)?;
        observe(&before, &report, state);
    }
    Ok(acc.finish())
}
