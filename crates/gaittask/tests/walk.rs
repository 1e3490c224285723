//! The thesis's walk (Section 5-1, 5-2-1): tripod, τ_f = 0.6 s, τ_Δ = 0.2 s, constant policy
//! φ_l = 0.4, φ_t = −0.4, flat ground, 16 s from the start state of Table 5-3.

use std::path::Path;

use gaittask::config::{SimulateConfig, TerrainConfig};
use gaittask::simulate;
use hexsim::{Integrator, Measures, ModelParams};

fn run(config: &SimulateConfig) -> Measures {
    simulate(config, false).expect("the walk runs").0.measures
}

/// The episode with the default integrator and with the RK4 reference at 10 µs.
fn with_reference(config: &SimulateConfig) -> (Measures, Measures) {
    let reference = config
        .clone()
        .with_integrator(Integrator::Rk4 { dt_s: 1e-5 });
    (run(config), run(&reference))
}

/// Relative errors of mean velocity and power.
fn errors(ours: &Measures, reference: &Measures) -> (f64, f64) {
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    (
        rel(ours.mean_velocity, reference.mean_velocity),
        rel(ours.mean_power, reference.mean_power),
    )
}

#[test]
fn golden_thesis_walk() {
    let m = run(&SimulateConfig::default());
    // Mean forward velocity: thesis 0.11 m/s (initial return 0.2285 = v / (0.5 m / τ_g)).
    // Tolerance ±15%; gaitlab gives 0.1176 m/s (+7%).
    assert!(
        (m.mean_velocity - 0.11).abs() < 0.15 * 0.11,
        "v = {}",
        m.mean_velocity
    );
    assert!(!m.body_touched, "the body touched the ground");
    assert!(
        m.min_body_clearance > 0.09,
        "clearance {}",
        m.min_body_clearance
    );
    // Tracking after the start: the PD damps the leg speed, not the error's rate (docs/conventions.md),
    // so in flight (reference at (2π − 0.8)/0.6 = 9.14 rad/s) a leg lags by
    // asin((K_d·9.14 + U_emf)/K_p) ≈ 0.325 rad, in stance by a few hundredths; the thesis's
    // 0.1 rad is the bound of its π rad/s tuning ramp (tests/tracking.rs in hexsim).
    assert!(
        (m.settled_max_tracking_error - 0.325).abs() < 0.03,
        "{}",
        m.settled_max_tracking_error
    );
    // the adaptive scheme takes longer steps than the old fixed 1 ms where it can
    assert!(m.steps < 16_000, "{} steps", m.steps);
    // Steady-state cost of transport about 2.65 (thesis's specific resistance: 3.63; see
    // docs/deviations.md for the difference).
    let cot = m.cost_of_transport.unwrap();
    assert!((2.0..3.5).contains(&cot), "cost of transport {cot}");
}

#[test]
fn implicit_step_matches_rk4_reference() {
    // 4 s: the start transient (stalled legs, a slipped turn, hard impacts) and 1.5 cycles of
    // walking, against RK4 at 10 us. Targets: < 0.5% in velocity, < 1% in power.
    let mut base = SimulateConfig::default();
    base.scenario.episode.duration_s = 4.0;
    let (fast, reference) = with_reference(&base);
    let (dv, dp) = errors(&fast, &reference);
    assert!(dv < 0.005, "velocity error {dv}");
    assert!(dp < 0.01, "power error {dp}");
    assert!(reference.steps == 400_000);
}

#[test]
fn adaptive_scheme_is_accurate_at_a_fast_gait() {
    // (1.4, −0.1): the stroke a learner reaches, legs at over 10 rad/s and hard impacts,
    // where the old fixed 1 ms step under-read the power by 8.5%. Targets of the benchmark
    // set: < 0.5% in velocity, < 2% in power, the same body-contact verdict.
    let mut base = SimulateConfig::default();
    base.scenario.episode.duration_s = 3.2;
    base.policy.phi_l = 1.4;
    base.policy.phi_t = -0.1;
    let (ours, reference) = with_reference(&base);
    let (dv, dp) = errors(&ours, &reference);
    assert!(dv < 0.005, "velocity error {dv}");
    assert!(dp < 0.02, "power error {dp}");
    assert_eq!(ours.body_touched, reference.body_touched);
}

/// Near the cliff where the body starts to touch (docs/simulator.md, "The cliff"): the
/// default scheme against RK4 at 10 µs, both on the thesis's contact law (no release gap),
/// over three cycles of a gait over the edge and two of the last stable gaits before it.
/// The same body-contact verdict, steady power within 2%, and on the stable gaits the body's
/// least clearance within 1.5 mm.
#[test]
fn near_the_cliff_the_default_agrees_with_zero_gap_rk4() {
    assert_eq!(ModelParams::default().contact.release_gap_m, 0.0);
    for (phi_l, phi_t, touches) in [(1.65, 0.30, true), (1.65, 0.275, false), (1.6, 0.31, false)] {
        let mut base = SimulateConfig::default();
        base.scenario.episode.duration_s = 4.8;
        base.policy.phi_l = phi_l;
        base.policy.phi_t = phi_t;
        let (ours, reference) = with_reference(&base);
        let at = format!("({phi_l}, {phi_t})");
        assert_eq!(reference.body_touched, touches, "{at}: the reference");
        assert_eq!(ours.body_touched, touches, "{at}: the default scheme");
        let (p, r) = (ours.steady_power.unwrap(), reference.steady_power.unwrap());
        assert!((p - r).abs() < 0.02 * r, "{at}: steady power {p} vs {r} W");
        if !touches {
            let (c, rc) = (ours.min_body_clearance, reference.min_body_clearance);
            assert!((c - rc).abs() < 1.5e-3, "{at}: clearance {c} vs {rc} m");
        }
    }
}

/// The release gap is an option, not the model: 0.1 mm of it (a tip that keeps its
/// tangential spring until it is that high above the ground) lifts the body clear of the
/// ground at (1.65, 0.30), where the thesis's law puts it down every half cycle.
#[test]
fn a_release_gap_moves_the_cliff() {
    let mut base = SimulateConfig::default();
    base.scenario.episode.duration_s = 4.8;
    base.policy.phi_l = 1.65;
    base.policy.phi_t = 0.30;
    let mut gap = base.clone();
    gap.scenario.robot.contact.release_gap_m = 1e-4;
    let (thesis, with_gap) = (run(&base), run(&gap));
    assert!(thesis.body_touched, "{}", thesis.min_body_clearance);
    assert!(
        !with_gap.body_touched && with_gap.min_body_clearance > 2e-3,
        "{}",
        with_gap.min_body_clearance
    );
}

#[test]
fn a_violent_start_balances_its_energy() {
    // (1.5, −0.35): the two tripods stall each other at the voltage limit in the start
    // transient; RK4 at 10 µs balances the energy there, and so must the default scheme (an
    // extrapolation across the voltage limit once created 10 J and failed the audit).
    let mut c = SimulateConfig::default();
    c.scenario.episode.duration_s = 1.6;
    c.policy.phi_l = 1.5;
    c.policy.phi_t = -0.35;
    let m = run(&c);
    assert!(m.energy_created_j < 1.0, "created {} J", m.energy_created_j);
}

#[test]
fn the_body_contact_is_located_in_time() {
    // Over the cliff (1.65, 0.35) the body comes down on the ground every half cycle; the
    // first contact is found at the same time (to a millisecond) as by RK4 at 10 µs.
    let mut base = SimulateConfig::default();
    base.scenario.episode.duration_s = 1.6;
    base.policy.phi_l = 1.65;
    base.policy.phi_t = 0.35;
    let (ours, reference) = with_reference(&base);
    let first = |m: &Measures| m.body_contact_spans_s.first().expect("a body contact")[0];
    assert!(
        (first(&ours) - first(&reference)).abs() < 1e-3,
        "{} vs {}",
        first(&ours),
        first(&reference)
    );
    assert_eq!(ours.body_contacts, reference.body_contacts);
}

#[test]
fn friction_limits_the_tangential_force_and_only_dissipates() {
    // (1.4, −0.1) with Coulomb friction μ = 0.6: at the start of every step each tip's
    // tangential force is within μ times its normal force (the sliding anchor follows), the
    // slip removes energy, never adds it, and the gait is the one RK4 at 10 µs finds.
    let mut c = SimulateConfig::default();
    c.scenario.episode.duration_s = 3.2;
    c.policy.phi_l = 1.4;
    c.policy.phi_t = -0.1;
    c.scenario.robot.contact.friction = Some(0.6);
    let world = c.scenario.world().unwrap();
    let mut controller = c.controller(&world.terrain).unwrap();
    let mut sim =
        hexsim::Simulator::new(world.model, world.terrain, c.scenario.integrator).unwrap();
    let mut state = gaittask::episode::start_state(0.15, 0.04, None);
    let (mut sliding, mut worst) = (0, 0.0f64);
    let m = gaittask::episode::run(
        &mut sim,
        &mut controller,
        &mut state,
        3.2,
        1.6,
        &[],
        |_, r, _| {
            for f in r.contact_forces {
                worst = worst.max(f.x.abs() - 0.6 * f.y);
                if f.y > 0.0 && f.x.abs() >= 0.6 * f.y * (1.0 - 1e-12) {
                    sliding += 1;
                }
            }
        },
    )
    .unwrap();
    assert!(
        worst <= 1e-9,
        "a tangential force beyond the limit by {worst} N"
    );
    assert!(sliding > 0, "the tips do slide at the limit");
    assert!(m.energy_created_j < 1.0, "created {} J", m.energy_created_j);
    let (ours, reference) = with_reference(&c);
    assert_eq!(ours.mean_velocity, m.mean_velocity);
    // (within the benchmark set's targets: friction has its own scheme, three levels)
    let (dv, dp) = errors(&ours, &reference);
    assert!(dv < 0.005 && dp < 0.02, "velocity {dv}, power {dp}");
    // and it is another gait than with unlimited traction
    c.scenario.robot.contact.friction = None;
    assert!((run(&c).mean_power - ours.mean_power).abs() > 0.05 * ours.mean_power);
}

#[test]
fn same_config_and_seed_give_identical_results() {
    let mut c = SimulateConfig::default();
    c.scenario.episode.duration_s = 3.2;
    c.scenario.episode.seed = Some(7);
    let a = run(&c);
    let b = run(&c);
    assert_eq!(a, b, "bit-identical measures");
    c.scenario.episode.seed = Some(8);
    let other = run(&c);
    assert_ne!(
        a.mean_velocity, other.mean_velocity,
        "the seed changes the start state"
    );
    c.scenario.episode.seed = None;
    let deterministic = run(&c);
    assert_ne!(a.mean_velocity, deterministic.mean_velocity);
}

#[test]
fn a_blow_up_is_an_error_not_a_result() {
    // Explicit RK4 at 2 ms is unstable for the stiff contact and drive damping: the energy
    // audit stops it within 0.1 s.
    let c = SimulateConfig::default().with_integrator(Integrator::Rk4 { dt_s: 2e-3 });
    let err = simulate(&c, false).unwrap_err();
    let msg = format!("{err:#}");
    assert!(
        msg.contains("blew up at t =") && msg.contains("runaway energy"),
        "{msg}"
    );
    assert!(msg.contains("q ="), "the state is reported: {msg}");
}

#[test]
fn walks_over_the_experiment_2_profile() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/terrain/exp2-profile.csv");
    let mut c = SimulateConfig::default();
    c.scenario.terrain = TerrainConfig::Profile { file };
    let m = run(&c);
    // Thesis Exp. 2 initial velocity 0.12 m/s; its specific resistance rises from 3.63 to 6.02.
    assert!(
        (m.mean_velocity - 0.12).abs() < 0.15 * 0.12,
        "v = {}",
        m.mean_velocity
    );
    let flat = run(&SimulateConfig::default());
    assert!(m.cost_of_transport.unwrap() > flat.cost_of_transport.unwrap());
    assert!(!m.body_touched);
}

#[test]
fn thesis_back_emf_is_selectable() {
    let mut c = SimulateConfig::default();
    c.scenario.episode.duration_s = 3.2;
    let ours = run(&c);
    c.scenario.robot = ModelParams {
        motor: hexsim::Motor {
            back_emf: hexsim::BackEmf::Thesis,
            ..Default::default()
        },
        ..Default::default()
    };
    let thesis = run(&c);
    assert_ne!(ours.mean_power, thesis.mean_power);
}

#[test]
fn gait_switches_and_feedback_are_reachable_from_the_config() {
    // tripod, then tetrapod from 4 s, wave from 9 s: the episode runs and is another one
    let mut switching = SimulateConfig::default();
    for (at_s, gait) in [(4.0, "tetrapod"), (9.0, "wave")] {
        switching
            .scenario
            .gait
            .switches
            .push(gaittask::config::GaitSwitch {
                at_s,
                gait: gait.into(),
                flight_time_s: 0.6,
                double_stance_s: 0.2,
            });
    }
    let walk = run(&SimulateConfig::default());
    let switched = run(&switching);
    assert!(
        switched.mean_velocity < 0.8 * walk.mean_velocity,
        "{switched:?}"
    );
    // feedback: the schedule waits for legs that land late
    let mut feedback = SimulateConfig::default();
    feedback.scenario.gait.feedback = true;
    let waited = run(&feedback);
    assert_ne!(waited.mean_velocity, walk.mean_velocity);
    assert_eq!(run(&feedback), waited, "deterministic");
}

#[test]
fn a_start_on_the_reference_has_no_start_transient() {
    // Table 5-3's start stalls the two tripods against each other (5.7 kW for 0.3 s) until
    // legs 1, 4, 5 slip a whole turn; from their references no leg slips.
    let mut c = SimulateConfig::default();
    c.scenario.episode.start = gaittask::config::StartState::OnReference;
    let m = run(&c);
    let rest = run(&SimulateConfig::default());
    assert!(
        rest.max_tracking_error > 3.0,
        "at rest a leg slips: {}",
        rest.max_tracking_error
    );
    assert!(
        m.max_tracking_error < 0.5,
        "no slip: {}",
        m.max_tracking_error
    );
    let steady = m.steady_power.unwrap();
    assert!(
        (m.mean_power - steady).abs() < 0.1 * steady,
        "{} vs {steady}",
        m.mean_power
    );
    assert!(rest.mean_power > 3.0 * steady);
    assert!(!m.body_touched);
    assert!((m.mean_velocity - rest.mean_velocity).abs() < 0.05 * rest.mean_velocity);
}
