//! Deterministic evaluations: a policy's mean action from the nominal start (the handed-over
//! policy's return), and an episode recorded for the report.

use crate::experiment::compiled::Compiled;
use crate::experiment::config::ExperimentConfig;
use crate::experiment::record::Evaluation;
use crate::experiment::timing::Stopwatch;

use std::cell::RefCell;

use enac::{GaussianPolicy, PolicyParams, Verdict};

use crate::task::{STATE_NAMES, Starts};

/// Evaluates the deterministic policy from the nominal start (Table 5-3) on the task of
/// `compiled`.
pub fn evaluate(compiled: &Compiled, policy: &GaussianPolicy) -> anyhow::Result<Evaluation> {
    evaluate_from(compiled, policy, None)
}

/// Evaluates the deterministic policy from the nominal start (`start` none) or from the
/// random start of seed `start` (Section 5-1).
pub fn evaluate_from(
    compiled: &Compiled,
    policy: &GaussianPolicy,
    start: Option<u64>,
) -> anyhow::Result<Evaluation> {
    let mut env = compiled.env(match start {
        Some(_) => Starts::Random,
        None => Starts::Nominal,
    })?;
    let out = enac::run_deterministic(&mut env, policy, start.unwrap_or(0))?;
    let m = env.measures();
    Ok(Evaluation {
        average_return: out.record.average_reward,
        mean_velocity: m.mean_velocity,
        mean_power: m.mean_power,
        steady_power: m.steady_power,
        specific_resistance: m.specific_resistance,
        cost_of_transport: m.cost_of_transport,
        body_touched: m.body_touched,
        min_body_clearance_m: m.min_body_clearance,
        constraint_violations: out.infos.iter().filter(|i| i.constraint_violated).count(),
        actions: out.actions.iter().map(|a| [a[0], a[1]]).collect(),
        timing: compiled
            .task
            .learn_timing
            .then(|| out.actions.first().map(|a| [a[2], a[3]]))
            .flatten(),
    })
}

/// The deterministic evaluations of one run, each policy's remembered (an evaluation is a
/// function of the policy alone): the safeguard's accepted trial and the record after the
/// update are the same episode, and Bayesian optimisation's hand-over returns to policies
/// it handed over before (the main job's 30 runs, before their final exploitation, handed
/// over 307 policies and changed the one handed over 443 times: 473 evaluations with only
/// the last kept).
/// The last [`REMEMBERED`] are kept; an evaluation not among them is simulated again, to the
/// same bits.
pub(super) struct Evaluator<'a> {
    pub(super) config: &'a ExperimentConfig,
    pub(super) compiled: &'a Compiled,
    pub(super) seen: RefCell<Vec<(PolicyParams, Evaluation)>>,
    /// The time its episodes took.
    pub(super) watch: Stopwatch,
}

/// How many of a run's evaluations [`Evaluator`] keeps: a main job's run hands over at most
/// 60 policies.
const REMEMBERED: usize = 64;

impl Evaluator<'_> {
    pub(super) fn evaluate(&self, policy: &GaussianPolicy) -> anyhow::Result<Evaluation> {
        let params = policy.params();
        if let Some((_, e)) = self.seen.borrow().iter().rev().find(|(p, _)| *p == params) {
            return Ok(e.clone());
        }
        let e = self.watch.time(|| evaluate(self.compiled, policy))?;
        let mut seen = self.seen.borrow_mut();
        if seen.len() == REMEMBERED {
            seen.remove(0);
        }
        seen.push((params, e.clone()));
        Ok(e)
    }

    /// The safeguard's verdict: the deterministic return, unacceptable where the simulation
    /// blew up, the body touched the ground or the action broke φ_t < φ_l.
    pub(super) fn verdict(&self, policy: &GaussianPolicy) -> Verdict {
        match self.evaluate(policy) {
            Ok(e) => Verdict {
                value: e.average_return,
                failure: if e.body_touched {
                    Some("the body touched the ground".into())
                } else if e.min_body_clearance_m < self.config.experiment.body_margin_m {
                    Some(format!(
                        "the body came within {:.1} mm of the ground (margin {:.1} mm)",
                        1e3 * e.min_body_clearance_m,
                        1e3 * self.config.experiment.body_margin_m
                    ))
                } else if e.constraint_violations > 0 {
                    Some(format!(
                        "phi_t >= phi_l at {} samples",
                        e.constraint_violations
                    ))
                } else {
                    None
                },
            },
            Err(err) => Verdict {
                value: f64::NAN,
                failure: Some(format!("{err:#}")),
            },
        }
    }
}

/// An episode of a deterministic policy from the nominal start, recorded: the trajectory
/// (`trajectory.csv` columns, every 20 ms) and the samples (time, actions, reward, the eight
/// observed states).
pub fn record_episode(
    config: &ExperimentConfig,
    policy: &GaussianPolicy,
) -> anyhow::Result<(String, String)> {
    let mut env = Compiled::new(config)?.env(Starts::Nominal)?.recording(0.02);
    let out = enac::run_deterministic(&mut env, policy, 0)?;
    let mut samples = format!("t,phi_l,phi_t,reward,{}\n", STATE_NAMES.join(","));
    for (k, (s, a)) in out.observations.iter().zip(&out.actions).enumerate() {
        let t = k.checked_sub(1).map_or(0.0, |j| out.infos[j].t_s);
        let states: Vec<String> = s.iter().map(|x| format!("{x:.6}")).collect();
        samples.push_str(&format!(
            "{t:.4},{:.6},{:.6},{:.6},{}\n",
            a[0],
            a[1],
            out.rewards[k],
            states.join(",")
        ));
    }
    Ok((env.take_trajectory().expect("recording"), samples))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Experiment 1's task with 1.6 s episodes (two samples).
    fn config() -> ExperimentConfig {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/exp1-flat.toml");
        let mut c = ExperimentConfig::load(&path).unwrap();
        c.scenario.episode.duration_s = 1.6;
        c
    }

    #[test]
    fn a_policy_evaluated_before_is_not_simulated_again() {
        let c = config();
        let compiled = Compiled::new(&c).unwrap();
        let evaluator = Evaluator {
            config: &c,
            compiled: &compiled,
            seen: RefCell::new(Vec::new()),
            watch: Stopwatch::default(),
        };
        let at = |phi_l: f64| {
            c.initial_policy()
                .unwrap()
                .with_weights(&[phi_l, -0.4])
                .unwrap()
        };
        let first = evaluator.evaluate(&at(0.4)).unwrap();
        let other = evaluator.evaluate(&at(0.6)).unwrap();
        assert_ne!(first, other);
        // back to the first: remembered, and what a simulation gives
        assert_eq!(evaluator.evaluate(&at(0.4)).unwrap(), first);
        assert_eq!(evaluator.seen.borrow().len(), 2);
        assert_eq!(evaluate(&compiled, &at(0.4)).unwrap(), first);
        // the oldest is forgotten beyond REMEMBERED, and simulated again to the same result
        for k in 0..REMEMBERED {
            evaluator.evaluate(&at(0.7 + 0.001 * k as f64)).unwrap();
        }
        let seen = evaluator.seen.borrow().len();
        assert_eq!(seen, REMEMBERED);
        assert!(
            !evaluator
                .seen
                .borrow()
                .iter()
                .any(|(p, _)| *p == at(0.4).params())
        );
        assert_eq!(evaluator.evaluate(&at(0.4)).unwrap(), first);
    }
}
