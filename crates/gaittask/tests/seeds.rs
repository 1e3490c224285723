//! The start seeds Bayesian optimisation's episodes use are those `bayes_episode_seeds` gives
//! (what bench/bench_peers.py hands the Python peers, so that they start where it does).

use std::path::Path;

use gaittask::experiment::{ExperimentConfig, LearnerRecord, bayes_episode_seeds, run_one};

#[test]
fn bayes_episodes_start_from_the_seeds_given_to_peers() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/exp1-flat.toml");
    let mut c = ExperimentConfig::load(&path).unwrap();
    c.scenario.episode.duration_s = 1.6;
    c.experiment.updates = 4;
    c.experiment.episode_budget = None;
    c.experiment.reference_check = false;
    c.experiment.landscape = None;
    let record = run_one(&c, 2, None, |_| {}).unwrap();
    let used: Vec<u64> = record
        .learner
        .iter()
        .map(|r| match r {
            LearnerRecord::Bayes(b) => b.episodes[0].seed,
            other => panic!("not Bayesian optimisation: {other:?}"),
        })
        .collect();
    assert_eq!(used, bayes_episode_seeds(c.experiment.seed, 2, 4));
    assert_ne!(used, bayes_episode_seeds(c.experiment.seed, 3, 4));
}
