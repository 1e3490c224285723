//! The task's return without the body-contact penalty (`Environment::
//! unpenalized_average_reward`, which Bayesian optimisation's `unpenalized_returns` models):
//! the reward's own average where the body keeps the margin, and where the margin penalises
//! every interval, the average of what the intervals would have earned.

use std::path::Path;

use enac::{Environment, run_deterministic};
use gaittask::experiment::{Compiled, ExperimentConfig};
use gaittask::task::Starts;

/// Experiment 1's task (velocity reward, α = 1), 4.8 s episodes, with the learner's margin
/// `margin_m`; the thesis walk's episode from the nominal start: its average reward, the
/// unpenalized one, and each interval's velocity term.
fn walk(margin_m: f64) -> (f64, Option<f64>, Vec<f64>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/exp1-flat.toml");
    let mut c = ExperimentConfig::load(&path).unwrap();
    c.scenario.episode.duration_s = 4.8;
    c.experiment.body_margin_m = margin_m;
    let compiled = Compiled::new(&c).unwrap();
    let mut env = compiled.env(Starts::Nominal).unwrap();
    let out = run_deterministic(&mut env, &c.initial_policy().unwrap(), 0).unwrap();
    let terms = out.infos.iter().map(|i| i.velocity_term).collect();
    (
        out.record.average_reward,
        env.unpenalized_average_reward(),
        terms,
    )
}

#[test]
fn the_unpenalized_return_is_the_reward_without_the_margins_penalty() {
    // the walk keeps its body about 110 mm clear: nothing is penalised
    let (reward, unpenalized, _) = walk(0.015);
    assert!(reward > 0.2, "{reward}");
    assert_eq!(unpenalized, Some(reward));
    // with a margin of 0.5 m every interval gets the penalty; without it, its velocity term
    let (reward, unpenalized, terms) = walk(0.5);
    assert_eq!(reward, -1.0);
    let mean = terms.iter().sum::<f64>() / terms.len() as f64;
    let unpenalized = unpenalized.unwrap();
    assert!(
        (unpenalized - mean).abs() < 1e-12,
        "{unpenalized} against {mean}"
    );
    assert!(unpenalized > 0.2, "{unpenalized}");
}
