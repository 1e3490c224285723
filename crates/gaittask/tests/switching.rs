//! Gait switching and feedback in whole episodes (the thesis's Section 2-2 and Figure 2-5, which
//! it described and never ran): tripod → tetrapod → wave at random times, with and without the
//! feedback of actual touchdowns, simulates without error, and every event of every cycle
//! keeps the constraints of the gait that scheduled it.

use gait::PhaseKind;
use gaittask::config::{GaitSwitch, SimulateConfig, StartState};
use proptest::prelude::*;

fn switch(at_s: f64, gait: &str) -> GaitSwitch {
    GaitSwitch {
        at_s,
        gait: gait.into(),
        flight_time_s: 0.6,
        double_stance_s: 0.2,
    }
}

/// Runs `c`'s whole episode through the simulator, calling `observe(report, after)` after
/// every step; returns the controller, whose schedule ran.
fn run_episode(
    c: &SimulateConfig,
    mut observe: impl FnMut(&hexsim::StepReport, &hexsim::SimState),
) -> gaittask::controller::Controller {
    c.validate().unwrap();
    let world = c.scenario.world().unwrap();
    let mut controller = c.controller(&world.terrain).unwrap();
    let mut sim =
        hexsim::Simulator::new(world.model, world.terrain, c.scenario.integrator).unwrap();
    let e = &c.scenario.episode;
    let mut state = gaittask::episode::initial_state(e, None, sim.model(), &mut controller);
    gaittask::episode::run(
        &mut sim,
        &mut controller,
        &mut state,
        e.duration_s,
        1.6,
        &[],
        |_, r, s| observe(r, s),
    )
    .unwrap();
    controller
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn tripod_tetrapod_wave_keep_every_constraint(
        first in 1.0f64..3.0,
        gap in 6.0f64..8.0,
        feedback in any::<bool>(),
        common_stance_rate in any::<bool>(),
    ) {
        let mut c = SimulateConfig::default();
        c.scenario.gait.switches = vec![switch(first, "tetrapod"), switch(first + gap, "wave")];
        c.scenario.gait.feedback = feedback;
        c.scenario.gait.common_stance_rate = common_stance_rate;
        c.scenario.episode.start = StartState::OnReference;
        c.scenario.episode.duration_s = 30.0;
        let controller = run_episode(&c, |_, _| {});
        let s = controller.scheduler();
        for k in 0..s.last_cycle() {
            prop_assert!(s.check_cycle(k, 1e-9).is_ok(), "{:?}", s.check_cycle(k, 1e-9));
        }
        // each gait shows, from its second cycle on (the first may overlap the last flights of
        // the gait before): three legs in the air at once, then two, then one
        let flying = |t: f64| {
            (0..6)
                .filter(|&leg| s.leg_phase(leg, t).unwrap().kind == PhaseKind::Flight)
                .count()
        };
        let most = |from: f64, to: f64| {
            (0..((to - from) / 0.01) as usize)
                .map(|k| flying(from + 0.01 * k as f64))
                .max()
                .unwrap_or(0)
        };
        // the gait of a cycle by its cycle time: tripod 1.6 s, tetrapod 2.4 s, wave 4.8 s
        let start = |cycle_time: f64| {
            (0..s.last_cycle())
                .find(|&k| (s.model_of(k).unwrap().cycle_time_s() - cycle_time).abs() < 1e-9)
                .unwrap()
        };
        let liftoff = |k| s.cycle(k).unwrap().first_liftoff();
        let (tetrapod, wave) = (start(2.4), start(4.8));
        prop_assert_eq!(most(0.0, first - 0.1), 3);
        prop_assert_eq!(most(liftoff(tetrapod + 1), liftoff(wave)), 2);
        // (with feedback the wave's cycles stretch: its second may start too late to show)
        let wave_most = most(liftoff(wave + 1), 30.0);
        prop_assert!(wave_most == 1 || (feedback && wave_most == 0), "{} in the air", wave_most);
    }
}

/// configs/terrain-switching.toml, `duration_s` long.
fn terrain_switching(duration_s: f64) -> SimulateConfig {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs/terrain-switching.toml");
    let mut c = SimulateConfig::load(&path).unwrap();
    c.scenario.episode.duration_s = duration_s;
    c
}

#[test]
fn the_ground_ahead_switches_to_the_tetrapod_and_back() {
    let c = terrain_switching(50.0);
    let mut x_at = Vec::new();
    let controller = run_episode(&c, |r, s| x_at.push((r.t_s, s.q[0])));
    let s = controller.scheduler();
    let x = |t: f64| x_at[x_at.partition_point(|&(ti, _)| ti < t).min(x_at.len() - 1)].1;
    // every cycle's gait is the tetrapod (three sets) exactly where the ground within 0.3 m
    // ahead was rough when its cycle was scheduled: before 0.7 m tripod, past 3.0 m tripod
    let mut seen = Vec::new();
    for k in 0..s.last_cycle() {
        s.check_cycle(k, 1e-9).unwrap();
        let sets = s.model_of(k).unwrap().gait().n_sets();
        let at = x(s.cycle(k).unwrap().first_liftoff());
        if !(0.6..=3.1).contains(&at) {
            assert_eq!(sets, 2, "cycle {k} at x = {at:.2} m");
        }
        if seen.last() != Some(&sets) {
            seen.push(sets);
        }
    }
    assert_eq!(
        seen,
        [2, 3, 2],
        "tripod, tetrapod on the rough stretch, tripod"
    );
}

#[test]
fn the_ground_s_rule_is_checked() {
    let mut c = terrain_switching(10.0);
    c.scenario.gait.switches = vec![switch(3.0, "wave")];
    let e = c.validate().unwrap_err();
    assert!(format!("{e:#}").contains("gait.terrain_switch"), "{e:#}");
    let mut c = terrain_switching(10.0);
    c.scenario.gait.terrain_switch.as_mut().unwrap().ahead_m = 0.0;
    let e = c.validate().unwrap_err();
    assert!(
        format!("{e:#}").contains("gait.terrain_switch.ahead_m = 0"),
        "{e:#}"
    );
}
