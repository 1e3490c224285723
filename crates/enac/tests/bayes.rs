//! Bayesian optimisation on a constrained 2-D bandit whose optimum lies on the edge of a
//! learned constraint, as the hexapod's lies on the body-contact cliff: it must find the
//! optimum within a small budget, never evaluate a point that breaks the known constraint,
//! never hand over a point its constraint model predicts infeasible, and give the same bits
//! when a run is split in two (a resume from the records).

use enac::{
    AnyLearner, BayesConfig, Environment, Executor, FeatureConfig, FeatureMap, GaussianPolicy,
    LearnerConfig, LearnerRecord, LinearConstraint, Observer, Setting, Transition, Verdict,
    run_episode,
};
use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The unconstrained optimum of the return, outside the feasible disk.
const PEAK: [f64; 2] = [1.2, 0.8];
/// The reward noise's standard deviation.
const NOISE: f64 = 1e-3;

/// The return `−|a − PEAK|²` plus noise; the learned constraint `1 − |a|² ≥ 0`.
fn value(a: &[f64]) -> f64 {
    -((a[0] - PEAK[0]).powi(2) + (a[1] - PEAK[1]).powi(2))
}
fn margin(a: &[f64]) -> f64 {
    1.0 - a[0] * a[0] - a[1] * a[1]
}

/// The constrained optimum: `PEAK` projected onto the unit circle.
fn optimum() -> [f64; 2] {
    let r = PEAK[0].hypot(PEAK[1]);
    [PEAK[0] / r, PEAK[1] / r]
}

/// The changed task of a warm start (a heavier robot, say): the return tilted, the disk
/// smaller, so that the constrained optimum moves.
fn changed_value(a: &[f64]) -> f64 {
    value(a) - 0.3 * a[1]
}
fn changed_margin(a: &[f64]) -> f64 {
    margin(a) - 0.1
}

/// The changed task's constrained optimum, by a fine search of the feasible disk.
fn changed_optimum() -> f64 {
    (0..=2000)
        .map(|i| std::f64::consts::TAU * i as f64 / 2000.0)
        .map(|t| {
            let r = 0.9f64.sqrt();
            changed_value(&[r * t.cos(), r * t.sin()])
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// One action per episode, of the task or of the changed one; `penalized`: the reward is
/// −1 where the constraint is broken (as the hexapod's body-contact penalty), the return
/// without it reported apart.
struct Disk {
    rng: ChaCha8Rng,
    last: Option<(f64, f64)>,
    changed: bool,
    penalized: bool,
}

fn disk() -> Disk {
    Disk {
        rng: ChaCha8Rng::seed_from_u64(0),
        last: None,
        changed: false,
        penalized: false,
    }
}

impl Environment for Disk {
    type Info = ();
    type Error = std::convert::Infallible;
    fn observation_dim(&self) -> usize {
        1
    }
    fn action_dim(&self) -> usize {
        2
    }
    fn reset(&mut self, seed: u64) -> Result<DVector<f64>, Self::Error> {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.last = None;
        Ok(DVector::zeros(1))
    }
    fn step(&mut self, a: &DVector<f64>) -> Result<Transition<()>, Self::Error> {
        let noise: f64 = StandardNormal.sample(&mut self.rng);
        let (v, m) = match self.changed {
            false => (value(a.as_slice()), margin(a.as_slice())),
            true => (changed_value(a.as_slice()), changed_margin(a.as_slice())),
        };
        let unpenalized = v + NOISE * noise;
        self.last = Some((m, unpenalized));
        Ok(Transition {
            observation: DVector::zeros(1),
            reward: match self.penalized && m < 0.0 {
                true => -1.0,
                false => unpenalized,
            },
            terminated: true,
            truncated: false,
            info: (),
        })
    }
    fn constraint(&self) -> Option<f64> {
        self.last.map(|(m, _)| m)
    }
    fn unpenalized_average_reward(&self) -> Option<f64> {
        self.last.map(|(_, v)| v)
    }
}

fn policy() -> GaussianPolicy {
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
    GaussianPolicy::new(features, &[-0.5, -0.7], &[0.1, 0.1], false, 1e-3).unwrap()
}

/// The learner's settings: the box [−1.5, 1.5]², the known constraint a₁ ≤ a₀ − 0.02.
fn settings() -> BayesConfig {
    BayesConfig {
        bounds: vec![[-1.5, 1.5], [-1.5, 1.5]],
        constraints: vec![LinearConstraint {
            coefficients: vec![-1.0, 1.0],
            bound: -0.02,
        }],
        constraint_nugget: 1e-6,
        constraint_clip: 2.0,
        ..BayesConfig::default()
    }
}

/// The learner.
fn config() -> LearnerConfig {
    LearnerConfig::Bayes(settings())
}

/// Judges nothing the learner asks (it asks for nothing): the deterministic return.
struct Judge;

impl enac::Judge for Judge {
    fn judge(&mut self, p: &GaussianPolicy) -> Verdict {
        let out = run_episode(&mut disk(), p, 0, false, Setting::AverageReward, 0.0).unwrap();
        Verdict {
            value: out.record.average_reward,
            failure: None,
        }
    }
}

impl Observer<(), LearnerRecord> for Judge {}

/// Runs updates `history.len()..updates` from `policy`.
fn learn(policy: &mut GaussianPolicy, history: &mut Vec<LearnerRecord>, updates: usize) {
    learn_with(config(), disk(), policy, history, updates);
}

fn learn_with(
    config: LearnerConfig,
    mut env: Disk,
    policy: &mut GaussianPolicy,
    history: &mut Vec<LearnerRecord>,
    updates: usize,
) {
    let executor = Executor {
        max_updates: updates,
        ..Executor::default()
    };
    let learner = AnyLearner::new(config).unwrap();
    executor
        .run(&learner, &mut env, policy, 11, history, &mut Judge)
        .unwrap();
}

/// The nominal task's evaluations on a 9 x 9 grid of the box, as a warm start's prior.
fn nominal_prior() -> Vec<enac::Sample> {
    let axis = |i: usize| -1.5 + 3.0 * i as f64 / 8.0;
    (0..81)
        .map(|k| [axis(k / 9), axis(k % 9)])
        .filter(|a| a[1] <= a[0] - 0.02)
        .map(|a| enac::Sample {
            weights: a.to_vec(),
            value: value(&a),
            constraint: Some(margin(&a)),
            unpenalized_value: None,
        })
        .collect()
}

/// With the nominal task's evaluations as the prior, the changed task's optimum is found in
/// a handful of episodes; a cold start, which spends its first nine on the design, is far
/// from it then; and the warm run resumes bit for bit.
#[test]
fn a_warm_start_finds_the_changed_optimum_in_a_few_episodes() {
    let warm = LearnerConfig::Bayes(BayesConfig {
        prior: nominal_prior(),
        ..settings()
    });
    let changed = || Disk {
        changed: true,
        ..disk()
    };
    let regret = |p: &GaussianPolicy| {
        let w = p.weights();
        assert!(
            changed_margin(w) >= 0.0,
            "{w:?} breaks the changed constraint"
        );
        changed_optimum() - changed_value(w)
    };
    let (mut p, mut history) = (policy(), Vec::new());
    learn_with(warm.clone(), changed(), &mut p, &mut history, 6);
    let (mut cold, mut cold_history) = (policy(), Vec::new());
    learn_with(config(), changed(), &mut cold, &mut cold_history, 6);
    eprintln!(
        "after 6 episodes: warm {:?} regret {:.2e}, cold {:?} regret {:.2e}",
        p.weights(),
        regret(&p),
        cold.weights(),
        regret(&cold)
    );
    assert!(regret(&p) < 0.02, "warm: {:?}", p.weights());
    assert!(
        regret(&cold) > 10.0 * regret(&p),
        "cold: {:?}",
        cold.weights()
    );
    let records = records(&history);
    assert!(!records[0].prior_value_theta.is_empty());
    // the first episode is the prior's best feasible point
    let first = &records[0].samples[0].weights;
    assert!(margin(first) >= 0.0 && nominal_prior().iter().any(|s| &s.weights == first));
    // a resume from the records gives the same bits
    assert_eq!((p, history), resumed(warm, changed, 3, 6));
}

/// A run of `config` on `env()` stopped after `at` updates, its records saved and read back,
/// and resumed from them to `updates`: the policy and the records.
fn resumed(
    config: LearnerConfig,
    env: impl Fn() -> Disk,
    at: usize,
    updates: usize,
) -> (GaussianPolicy, Vec<LearnerRecord>) {
    let (mut p, mut first) = (policy(), Vec::new());
    learn_with(config.clone(), env(), &mut p, &mut first, at);
    let mut saved: Vec<LearnerRecord> =
        serde_json::from_str(&serde_json::to_string(&first).unwrap()).unwrap();
    learn_with(config, env(), &mut p, &mut saved, updates);
    (p, saved)
}

fn records(history: &[LearnerRecord]) -> Vec<&enac::BayesRecord> {
    history
        .iter()
        .map(|r| match r {
            LearnerRecord::Bayes(b) => b,
            other => panic!("not a Bayes record: {other:?}"),
        })
        .collect()
}

#[test]
fn it_finds_the_optimum_on_the_constraints_edge_in_30_episodes() {
    let (mut p, mut history) = (policy(), Vec::new());
    learn(&mut p, &mut history, 30);
    assert_near_the_optimum(p.weights());
}

/// `w` keeps the learned constraint and lies within 0.05 of the constrained optimum, with
/// a regret below 0.01.
fn assert_near_the_optimum(w: &[f64]) {
    let best = optimum();
    let off = (w[0] - best[0]).hypot(w[1] - best[1]);
    let regret = value(&best) - value(w);
    eprintln!(
        "handed over {w:?}, {off:.4} from {best:?}, regret {regret:.2e}, margin {:.2e}",
        margin(w)
    );
    assert!(margin(w) >= 0.0, "{w:?} breaks the learned constraint");
    assert!(off < 0.05 && regret < 0.01, "{w:?} is {off} from {best:?}");
}

#[test]
fn it_keeps_the_known_constraint_and_hands_over_only_predicted_feasible_points() {
    let (mut p, mut history) = (policy(), Vec::new());
    learn(&mut p, &mut history, 25);
    let records = records(&history);
    let last = records.last().unwrap();
    assert_eq!(last.samples.len(), 25);
    for s in &last.samples[1..] {
        assert!(
            s.weights[1] <= s.weights[0] - 0.02,
            "{:?} evaluated",
            s.weights
        );
    }
    let sigmas = BayesConfig::default().hand_over_sigmas;
    let mut predicted = 0;
    for r in &records {
        if let Some((m, s)) = r.prediction.and_then(|p| p.constraint) {
            assert!(m >= sigmas * s, "handed over at {m} ± {s}");
            predicted += 1;
        }
        assert!(r.samples[r.handed_over].constraint.unwrap() >= 0.0);
    }
    // (the return's model waits for three feasible samples)
    assert!(
        predicted >= 15,
        "the constraint's model decided {predicted} hand-overs"
    );
}

#[test]
fn a_run_split_in_two_gives_the_same_bits() {
    let (mut whole, mut history) = (policy(), Vec::new());
    learn(&mut whole, &mut history, 14);
    let (mut split, mut first) = (policy(), Vec::new());
    learn(&mut split, &mut first, 10);
    // a resumed run starts from the saved records and policy
    let mut saved: Vec<LearnerRecord> =
        serde_json::from_str(&serde_json::to_string(&first).unwrap()).unwrap();
    let mut resumed = policy();
    resumed.set_params(&split.params()).unwrap();
    learn(&mut resumed, &mut saved, 14);
    assert_eq!(whole, resumed);
    assert_eq!(history, saved);
}

/// `options` over the test's settings find the edge optimum in 30 episodes on `env`, keep
/// both constraints, and resume bit for bit within a final phase of exploitation from 20.
fn finds_the_edge_and_resumes(env: fn() -> Disk, options: impl FnOnce(BayesConfig) -> BayesConfig) {
    let tuned = LearnerConfig::Bayes(options(BayesConfig {
        exploit_from: Some(20),
        ..settings()
    }));
    let (mut p, mut history) = (policy(), Vec::new());
    learn_with(tuned.clone(), env(), &mut p, &mut history, 30);
    let w = p.weights();
    assert!(w[1] <= w[0] - 0.02, "{w:?} breaks the known constraint");
    assert_near_the_optimum(w);
    assert_eq!((p, history), resumed(tuned, env, 24, 30));
}

/// The options of the 4-D timing task (configs/exp1-timing.toml): a refined acquisition and
/// the final exploitation.
#[test]
fn refinement_and_a_final_exploitation_find_the_edge_optimum_and_resume_bit_for_bit() {
    finds_the_edge_and_resumes(disk, |b| BayesConfig {
        refinement_rounds: 3,
        ..b
    });
}

/// The options of Experiment 2 (configs/exp2-rough.toml): the augmented expected improvement,
/// a design of 12 points, and the final exploitation by four standard deviations, whose
/// hand-over needs three feasible evaluations.
#[test]
fn an_augmented_search_and_a_surer_exploitation_find_the_edge_optimum_and_resume_bit_for_bit() {
    finds_the_edge_and_resumes(disk, |b| BayesConfig {
        augmented_improvement: true,
        initial_points: 12,
        exploit_sigmas: Some(4.0),
        hand_over_replicates: Some(3),
        ..b
    });
}

/// The options of the 4-D timing task (configs/exp1-timing.toml) on a task whose reward is
/// penalised beyond the learned constraint: the return's process models every evaluation by
/// its unpenalized return, and the run still hands over the edge optimum, which it keeps.
#[test]
fn unpenalized_returns_find_the_edge_optimum_of_a_penalised_task_and_resume_bit_for_bit() {
    let penalized = || Disk {
        penalized: true,
        ..disk()
    };
    finds_the_edge_and_resumes(penalized, |b| BayesConfig {
        refinement_rounds: 3,
        unpenalized_returns: true,
        ..b
    });
    let tuned = LearnerConfig::Bayes(BayesConfig {
        unpenalized_returns: true,
        ..settings()
    });
    let (mut p, mut history) = (policy(), Vec::new());
    learn_with(tuned, penalized(), &mut p, &mut history, 12);
    let samples = &records(&history).last().unwrap().samples;
    let broken = samples
        .iter()
        .find(|s| s.constraint.unwrap() < 0.0)
        .unwrap();
    assert_eq!(broken.value, -1.0, "the episode's return is penalised");
    let v = broken
        .unpenalized_value
        .expect("the return without the penalty");
    assert!((v - value(&broken.weights)).abs() < 5.0 * NOISE, "{v}");
}
