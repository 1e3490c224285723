//! The gait plan of an episode (the thesis's Section 2-2-2, the Switching Max-Plus-linear
//! model's gait switching): the first gait, the switches on schedule, and the options of
//! event feedback (Figure 2-5) and of the transition's references (docs/future-work.md).

use gait::{GaitModel, Scheduler};

use crate::terrain_rule::TerrainRule;

/// The gaits of an episode: the first, the switches `(from time, gait)` in time order, and
/// whether actual touchdowns are fed back.
#[derive(Debug, Clone)]
pub struct GaitPlan {
    /// The gait at the start.
    pub initial: GaitModel,
    /// Each applies from the first cycle whose first lift-off is at or after its time (s).
    pub switches: Vec<(f64, GaitModel)>,
    /// Feed actual touchdowns and lift-offs back ([`super::Controller::observe_contacts`]).
    pub feedback: bool,
    /// With feedback, the longest an event is waited for (s): a leg that has not landed by
    /// then counts as landed, a lift-off is no longer held, so that a leg that cannot reach
    /// the ground (over a dip, or the body held too high) or leave it does not stop the gait.
    pub max_delay_s: f64,
    /// With feedback, the rate (rad/s) at which a leg still in the air after its scheduled
    /// touchdown seeks the ground (`Late::seeking`); None: its stance's rate
    /// (`Late::lead`).
    pub seek_rate_rad_s: Option<f64>,
    /// Through each switch's transition the legs on the ground turn at one common rate
    /// ([`crate::transition::CommonStance`]); false: each stance is the generator's (Eq. 2-72).
    pub common_stance_rate: bool,
    /// Each leg's event angles shift by where its tip last met the ground
    /// ([`crate::landing::Landing`]), so that it lands on schedule; false: the generator's
    /// angles.
    pub land_on_schedule: bool,
    /// Switching decided by the ground ahead ([`TerrainRule`]); None: only `switches`.
    pub terrain_rule: Option<TerrainRule>,
}

impl GaitPlan {
    /// The plan's schedule before any feedback: the first gait's steady state, each switch
    /// from the first cycle whose first lift-off is at or after its time.
    pub fn open_loop(&self) -> Scheduler {
        let mut scheduler = Scheduler::new(self.initial.clone());
        for (at_s, gait) in &self.switches {
            // the plan's times are finite and its gaits valid and of the same legs
            scheduler.extend_until(*at_s).expect("a finite switch time");
            let mut k = scheduler.first_cycle() + 1;
            while scheduler
                .cycle(k)
                .map_or(true, |c| c.first_liftoff() < *at_s)
            {
                if k >= scheduler.last_cycle() {
                    scheduler
                        .extend_to_cycle(k + 1)
                        .expect("a valid gait model");
                }
                k += 1;
            }
            scheduler
                .switch(gait.clone(), k)
                .expect("the plan's gaits have the robot's legs");
            // the stances a switch's transition can overlap end by the cycle after it
            scheduler
                .extend_to_cycle(k + 1)
                .expect("a valid gait model");
        }
        scheduler
    }

    /// One gait throughout, open loop (the thesis).
    pub fn fixed(gait: GaitModel) -> Self {
        Self {
            initial: gait,
            switches: Vec::new(),
            feedback: false,
            max_delay_s: 0.5,
            seek_rate_rad_s: None,
            common_stance_rate: false,
            land_on_schedule: false,
            terrain_rule: None,
        }
    }
}
