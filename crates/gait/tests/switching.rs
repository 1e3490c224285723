//! Gait switching and feedback keep the schedule valid (Lopes et al. 2010): in every cycle
//! the constraints of the gait that scheduled it hold, whatever the switches and delays.

use gait::{EventKind, Gait, GaitModel, NAMED_GAITS, PhaseKind, Scheduler, Timing};
use proptest::prelude::*;

const TOL: f64 = 1e-9;

fn check_cycle(s: &Scheduler, k: i64) -> Result<(), gait::ScheduleError> {
    s.check_cycle(k, TOL)
}

fn model(gait: usize, tf: f64, td: f64) -> GaitModel {
    GaitModel::new(
        Gait::named(NAMED_GAITS[gait].0).unwrap(),
        Timing {
            flight_time_s: tf,
            double_stance_s: td,
        },
    )
    .unwrap()
}

#[derive(Debug, Clone)]
enum Action {
    Switch {
        gait: usize,
        tf: f64,
        td: f64,
        ahead: i64,
    },
    Delay {
        leg: usize,
        touchdown: bool,
        by: f64,
    },
}

fn action() -> impl Strategy<Value = Action> {
    prop_oneof![
        (0..NAMED_GAITS.len(), 0.2..1.0f64, 0.02..0.4f64, 0..3i64).prop_map(
            |(gait, tf, td, ahead)| Action::Switch {
                gait,
                tf,
                td,
                ahead
            }
        ),
        (0..6usize, any::<bool>(), 0.0..0.8f64).prop_map(|(leg, touchdown, by)| Action::Delay {
            leg,
            touchdown,
            by
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn switches_and_delays_keep_every_constraint(actions in prop::collection::vec(action(), 1..8)) {
        let mut s = Scheduler::new(model(0, 0.6, 0.2));
        let mut k = 0;
        let mut pronk = false;
        for a in actions {
            s.extend_to_cycle(k + 3).unwrap();
            match a {
                Action::Switch { gait, tf, td, ahead } => {
                    pronk |= NAMED_GAITS[gait].0 == "pronk";
                    s.switch(model(gait, tf, td), k + ahead).unwrap();
                }
                Action::Delay { leg, touchdown, by } => {
                    let c = s.cycle(k).unwrap();
                    let (kind, at) = if touchdown {
                        (EventKind::Touchdown, c.touchdown[leg])
                    } else {
                        (EventKind::LiftOff, c.liftoff[leg])
                    };
                    s.observe(k, leg, kind, at + by).unwrap();
                }
            }
            k += 1;
        }
        s.extend_to_cycle(k + 3).unwrap();
        for c in 0..=s.last_cycle() {
            prop_assert!(check_cycle(&s, c).is_ok(), "{:?}", check_cycle(&s, c));
        }
        // With a non-negative double stance and more than one leg set, some leg always stands
        // (static stability); the pronk lifts all legs at once by definition.
        if pronk {
            return Ok(());
        }
        let end = s.cycle(s.last_cycle()).unwrap().liftoff.iter().copied().fold(f64::INFINITY, f64::min);
        let mut t = 0.0;
        while t < end {
            let standing = (0..6).filter(|&leg| s.leg_phase(leg, t).unwrap().kind == PhaseKind::Stance).count();
            prop_assert!(standing > 0, "all legs in the air at {}", t);
            t += 0.01;
        }
    }
}

#[test]
fn switch_from_tripod_to_wave_mid_run() {
    let mut s = Scheduler::new(model(0, 0.6, 0.2));
    s.extend_to_cycle(4).unwrap();
    let wave = model(3, 0.3, 0.1);
    let lambda = wave.cycle_time_s();
    s.switch(wave, 2).unwrap();
    s.extend_to_cycle(12).unwrap();
    for k in 0..=12 {
        check_cycle(&s, k).unwrap();
    }
    // Cycles 0 and 1 are the tripod's; after the transient the wave's cycle time rules.
    assert!((s.cycle(1).unwrap().liftoff[0] - 1.6).abs() < TOL);
    let d = s.cycle(12).unwrap().liftoff[0] - s.cycle(11).unwrap().liftoff[0];
    assert!((d - lambda).abs() < TOL, "period {d}, expected {lambda}");
    // In the wave one leg is in the air at a time.
    let t0 = s.cycle(8).unwrap().liftoff[4];
    for step in 0..200 {
        let t = t0 + step as f64 * 0.01;
        let flying = (0..6)
            .filter(|&l| s.leg_phase(l, t).unwrap().kind == PhaseKind::Flight)
            .count();
        assert!(flying <= 1, "{flying} legs flying at {t}");
    }
}
