//! Every learner behind [`LearnerConfig`] on two problems with a known optimum: a noisy 2-D
//! quadratic bandit with correlated curvature and the scalar discounted LQR (its Riccati
//! gain). Each must end within 1% of the optimum, and give the same bits when a run is
//! split in two (a resume from the records).

use enac::lqr::{self, Lqr};
use enac::{
    AnyLearner, ArsConfig, CmaesConfig, EnacConfig, Environment, Executor, FdConfig, FeatureConfig,
    FeatureMap, GaussianPolicy, LearnerConfig, LearnerRecord, Observer, PgpeConfig, Safeguard,
    Setting, StepRule, StepSettings, Transition, Verdict, VpgConfig, run_episode,
};
use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

const OPTIMUM: [f64; 2] = [0.8, -0.4];
/// The reward noise's standard deviation.
const NOISE: f64 = 1e-3;

/// One action per episode, reward `−(a − a*)ᵀ A (a − a*)` plus seeded noise.
struct Bandit(ChaCha8Rng);

impl Environment for Bandit {
    type Info = ();
    type Error = std::convert::Infallible;
    fn observation_dim(&self) -> usize {
        1
    }
    fn action_dim(&self) -> usize {
        2
    }
    fn reset(&mut self, seed: u64) -> Result<DVector<f64>, Self::Error> {
        self.0 = ChaCha8Rng::seed_from_u64(seed);
        Ok(DVector::zeros(1))
    }
    fn step(&mut self, a: &DVector<f64>) -> Result<Transition<()>, Self::Error> {
        let (x, y) = (a[0] - OPTIMUM[0], a[1] - OPTIMUM[1]);
        let noise: f64 = StandardNormal.sample(&mut self.0);
        Ok(Transition {
            observation: DVector::zeros(1),
            reward: -(x * x + x * y + 2.0 * y * y) + NOISE * noise,
            terminated: true,
            truncated: false,
            info: (),
        })
    }
}

fn bandit_policy() -> GaussianPolicy {
    let features = FeatureMap::new(
        FeatureConfig {
            constant: true,
            polynomial_order: 0,
            fourier_order: 0,
            bilinear: false,
        },
        &["s"],
        &[false],
    );
    GaussianPolicy::new(features, &[0.0, 0.0], &[0.1, 0.1], false, 1e-3).unwrap()
}

/// Judges trial steps by the deterministic return from seed 0.
struct Judge<E: Environment<Info = ()>>(fn() -> E, Setting);

impl<E: Environment<Info = ()>> enac::Judge for Judge<E> {
    fn judge(&mut self, p: &GaussianPolicy) -> Verdict {
        let out = run_episode(&mut (self.0)(), p, 0, false, self.1, 0.0).unwrap();
        Verdict {
            value: match self.1 {
                Setting::AverageReward => out.record.average_reward,
                Setting::Discounted { .. } => out.record.target,
            },
            failure: None,
        }
    }
}

impl<E: Environment<Info = ()>> Observer<(), LearnerRecord> for Judge<E> {}

/// Runs updates `history.len()..updates` of `config` from `policy`.
fn learn<E: Environment<Info = ()>>(
    config: &LearnerConfig,
    make: fn() -> E,
    setting: Setting,
    (policy, history): (&mut GaussianPolicy, &mut Vec<LearnerRecord>),
    updates: usize,
) {
    let learner = AnyLearner::new(config.clone()).unwrap();
    let executor = Executor {
        max_updates: updates,
        ..Executor::default()
    };
    executor
        .run(
            &learner,
            &mut make(),
            policy,
            7,
            history,
            &mut Judge(make, setting),
        )
        .unwrap();
}

/// Each learner's settings for a problem of `setting` whose action scale is `delta`.
fn configs(setting: Setting, delta: f64, fd_scale: f64) -> Vec<LearnerConfig> {
    let guard = Some(Safeguard {
        noise_factor: 0.0,
        ..Safeguard::default()
    });
    let steps = StepSettings {
        step: StepRule::TrustRegion { delta_rad: delta },
        safeguard: guard,
        ..StepSettings::THESIS
    };
    vec![
        LearnerConfig::Enac(EnacConfig {
            setting,
            min_episodes: Some(10),
            max_episodes: 10,
            steps,
            ..EnacConfig::default()
        }),
        LearnerConfig::Vpg(VpgConfig {
            setting,
            episodes: 10,
            steps,
        }),
        LearnerConfig::Fd(FdConfig {
            setting,
            scale: fd_scale,
            steps,
            ..FdConfig::default()
        }),
        // (the defaults are Experiment 1's; these problems want smaller exploration)
        LearnerConfig::Pgpe(PgpeConfig {
            setting,
            scale: 1.0,
            mean_rate: 1.0,
            ..PgpeConfig::default()
        }),
        LearnerConfig::Cmaes(CmaesConfig {
            setting,
            ..CmaesConfig::default()
        }),
        // ARS's normalised step does not shrink by itself
        LearnerConfig::Ars(ArsConfig {
            setting,
            decay: 0.9,
            noise: 1.0,
            ..ArsConfig::default()
        }),
    ]
}

#[test]
fn every_learner_finds_the_bandits_optimum_within_one_percent() {
    let size = (OPTIMUM[0].powi(2) + OPTIMUM[1].powi(2)).sqrt();
    for config in configs(Setting::AverageReward, 0.1, 1.0) {
        let (mut policy, mut history) = (bandit_policy(), Vec::new());
        let make = || Bandit(ChaCha8Rng::seed_from_u64(0));
        learn(
            &config,
            make,
            Setting::AverageReward,
            (&mut policy, &mut history),
            60,
        );
        let w = policy.weights();
        let error = ((w[0] - OPTIMUM[0]).powi(2) + (w[1] - OPTIMUM[1]).powi(2)).sqrt();
        let episodes: usize = history
            .iter()
            .map(|r| enac::UpdateStats::episode_returns(r).len())
            .sum();
        eprintln!(
            "{}: {:?} error {:.2e} after {episodes} episodes",
            config.kind(),
            w,
            error / size
        );
        assert!(
            error < 0.01 * size,
            "{}: {w:?}, {:.2}% off",
            config.kind(),
            100.0 * error / size
        );
    }
}

#[test]
fn every_learner_finds_the_riccati_gain_within_one_percent() {
    let setting = Setting::Discounted { gamma: lqr::GAMMA };
    let k = lqr::riccati_gain();
    // the return is far from quadratic over one σ of the gain: central differences of 0.1 σ
    for config in configs(setting, 0.2, 0.1) {
        let (mut policy, mut history) = (lqr::initial_policy(), Vec::new());
        learn(
            &config,
            Lqr::default,
            setting,
            (&mut policy, &mut history),
            60,
        );
        let gain = policy.weights()[0];
        eprintln!("{}: gain {gain} against {k}", config.kind());
        assert!(
            ((gain - k) / k).abs() < 0.01,
            "{}: {gain} against {k}",
            config.kind()
        );
    }
}

#[test]
fn a_run_split_in_two_gives_the_same_bits() {
    for config in configs(Setting::AverageReward, 0.1, 1.0) {
        let make = || Bandit(ChaCha8Rng::seed_from_u64(0));
        let (mut whole, mut history) = (bandit_policy(), Vec::new());
        learn(
            &config,
            make,
            Setting::AverageReward,
            (&mut whole, &mut history),
            8,
        );
        let (mut split, mut records) = (bandit_policy(), Vec::new());
        learn(
            &config,
            make,
            Setting::AverageReward,
            (&mut split, &mut records),
            3,
        );
        // a resumed run starts from the saved records and policy
        let saved: Vec<LearnerRecord> =
            serde_json::from_str(&serde_json::to_string(&records).unwrap()).unwrap();
        let mut resumed = bandit_policy();
        resumed.set_params(&split.params()).unwrap();
        let mut records = saved;
        learn(
            &config,
            make,
            Setting::AverageReward,
            (&mut resumed, &mut records),
            8,
        );
        assert_eq!(whole, resumed, "{}", config.kind());
        assert_eq!(history, records, "{}", config.kind());
    }
}

/// Runs CMA-ES (6 one-step episodes an update) on the bandit under `executor`'s budget:
/// why it stopped and after how many updates.
fn budgeted(executor: Executor) -> (enac::Termination, usize) {
    let config = configs(Setting::AverageReward, 0.1, 1.0)[4].clone();
    let learner = AnyLearner::new(config).unwrap();
    let make = || Bandit(ChaCha8Rng::seed_from_u64(0));
    let mut history = Vec::new();
    let end = executor
        .run(
            &learner,
            &mut make(),
            &mut bandit_policy(),
            7,
            &mut history,
            &mut Judge(make, Setting::AverageReward),
        )
        .unwrap();
    (end, history.len())
}

#[test]
fn the_episode_and_step_budgets_stop_a_run() {
    let episodes = budgeted(Executor {
        max_updates: 100,
        max_episodes: Some(20),
        ..Executor::default()
    });
    // 6 + 6 + 6 < 20 <= 24 episodes
    assert_eq!(episodes, (enac::Termination::EpisodeBudgetSpent, 4));
    let steps = budgeted(Executor {
        max_updates: 100,
        max_steps: Some(13),
        ..Executor::default()
    });
    // 12 < 13 <= 18 steps
    assert_eq!(steps, (enac::Termination::StepBudgetSpent, 3));
}
