//! The rows of docs/architecture.md's "where a new piece goes" for a learner, a reward and a
//! terrain, each checked by adding a throwaway piece in the one place the row names and
//! using it as the shipped ones are used: a learner is a type implementing `enac::Learner`
//! (run by `enac::Executor`), a reward a type implementing `gaittask::reward::Reward`
//! (given to `TaskSettings`), a terrain a `hexsim::Profile` generator (a `hexsim::Terrain`
//! under the simulator). The three meet in one run: the throwaway learner learns the
//! throwaway reward on the throwaway ground.

use std::path::Path;
use std::sync::Arc;

use enac::{
    EpisodeRecord, Executor, GaussianPolicy, LearnError, Learner, Observer, UpdateId, UpdateStats,
    run_deterministic,
};
use gaittask::experiment::ExperimentConfig;
use gaittask::reward::{Reward, RewardTerms};
use gaittask::task::{HexapodEnv, StepInfo, TaskSettings};
use hexsim::{Interval, LegKinematics, Model, Profile, Terrain};
use serde::{Deserialize, Serialize};

/// A throwaway reward: the forward distance of the sample interval (m).
#[derive(Debug)]
struct Distance;

impl Reward for Distance {
    fn evaluate(&self, interval: &Interval, _ground_time_s: f64) -> RewardTerms {
        RewardTerms {
            reward: if interval.body_touched {
                self.penalty()
            } else {
                interval.distance_m
            },
            velocity_term: 0.0,
            power_term: 0.0,
        }
    }

    fn penalty(&self) -> f64 {
        -1.0
    }
}

/// A throwaway terrain generator: a sine wave of `amplitude_m` and `wavelength_m` from x = 0
/// to 3 m, a point every centimetre.
fn waves(amplitude_m: f64, wavelength_m: f64) -> Profile {
    let points: Vec<(f64, f64)> = (0..=300)
        .map(|i| {
            let x = i as f64 * 0.01;
            (
                x,
                amplitude_m * (std::f64::consts::TAU * x / wavelength_m).sin(),
            )
        })
        .collect();
    Profile::new(&points).unwrap()
}

/// A throwaway learner: each update tries the mean moved by one σ along one weight in turn
/// (up, then down at the next visit), one deterministic episode a try, and keeps the move
/// where its return beats the best so far.
struct CoordinateSearch;

#[derive(Debug, Clone, Serialize, Deserialize)]
struct SearchRecord {
    episodes: Vec<EpisodeRecord>,
    best: f64,
}

impl UpdateStats for SearchRecord {
    fn episodes(&self) -> &[EpisodeRecord] {
        &self.episodes
    }
    fn converged(&self) -> bool {
        false
    }
}

impl Learner for CoordinateSearch {
    type Record = SearchRecord;

    fn update<E: enac::Environment>(
        &self,
        env: &mut E,
        policy: &mut GaussianPolicy,
        id: UpdateId,
        previous: Option<&SearchRecord>,
        _observer: &mut impl Observer<E::Info, SearchRecord>,
    ) -> Result<SearchRecord, LearnError<E::Error>> {
        let failed = |source| LearnError::Environment {
            update: id.update,
            episode: 0,
            source,
        };
        let best = match previous {
            Some(p) => p.best,
            None => {
                run_deterministic(env, policy, 0)
                    .map_err(failed)?
                    .record
                    .average_reward
            }
        };
        let n = policy.weights().len();
        let (i, sign) = (
            id.update % n,
            if (id.update / n).is_multiple_of(2) {
                1.0
            } else {
                -1.0
            },
        );
        let mut weights = policy.weights().to_vec();
        weights[i] += sign * policy.weight_scale()[i];
        let trial = policy.with_weights(&weights).expect("same length");
        let out = run_deterministic(env, &trial, 0).map_err(failed)?;
        let value = out.record.average_reward;
        if value > best {
            *policy = trial;
        }
        Ok(SearchRecord {
            episodes: vec![out.record],
            best: best.max(value),
        })
    }
}

/// The executor's observer: it watches nothing and accepts every trial.
struct Quiet;
impl enac::Judge for Quiet {}
impl Observer<StepInfo, SearchRecord> for Quiet {}

/// Experiment 1's task with 4.8 s episodes, with `reward`.
fn task(reward: Arc<dyn Reward>) -> (ExperimentConfig, TaskSettings) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/exp1-flat.toml");
    let mut c = ExperimentConfig::load(&path).unwrap();
    c.scenario.episode.duration_s = 4.8;
    let mut settings = c.task().unwrap();
    settings.reward = reward;
    (c, settings)
}

fn env_on(terrain: Terrain, settings: TaskSettings) -> HexapodEnv {
    let model = Arc::new(Model::new(Default::default()).unwrap());
    HexapodEnv::new(
        model,
        Arc::new(terrain),
        settings,
        gaittask::task::Starts::Nominal,
    )
    .unwrap()
}

/// The throwaway reward is what every sample interval earns: its distance, the interval's
/// mean velocity times its duration (past the warm-up, where the task gives none).
#[test]
fn a_new_reward_is_one_type() {
    let (c, settings) = task(Arc::new(Distance));
    let warm_up = settings.episode.warm_up_s;
    let mut env = env_on(Terrain::flat(), settings);
    let policy = c.initial_policy().unwrap();
    let out = run_deterministic(&mut env, &policy, 0).unwrap();
    let mut start = 0.0;
    let mut checked = 0;
    for (info, &reward) in out.infos.iter().zip(&out.rewards) {
        assert!(!info.body_touched);
        let distance = info.mean_velocity * (info.t_s - start);
        if info.t_s > warm_up {
            assert!(
                (reward - distance).abs() < 1e-9,
                "{reward} against {distance}"
            );
            checked += 1;
        } else {
            assert_eq!(reward, 0.0);
        }
        start = info.t_s;
    }
    assert!(checked >= 2, "{checked} intervals past the warm-up");
    assert!(out.record.average_reward > 0.0);
}

/// The throwaway ground is the ground the simulator walks on: the same gait on it walks
/// otherwise than on flat ground, and the tips it puts down stand on the waves.
#[test]
fn a_new_terrain_is_one_generator() {
    let ground = waves(0.01, 0.4);
    assert!((ground.height(0.1) - 0.01).abs() < 1e-12);
    let (c, settings) = task(Arc::new(Distance));
    let policy = c.initial_policy().unwrap();
    let mut on_waves = env_on(Terrain::Profile(ground.clone()), settings.clone());
    let mut on_flat = env_on(Terrain::flat(), settings);
    let waved = run_deterministic(&mut on_waves, &policy, 0).unwrap();
    let flat = run_deterministic(&mut on_flat, &policy, 0).unwrap();
    assert_ne!(waved.rewards, flat.rewards);
    let state = on_waves.state();
    let model = on_waves.simulator().model();
    let standing: Vec<f64> = (0..hexsim::N_LEGS)
        .filter(|&i| state.anchors[i].is_some())
        .map(|i| LegKinematics::new(model, &state.q, &state.v, i).tip)
        .inspect(|tip| assert!((tip.y - ground.height(tip.x)).abs() < 5e-3, "{tip:?}"))
        .map(|tip| tip.y)
        .collect();
    assert!(!standing.is_empty());
    assert!(standing.iter().any(|y| y.abs() > 1e-3), "{standing:?}");
}

/// The throwaway learner runs under the executor as the shipped ones do, on the throwaway
/// reward and ground, and improves the return it is given.
#[test]
fn a_new_learner_is_one_type() {
    let (c, settings) = task(Arc::new(Distance));
    let mut env = env_on(Terrain::Profile(waves(0.01, 0.4)), settings);
    let mut policy = c.initial_policy().unwrap();
    let start = policy.weights().to_vec();
    let mut history = Vec::new();
    let executor = Executor {
        max_updates: 4,
        ..Executor::default()
    };
    executor
        .run(
            &CoordinateSearch,
            &mut env,
            &mut policy,
            1,
            &mut history,
            &mut Quiet,
        )
        .unwrap();
    assert_eq!(history.len(), 4);
    let first = run_deterministic(&mut env, &c.initial_policy().unwrap(), 0).unwrap();
    let best = history.last().unwrap().best;
    assert!(best > first.record.average_reward, "{best}");
    assert_ne!(policy.weights(), &start[..]);
    let last = run_deterministic(&mut env, &policy, 0).unwrap();
    assert_eq!(last.record.average_reward, best);
}
