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

/// One action per episode.
struct Disk {
    rng: ChaCha8Rng,
    last: Option<f64>,
}

fn disk() -> Disk {
    Disk {
        rng: ChaCha8Rng::seed_from_u64(0),
        last: None,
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
        self.last = Some(margin(a.as_slice()));
        Ok(Transition {
            observation: DVector::zeros(1),
            reward: value(a.as_slice()) + NOISE * noise,
            terminated: true,
            truncated: false,
            info: (),
        })
    }
    fn constraint(&self) -> Option<f64> {
        self.last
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

/// The learner: the box [−1.5, 1.5]², the known constraint a₁ ≤ a₀ − 0.02.
fn config() -> LearnerConfig {
    LearnerConfig::Bayes(BayesConfig {
        bounds: vec![[-1.5, 1.5], [-1.5, 1.5]],
        constraints: vec![LinearConstraint {
            coefficients: vec![-1.0, 1.0],
            bound: -0.02,
        }],
        constraint_nugget: 1e-6,
        constraint_clip: 2.0,
        ..BayesConfig::default()
    })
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
    let executor = Executor {
        max_updates: updates,
        ..Executor::default()
    };
    let learner = AnyLearner::new(config()).unwrap();
    executor
        .run(&learner, &mut disk(), policy, 11, history, &mut Judge)
        .unwrap();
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
    let w = p.weights();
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
