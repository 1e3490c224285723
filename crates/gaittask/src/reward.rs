//! The rewards of the learning task (thesis Section 4-1-3, Table 4-1), each a pure function
//! of one sample interval's record ([`hexsim::Interval`], summed by hexsim's measures): the
//! weighted average of velocity and power (Eq. 4-17), the specific resistance (Eq. 4-21) and
//! the speed-weighted specific resistance (Eq. 4-22), averaged over the interval (Eq. 5-1),
//! and gaitlab's cost of transport with a velocity floor, each with its body-contact penalty.
//! docs/learning.md says why the thesis's ratio rewards fail and what the cost of transport
//! does instead. A new reward is a type implementing [`Reward`]; to be chosen by a
//! configuration's `[reward] kind` it is a variant of [`RewardConfig`] and its branch of
//! `RewardConfig`'s `evaluate`.

use hexsim::Interval;
use serde::{Deserialize, Serialize};

/// The reward function (Section 4-1-3, Table 4-1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RewardConfig {
    /// `α (ẋ − ẋ_min)/(ẋ_max − ẋ_min) + (1 − α)(P_max − P)/(P_max − P_min)` (Eq. 4-17).
    WeightedAverage {
        /// Weight of the velocity α (Table 5-4: 1).
        alpha: f64,
        /// ẋ_min (m/s), Table 4-1: 0.
        #[serde(default)]
        x_dot_min: f64,
        /// ẋ_max (m/s); absent: 0.5 m / τ_g (Eq. 4-13, Table 4-1).
        #[serde(default)]
        x_dot_max: Option<f64>,
        /// P_min (W), Table 4-1: 24 W.
        #[serde(default = "default_p_min")]
        p_min: f64,
        /// P_max (W), Table 4-1: 384 W.
        #[serde(default = "default_p_max")]
        p_max: f64,
        /// Reward of a sample in which the body touched the ground (Eq. 4-17: −1).
        #[serde(default = "default_wa_penalty")]
        penalty: f64,
    },
    /// `−P / (m g ẋ)` (Eq. 4-21); penalty −100.
    SpecificResistance {
        #[serde(default = "default_sr_penalty")]
        /// Reward of a sample in which the body touched the ground.
        penalty: f64,
    },
    /// The cost of transport of the interval with a velocity floor `ẋ_f`:
    /// `−E / (m g max(d, ẋ_f T)) − λ max(0, ẋ_f − d/T) / ẋ_f`, `E` the interval's electrical
    /// energy, `d` its forward distance, `T` its duration. A ratio of the interval's sums, not
    /// a mean of instantaneous ratios (the thesis's Eq. 4-21 divides by a velocity that
    /// passes through zero within every stride); the floor keeps the ratio bounded as the
    /// robot slows, and the shortfall term `λ` makes standing still or walking backwards
    /// cost more than walking.
    CostOfTransport {
        /// ẋ_f (m/s), range (0, 10]; default 0.1.
        #[serde(default = "default_velocity_floor")]
        velocity_floor_m_s: f64,
        /// λ, the cost of a full shortfall of the floor (cost-of-transport units), range
        /// [0, 1000]; default 10.
        #[serde(default = "default_shortfall")]
        shortfall_penalty: f64,
        /// Reward of a sample in which the body touched the ground; default −20.
        #[serde(default = "default_cot_penalty")]
        penalty: f64,
    },
    /// `−P / (m g ẋ³)` (Eq. 4-22); penalty −10000.
    SpeedWeightedSpecificResistance {
        #[serde(default = "default_swsr_penalty")]
        /// Reward of a sample in which the body touched the ground.
        penalty: f64,
    },
}

fn default_p_min() -> f64 {
    24.0
}
fn default_p_max() -> f64 {
    384.0
}
fn default_wa_penalty() -> f64 {
    -1.0
}
fn default_sr_penalty() -> f64 {
    -100.0
}
fn default_velocity_floor() -> f64 {
    0.1
}
fn default_shortfall() -> f64 {
    10.0
}
fn default_cot_penalty() -> f64 {
    -20.0
}
fn default_swsr_penalty() -> f64 {
    -10_000.0
}

impl Default for RewardConfig {
    /// Experiment 1: velocity only (α = 1).
    fn default() -> Self {
        Self::WeightedAverage {
            alpha: 1.0,
            x_dot_min: 0.0,
            x_dot_max: None,
            p_min: default_p_min(),
            p_max: default_p_max(),
            penalty: default_wa_penalty(),
        }
    }
}

/// A sample interval's reward and the terms it is made of (the weighted average's two terms,
/// zero for the other rewards).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardTerms {
    /// The reward r_k: the penalty where the body touched the ground.
    pub reward: f64,
    /// `(ẋ − ẋ_min)/(ẋ_max − ẋ_min)` of the weighted average.
    pub velocity_term: f64,
    /// `(P_max − P)/(P_max − P_min)` of the weighted average.
    pub power_term: f64,
}

impl RewardTerms {
    /// The terms of an interval within the episode's warm-up: no reward, unless the body
    /// touched the ground (then the penalty stands).
    pub fn in_warm_up(self, body_touched: bool) -> Self {
        if body_touched {
            self
        } else {
            Self {
                reward: 0.0,
                ..self
            }
        }
    }
}

impl RewardConfig {
    /// Each kind of reward with its defaults.
    pub fn all_defaults() -> [Self; 4] {
        [
            Self::default(),
            Self::SpecificResistance {
                penalty: default_sr_penalty(),
            },
            Self::CostOfTransport {
                velocity_floor_m_s: default_velocity_floor(),
                shortfall_penalty: default_shortfall(),
                penalty: default_cot_penalty(),
            },
            Self::SpeedWeightedSpecificResistance {
                penalty: default_swsr_penalty(),
            },
        ]
    }

    /// The kind's name, as `[reward] kind` spells it.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::WeightedAverage { .. } => "weighted_average",
            Self::SpecificResistance { .. } => "specific_resistance",
            Self::CostOfTransport { .. } => "cost_of_transport",
            Self::SpeedWeightedSpecificResistance { .. } => "speed_weighted_specific_resistance",
        }
    }

    /// Checks the ranges: α in [0, 1], ẋ_min < ẋ_max, 0 ≤ P_min < P_max, finite penalties.
    pub fn validate(&self) -> anyhow::Result<()> {
        match *self {
            Self::WeightedAverage {
                alpha,
                x_dot_min,
                x_dot_max,
                p_min,
                p_max,
                ..
            } => {
                anyhow::ensure!(
                    (0.0..=1.0).contains(&alpha),
                    "reward.alpha = {alpha:?}: expected a weight in [0, 1]"
                );
                if let Some(max) = x_dot_max {
                    anyhow::ensure!(
                        x_dot_min.is_finite() && max.is_finite() && x_dot_min < max,
                        "reward.x_dot_min = {x_dot_min:?}, x_dot_max = {max:?}: expected finite velocities (m/s) with x_dot_min < x_dot_max"
                    );
                }
                anyhow::ensure!(
                    x_dot_min.is_finite(),
                    "reward.x_dot_min = {x_dot_min:?}: expected a velocity (m/s)"
                );
                anyhow::ensure!(
                    p_min.is_finite() && p_max.is_finite() && 0.0 <= p_min && p_min < p_max,
                    "reward.p_min = {p_min:?}, p_max = {p_max:?}: expected powers (W) with 0 <= p_min < p_max"
                );
            }
            Self::SpecificResistance { .. } | Self::SpeedWeightedSpecificResistance { .. } => {}
            Self::CostOfTransport {
                velocity_floor_m_s,
                shortfall_penalty,
                ..
            } => {
                anyhow::ensure!(
                    velocity_floor_m_s > 0.0 && velocity_floor_m_s <= 10.0,
                    "reward.velocity_floor_m_s = {velocity_floor_m_s:?}: expected a velocity in (0, 10] m/s"
                );
                anyhow::ensure!(
                    (0.0..=1000.0).contains(&shortfall_penalty),
                    "reward.shortfall_penalty = {shortfall_penalty:?}: expected [0, 1000]"
                );
            }
        }
        let penalty = self.penalty();
        anyhow::ensure!(
            penalty.is_finite(),
            "reward.penalty = {penalty:?}: expected a finite reward"
        );
        Ok(())
    }
}

/// A reward: what one sample interval of an episode earns, a pure function of its record
/// (Eq. 5-1 averages it over the interval). [`RewardConfig`]'s kinds are the configuration's;
/// any other type implementing it can be given to [`crate::task::TaskSettings`].
pub trait Reward: std::fmt::Debug + Send + Sync {
    /// The reward of the sample interval `interval` of a gait whose ground time is
    /// `ground_time_s` (s), with its terms.
    fn evaluate(&self, interval: &Interval, ground_time_s: f64) -> RewardTerms;

    /// The reward of a sample interval in which the body touched the ground (and of a
    /// forbidden action).
    fn penalty(&self) -> f64;
}

impl Reward for RewardConfig {
    fn penalty(&self) -> f64 {
        match *self {
            Self::WeightedAverage { penalty, .. }
            | Self::SpecificResistance { penalty }
            | Self::SpeedWeightedSpecificResistance { penalty }
            | Self::CostOfTransport { penalty, .. } => penalty,
        }
    }

    /// The default ẋ_max is half a metre per ground time (Eq. 4-13).
    fn evaluate(&self, interval: &Interval, ground_time_s: f64) -> RewardTerms {
        let (mut velocity_term, mut power_term) = (0.0, 0.0);
        let value = match *self {
            Self::WeightedAverage {
                alpha,
                x_dot_min,
                x_dot_max,
                p_min,
                p_max,
                ..
            } => {
                let x_dot_max = x_dot_max.unwrap_or(0.5 / ground_time_s);
                velocity_term = (interval.mean_velocity() - x_dot_min) / (x_dot_max - x_dot_min);
                power_term = (p_max - interval.mean_power()) / (p_max - p_min);
                alpha * velocity_term + (1.0 - alpha) * power_term
            }
            Self::SpecificResistance { .. } => {
                -(interval.specific_resistance_s / interval.duration_s)
            }
            Self::SpeedWeightedSpecificResistance { .. } => {
                -(interval.speed_weighted_specific_resistance_s / interval.duration_s)
            }
            Self::CostOfTransport {
                velocity_floor_m_s: floor,
                shortfall_penalty,
                ..
            } => {
                let distance = interval.distance_m.max(floor * interval.duration_s);
                let cost = interval.energy_j / (interval.weight_n * distance);
                let shortfall = (floor - interval.mean_velocity()).max(0.0) / floor;
                -cost - shortfall_penalty * shortfall
            }
        };
        RewardTerms {
            reward: if interval.body_touched {
                self.penalty()
            } else {
                value
            },
            velocity_term,
            power_term,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 0.8 s at 0.2 m/s and 100 W, ẋ constant, of a robot of weight 100 N.
    fn interval(body_touched: bool) -> Interval {
        Interval {
            duration_s: 0.8,
            distance_m: 0.16,
            energy_j: 80.0,
            specific_resistance_s: 0.8 * 100.0 / (100.0 * 0.2),
            speed_weighted_specific_resistance_s: 0.8 * 100.0 / (100.0 * 0.2f64.powi(3)),
            body_touched,
            weight_n: 100.0,
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn weighted_average_of_velocity_and_power() {
        let wa = |alpha| RewardConfig::WeightedAverage {
            alpha,
            x_dot_min: 0.0,
            x_dot_max: None,
            p_min: 24.0,
            p_max: 384.0,
            penalty: -1.0,
        };
        // ground time 1 s: ẋ_max = 0.5 m/s, so the velocity term is 0.2 / 0.5
        let t = wa(1.0).evaluate(&interval(false), 1.0);
        assert!(close(t.velocity_term, 0.4) && close(t.reward, 0.4), "{t:?}");
        assert!(close(t.power_term, (384.0 - 100.0) / 360.0));
        let half = wa(0.5).evaluate(&interval(false), 1.0);
        assert!(close(half.reward, 0.5 * 0.4 + 0.5 * 284.0 / 360.0));
        assert_eq!(wa(1.0).evaluate(&interval(true), 1.0).reward, -1.0);
    }

    #[test]
    fn specific_resistances_are_the_interval_means_negated() {
        let sr = RewardConfig::SpecificResistance { penalty: -100.0 };
        assert!(close(sr.evaluate(&interval(false), 1.0).reward, -5.0));
        assert_eq!(sr.evaluate(&interval(true), 1.0).reward, -100.0);
        let swsr = RewardConfig::SpeedWeightedSpecificResistance { penalty: -10_000.0 };
        assert!(close(swsr.evaluate(&interval(false), 1.0).reward, -125.0));
        let t = swsr.evaluate(&interval(true), 1.0);
        assert_eq!(
            (t.reward, t.velocity_term, t.power_term),
            (-10_000.0, 0.0, 0.0)
        );
    }

    #[test]
    fn a_warm_up_interval_earns_only_the_penalty() {
        let r = RewardConfig::default();
        assert_eq!(
            r.evaluate(&interval(false), 1.0).in_warm_up(false).reward,
            0.0
        );
        assert_eq!(
            r.evaluate(&interval(true), 1.0).in_warm_up(true).reward,
            -1.0
        );
    }

    #[test]
    fn cost_of_transport_with_a_velocity_floor() {
        let cot = |floor| RewardConfig::CostOfTransport {
            velocity_floor_m_s: floor,
            shortfall_penalty: 10.0,
            penalty: -20.0,
        };
        // 80 J over 0.16 m at 100 N: 5; above the floor nothing else
        assert!(close(cot(0.1).evaluate(&interval(false), 1.0).reward, -5.0));
        // a floor of 0.4 m/s: the distance counts as 0.32 m, and half the floor is missing
        assert!(close(
            cot(0.4).evaluate(&interval(false), 1.0).reward,
            -80.0 / (100.0 * 0.32) - 10.0 * 0.5
        ));
        // backwards: bounded, and worse than standing still
        let mut back = interval(false);
        back.distance_m = -0.16;
        let still = Interval {
            distance_m: 0.0,
            ..interval(false)
        };
        let (b, s) = (
            cot(0.1).evaluate(&back, 1.0).reward,
            cot(0.1).evaluate(&still, 1.0).reward,
        );
        assert!(b.is_finite() && b < s && s < -5.0, "{b} {s}");
        assert_eq!(cot(0.1).evaluate(&interval(true), 1.0).reward, -20.0);
        assert!(cot(0.0).validate().is_err() && cot(0.1).validate().is_ok());
    }
}
