//! Gait switching decided by the ground (beyond the thesis: its Section 4-1 leaves the choice
//! of gait to a supervisor it does not build): while the ground ahead of the body is rough the
//! scheduler runs the rule's gait, elsewhere the plan's first one, each switch from the first
//! cycle that has not begun (`Scheduler::switch`, Lopes et al. 2010).

use std::sync::Arc;

use gait::{GaitModel, Scheduler};
use hexsim::Terrain;

/// `[gait.terrain_switch]` on a built terrain.
#[derive(Debug, Clone)]
pub struct TerrainRule {
    /// The gait on rough ground.
    pub rough: GaitModel,
    /// The ground.
    pub terrain: Arc<Terrain>,
    /// Rough: the highest and lowest ground within `ahead_m` differ by more than this (m).
    pub roughness_m: f64,
    /// How far ahead of the body's centre the ground is looked at (m).
    pub ahead_m: f64,
}

impl TerrainRule {
    /// Whether the ground from `x_m` to `ahead_m` in front of it is rough.
    pub fn is_rough(&self, x_m: f64) -> bool {
        let (low, high) = self.terrain.height_range(x_m, x_m + self.ahead_m);
        high - low > self.roughness_m
    }
}

/// The rule at work: which gait it asked for last and when it may ask again.
#[derive(Debug, Clone)]
pub struct TerrainSwitcher {
    rule: TerrainRule,
    smooth: GaitModel,
    on_rough: bool,
    /// The cycle of the last switch: the next waits until the cycle after it has begun, so
    /// that every gait runs a whole cycle.
    last_switch: Option<i64>,
}

impl TerrainSwitcher {
    /// The rule, starting in `smooth` (the plan's first gait).
    pub fn new(rule: TerrainRule, smooth: GaitModel) -> Self {
        Self {
            rule,
            smooth,
            on_rough: false,
            last_switch: None,
        }
    }

    /// The gait to switch to at `t_s` with the body's centre at `x_m`, if the ground asks for
    /// another one and the last switch has had its whole cycle.
    pub fn decide(&mut self, scheduler: &Scheduler, t_s: f64, x_m: f64) -> Option<GaitModel> {
        let rough = self.rule.is_rough(x_m);
        if rough == self.on_rough {
            return None;
        }
        if let Some(k) = self.last_switch {
            let settled = scheduler
                .cycle(k + 1)
                .is_ok_and(|c| c.first_liftoff() <= t_s);
            if !settled {
                return None;
            }
        }
        self.on_rough = rough;
        Some(if rough {
            self.rule.rough.clone()
        } else {
            self.smooth.clone()
        })
    }

    /// The switch went in from cycle `k`.
    pub fn switched_at(&mut self, k: i64) {
        self.last_switch = Some(k);
    }
}
