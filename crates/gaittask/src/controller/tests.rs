//! The controller's tests (the schedule, feedback, impact-aware tracking, landing on
//! schedule); `gait` and `reference` serve the transition's tests too.

use super::*;
use gait::{Gait, GaitModel, LinearReference, Timing};
use hexsim::{Vec9, phi};
use std::f64::consts::{PI, TAU};

/// The named gait at the thesis's timing (τ_f = 0.6 s, τ_Δ = 0.2 s).
pub(crate) fn gait(name: &str) -> GaitModel {
    GaitModel::new(
        Gait::from_name_or_notation(name, N_LEGS).unwrap(),
        Timing {
            flight_time_s: 0.6,
            double_stance_s: 0.2,
        },
    )
    .unwrap()
}

fn reference() -> LinearReference {
    LinearReference::new(EventAngles::new(0.4, -0.4).unwrap())
}

fn flying(c: &Controller<LinearReference>, t: f64) -> usize {
    (0..N_LEGS)
        .filter(|&leg| c.scheduler().leg_phase(leg, t).unwrap().kind == PhaseKind::Flight)
        .count()
}

#[test]
fn a_touchdown_is_a_contact_after_a_flight_and_opens_the_torque_window() {
    let mut t = Touchdowns::default();
    let air = [false; N_LEGS];
    let ground = [true; N_LEGS];
    t.observe(0.0, air);
    // a bounce: back on the ground after 5 ms is not a touchdown
    t.observe(0.005, ground);
    assert_eq!(t.last_s(0), f64::NEG_INFINITY);
    t.observe(0.01, air);
    t.observe(0.2, ground);
    assert_eq!(t.last_s(3), 0.2);
    let w = window(f64::INFINITY);
    let unloaded = f64::INFINITY;
    let hold = w.hold_limit(0.3);
    assert_eq!(hold, 2.0, "without the strike's gain the hold is the limit");
    assert_eq!(w.limit(0.0, unloaded, hold), 2.0);
    assert_eq!(w.limit(0.05, unloaded, hold), 2.0);
    assert!((w.limit(0.085, unloaded, hold) - 10.0).abs() < 1e-9);
    assert_eq!(w.limit(0.2, unloaded, hold), f64::INFINITY);
    assert_eq!(w.limit(f64::INFINITY, unloaded, hold), f64::INFINITY);
}

fn window(end_force_n: f64) -> ImpactWindow {
    ImpactWindow {
        hold_s: 0.06,
        limit_nm: 2.0,
        strike_gain_nm: 0.0,
        ramp_s: 0.05,
        full_nm: 18.0,
        end_force_n,
    }
}

/// Leg 1's torque limit at `t_s` in `w`'s window, its tip in the air from 0.1 s and back on
/// the ground from 0.7 s, at the absolute angle `theta_rad` (β = 0), with a normal force
/// rising 3 N per ms; the other legs stand throughout.
fn limit_landing_at(w: ImpactWindow, theta_rad: f64, t_s: f64) -> f64 {
    let mut c = Controller::new(GaitPlan::fixed(gait("tripod")), reference()).with_impact(Some(w));
    let mut q = Vec9::zeros();
    q[phi(0)] = -theta_rad;
    let mut k = 0;
    while 0.001 * k as f64 <= t_s {
        let t = 0.001 * k as f64;
        let landed = t >= 0.7;
        let mut contact = [true; N_LEGS];
        contact[0] = t < 0.1 || landed;
        let mut force = [100.0; N_LEGS];
        force[0] = if landed { 3000.0 * (t - 0.7) } else { 0.0 };
        c.observe_contacts(t, contact, force, &q);
        k += 1;
    }
    c.references(t_s)[0].torque_limit_nm
}

/// [`limit_landing_at`] a leg landing straight down in [`window`]`(end_force_n)`.
fn limit_after_landing(end_force_n: f64, t_s: f64) -> f64 {
    limit_landing_at(window(end_force_n), 0.0, t_s)
}

#[test]
fn the_hold_limit_grows_with_the_angle_the_leg_strikes_at() {
    let w = ImpactWindow {
        strike_gain_nm: 5.0,
        ..window(f64::INFINITY)
    };
    // near the vertical the least limit holds; far out in front, the gain times tan θ
    assert_eq!(w.hold_limit(-0.3), 2.0);
    assert!((w.hold_limit(-1.0) - 5.0 * 1.0_f64.tan()).abs() < 1e-12);
    assert!(
        (w.hold_limit(1.0) - w.hold_limit(-1.0)).abs() < 1e-12,
        "either side"
    );
    assert!(
        (w.hold_limit(-1.0 + 4.0 * PI) - w.hold_limit(-1.0)).abs() < 1e-9,
        "any turn"
    );
    // a leg that would need the stall torque, or is at or past the horizontal, is not held
    assert_eq!(w.hold_limit(-1.5), f64::INFINITY);
    assert_eq!(w.hold_limit(2.0), f64::INFINITY);
    assert!(w.hold_limit(-1.29) < 18.0);
    // the controller holds each landing leg at its own limit, from its angle at touchdown
    assert!((limit_landing_at(w, -1.0, 0.705) - 5.0 * 1.0_f64.tan()).abs() < 1e-12);
    assert_eq!(limit_landing_at(w, -0.3, 0.705), 2.0);
    for t_s in [0.705, 0.735, 0.765, 0.785] {
        // not held, in the hold nor in the ramp after it
        assert_eq!(limit_landing_at(w, -1.5, t_s), f64::INFINITY, "{t_s}");
    }
    assert_eq!(
        limit_landing_at(w, -1.0, 0.9),
        f64::INFINITY,
        "the ramp ends"
    );
}

#[test]
fn the_impact_window_ends_on_the_contact_force_threshold() {
    // 30 N is reached 10 ms after the touchdown: the hold ends there, not after 60 ms
    assert_eq!(limit_after_landing(30.0, 0.705), 2.0);
    let rising = limit_after_landing(30.0, 0.735);
    assert!(
        (rising - (2.0 + 16.0 * 0.025 / 0.05)).abs() < 0.4,
        "{rising}"
    );
    assert_eq!(limit_after_landing(30.0, 0.765), f64::INFINITY);
    // without a threshold the hold lasts its 60 ms
    assert_eq!(limit_after_landing(f64::INFINITY, 0.735), 2.0);
    let rising = limit_after_landing(f64::INFINITY, 0.785);
    assert!((rising - 10.0).abs() < 0.4, "{rising}");
}

#[test]
fn switches_apply_from_the_first_cycle_after_their_time() {
    let plan = GaitPlan {
        switches: vec![(4.0, gait("tetrapod")), (9.0, gait("wave"))],
        ..GaitPlan::fixed(gait("tripod"))
    };
    let mut c = Controller::new(plan, reference());
    c.references(16.0);
    let most = |c: &Controller<LinearReference>, from: f64, to: f64| {
        (0..((to - from) / 0.01) as usize)
            .map(|k| flying(c, from + 0.01 * k as f64))
            .max()
            .unwrap()
    };
    assert_eq!(most(&c, 0.0, 3.9), 3, "tripod: three legs fly at once");
    assert_eq!(most(&c, 6.0, 8.9), 2, "tetrapod: two");
    assert_eq!(most(&c, 12.0, 16.0), 1, "wave: one");
    // the tripod's cycles before the switch are the open-loop ones
    let mut open = Controller::new(GaitPlan::fixed(gait("tripod")), reference());
    open.references(4.0);
    for t in [0.5, 1.7, 3.3] {
        for leg in 0..N_LEGS {
            assert_eq!(
                c.scheduler().leg_phase(leg, t).unwrap(),
                open.scheduler().leg_phase(leg, t).unwrap()
            );
        }
    }
}

/// Feeds a tripod controller, for 2 s, contacts as its own schedule has them, except leg
/// 1's (index 0), which are `leg_1(t, scheduled stance)`; returns the controller.
fn with_leg_1(feedback: bool, leg_1: impl Fn(f64, bool) -> bool) -> Controller<LinearReference> {
    let plan = GaitPlan {
        feedback,
        ..GaitPlan::fixed(gait("tripod"))
    };
    with_leg_1_in(plan, leg_1)
}

/// [`with_leg_1`] with the gait `plan`.
fn with_leg_1_in(plan: GaitPlan, leg_1: impl Fn(f64, bool) -> bool) -> Controller<LinearReference> {
    let mut c = Controller::new(plan, reference());
    for k in 0..2000 {
        let t = 0.001 * k as f64;
        c.references(t);
        let contact = std::array::from_fn(|leg| {
            let stance = c.scheduler().leg_phase(leg, t).unwrap().kind == PhaseKind::Stance;
            if leg == 0 { leg_1(t, stance) } else { stance }
        });
        c.observe_contacts(t, contact, [0.0; N_LEGS], &Vec9::zeros());
    }
    c
}

/// Leg 1 stays in the air until `landing_s`.
fn with_leg_1_held(feedback: bool, landing_s: f64) -> Controller<LinearReference> {
    with_leg_1(feedback, |t, stance| stance && t >= landing_s)
}

#[test]
fn a_late_landing_shifts_the_next_touchdown_angle_by_the_reference_s_lead() {
    // leg 1 lands 0.1 s after its scheduled touchdown (0.6 s), when its stance reference
    // (0.8 rad/s) stood 0.08 rad past φ_t: its next flight ends 0.08 rad later, at 2.2 s
    // (1 ms before: 0.08 less a thousandth of it), and the stance after keeps the shift
    let run = |land_on_schedule: bool| {
        let mut c = Controller::new(
            GaitPlan {
                land_on_schedule,
                ..GaitPlan::fixed(gait("tripod"))
            },
            reference(),
        );
        let mut flight_end = None;
        for k in 0..2300 {
            let t = 0.001 * k as f64;
            if k == 2199 {
                flight_end = Some(c.references(t)[0]);
            }
            c.references(t);
            let contact = std::array::from_fn(|leg| {
                let stance = c.scheduler().leg_phase(leg, t).unwrap().kind == PhaseKind::Stance;
                stance && (leg != 0 || !(0.1..0.7).contains(&t))
            });
            c.observe_contacts(t, contact, [0.0; N_LEGS], &Vec9::zeros());
        }
        [flight_end.unwrap(), c.references(2.5)[0]]
    };
    let (shifted, thesis) = (run(true), run(false));
    for (s, t) in shifted.iter().zip(&thesis) {
        assert!(
            (s.angle_rad - t.angle_rad - 0.08).abs() < 2e-3,
            "{s:?} {t:?}"
        );
    }
    // the flight's rate carries the shift, the stance's is the generator's
    assert!(shifted[0].rate_rad_s > thesis[0].rate_rad_s);
    assert_eq!(shifted[1].rate_rad_s, thesis[1].rate_rad_s);
}

#[test]
fn a_leg_held_on_the_ground_delays_its_flight() {
    // Leg 1 is scheduled to lift off at 0 s; its tip stays on the ground until 0.2 s:
    // with feedback its touchdown comes τ_f = 0.6 s after that, at 0.8 s, not at 0.6 s.
    let run = |feedback: bool| {
        let c = with_leg_1(feedback, |t, stance| stance || t < 0.2);
        c.scheduler().cycle(0).unwrap().touchdown[0]
    };
    assert!((run(true) - 0.8).abs() < 2e-3, "{}", run(true));
    assert!((run(false) - 0.6).abs() < 1e-12);
}

#[test]
fn a_leg_held_in_the_air_holds_the_next_set_on_the_ground() {
    // Tripod: legs 1, 4, 5 fly [0, 0.6) and legs 2, 3, 6 lift off at 0.8 s, τ_Δ after.
    // Leg 1 lands 0.3 s late, at 0.9 s: the next set may lift off at 1.1 s at the earliest.
    let held = with_leg_1_held(true, 0.9);
    for leg in [1, 2, 5] {
        let stance_end = held.scheduler().leg_phase(leg, 0.85).unwrap();
        assert_eq!(stance_end.kind, PhaseKind::Stance);
        assert!(
            (stance_end.end_s - 1.1).abs() < 2e-3,
            "leg {} lifts off at {}",
            leg + 1,
            stance_end.end_s
        );
    }
    // without feedback the schedule ignores the late leg
    let open = with_leg_1_held(false, 0.9);
    assert!((open.scheduler().leg_phase(1, 0.7).unwrap().end_s - 0.8).abs() < 1e-12);
    // and a leg that lands on time changes nothing
    let on_time = with_leg_1_held(true, 0.0);
    assert!((on_time.scheduler().leg_phase(1, 0.7).unwrap().end_s - 0.8).abs() < 1e-12);
}

#[test]
fn a_late_leg_is_waited_for_at_most_the_delay() {
    // Leg 1 lands 0.3 s late, at 0.9 s, but is waited for 20 ms at most: its touchdown
    // counts at 0.62 s, and the next set lifts off τ_Δ after it, at 0.82 s.
    let plan = GaitPlan {
        feedback: true,
        max_delay_s: 0.02,
        ..GaitPlan::fixed(gait("tripod"))
    };
    let c = with_leg_1_in(plan, |t, stance| stance && t >= 0.9);
    assert!((c.scheduler().cycle(0).unwrap().touchdown[0] - 0.62).abs() < 2e-3);
    for leg in [1, 2, 5] {
        let stance_end = c.scheduler().leg_phase(leg, 0.7).unwrap().end_s;
        assert!(
            (stance_end - 0.82).abs() < 2e-3,
            "leg {}: {stance_end}",
            leg + 1
        );
    }
}

#[test]
fn a_late_leg_seeks_the_ground_as_far_as_pointing_down_and_gives_the_lead_back() {
    // Leg 1 is due on the ground at 0.6 s and lands at 0.9 s; it is waited for 20 ms and
    // seeks the ground at 4 rad/s: ahead of its stance reference by 4 rad/s × (t − 0.6 s)
    // until the reference points straight down (2π), held there until the touch, and the
    // lead then given back linearly by its lift-off
    let plan = GaitPlan {
        feedback: true,
        max_delay_s: 0.02,
        seek_rate_rad_s: Some(4.0),
        ..GaitPlan::fixed(gait("tripod"))
    };
    let mut c = Controller::new(plan, reference());
    let mut at = std::collections::BTreeMap::new();
    for k in 0..1500 {
        let t = 0.001 * k as f64;
        at.insert(k, c.references(t)[0]);
        let contact = std::array::from_fn(|leg| {
            let stance = c.scheduler().leg_phase(leg, t).unwrap().kind == PhaseKind::Stance;
            stance && (leg != 0 || t >= 0.9)
        });
        c.observe_contacts(t, contact, [0.0; N_LEGS], &Vec9::zeros());
    }
    let stance = c.scheduler().leg_phase(0, 1.0).unwrap();
    assert!((stance.start_s - 0.62).abs() < 2e-3, "{stance:?}");
    let generated = |t: f64| reference().reference(0, &stance, t);
    // seeking: the generator's stance plus 4 rad/s since 0.6 s, at its rate plus 4
    let r = at[&650];
    let g = generated(0.65);
    assert!(
        (r.angle_rad - g.angle_rad - 4.0 * 0.05).abs() < 1e-9,
        "{r:?} {g:?}"
    );
    assert!((r.rate_rad_s - g.rate_rad_s - 4.0).abs() < 1e-9);
    // pointing down, held
    for k in [700, 800, 899] {
        assert!((at[&k].angle_rad - TAU).abs() < 1e-9, "{k}: {:?}", at[&k]);
        assert_eq!(at[&k].rate_rad_s, 0.0);
    }
    // touched at 0.9 s: the lead there, 2π less the generator's angle, given back by the
    // lift-off (1.62 s: the next set waited for the leg's touchdown too)
    let lead = TAU - generated(0.9).angle_rad;
    let left = stance.end_s - 0.9;
    assert!((stance.end_s - 1.62).abs() < 2e-3, "{stance:?}");
    let r = at[&1250];
    let g = generated(1.25);
    let expected = lead * (stance.end_s - 1.25) / left;
    assert!((r.angle_rad - g.angle_rad - expected).abs() < 1e-9, "{r:?}");
    assert!((r.rate_rad_s - g.rate_rad_s + lead / left).abs() < 1e-9);
    assert!(
        (at[&901].angle_rad - TAU).abs() < 1e-2,
        "continuous at the touch"
    );
}
