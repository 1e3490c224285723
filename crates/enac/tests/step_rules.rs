//! The step rules and the safeguard on a 2-D quadratic bandit: one action per episode,
//! reward `−|a − a*|²`, a constant policy.

use enac::{
    Enac, EnacConfig, Environment, Executor, FeatureConfig, FeatureMap, GaussianPolicy, Observer,
    ReturnCriterion, Safeguard, StepRule, StepSettings, Termination, Transition, UpdateRecord,
    Verdict,
};
use nalgebra::DVector;

const TARGET: [f64; 2] = [1.0, -0.5];

struct Bandit;

impl Environment for Bandit {
    type Info = ();
    type Error = std::convert::Infallible;
    fn observation_dim(&self) -> usize {
        1
    }
    fn action_dim(&self) -> usize {
        2
    }
    fn reset(&mut self, _seed: u64) -> Result<DVector<f64>, Self::Error> {
        Ok(DVector::zeros(1))
    }
    fn step(&mut self, a: &DVector<f64>) -> Result<Transition<()>, Self::Error> {
        let reward = -((a[0] - TARGET[0]).powi(2) + (a[1] - TARGET[1]).powi(2));
        Ok(Transition {
            observation: DVector::zeros(1),
            reward,
            terminated: true,
            truncated: false,
            info: (),
        })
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
    GaussianPolicy::new(features, &[0.0, 0.0], &[0.05, 0.05], false, 1e-3).unwrap()
}

/// The mean action after each update, and the judge of the trial steps.
struct Means<J: FnMut(&GaussianPolicy) -> Verdict>(Vec<[f64; 2]>, Vec<UpdateRecord>, J);
impl<J: FnMut(&GaussianPolicy) -> Verdict> enac::Judge for Means<J> {
    fn judge(&mut self, p: &GaussianPolicy) -> Verdict {
        (self.2)(p)
    }
}

impl<J: FnMut(&GaussianPolicy) -> Verdict> Observer<(), UpdateRecord> for Means<J> {
    fn on_update(&mut self, _u: usize, r: &UpdateRecord, p: &GaussianPolicy) -> bool {
        let m = p.mean(&[0.0]);
        self.0.push([m[0], m[1]]);
        self.1.push(r.clone());
        true
    }
}

fn learn<J: FnMut(&GaussianPolicy) -> Verdict>(
    config: EnacConfig,
    updates: usize,
    judge: J,
) -> Means<J> {
    let solver = Enac::new(config).unwrap();
    let mut means = Means(vec![[0.0, 0.0]], Vec::new(), judge);
    Executor {
        max_updates: updates,
        return_criterion: None,
        max_episodes: None,
        max_steps: None,
    }
    .run(
        &solver,
        &mut Bandit,
        &mut policy(),
        3,
        &mut Vec::new(),
        &mut means,
    )
    .unwrap();
    means
}

fn config(delta_rad: f64, safeguard: Option<Safeguard>) -> EnacConfig {
    EnacConfig {
        min_episodes: Some(20),
        max_episodes: 20,
        steps: StepSettings {
            step: StepRule::TrustRegion { delta_rad },
            safeguard,
            ..StepSettings::THESIS
        },
        ..EnacConfig::default()
    }
}

fn value(p: &GaussianPolicy) -> f64 {
    let m = p.mean(&[0.0]);
    -((m[0] - TARGET[0]).powi(2) + (m[1] - TARGET[1]).powi(2))
}

#[test]
fn the_trust_region_moves_the_mean_action_by_delta_towards_the_optimum() {
    let delta = 0.05;
    let means = learn(config(delta, None), 8, |p| Verdict {
        value: value(p),
        failure: None,
    });
    for pair in means.0.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let step = [b[0] - a[0], b[1] - a[1]];
        // RMS over the two actions
        let rms = ((step[0].powi(2) + step[1].powi(2)) / 2.0).sqrt();
        assert!((rms - delta).abs() < 1e-9, "moved by {rms}");
        let to_target = [TARGET[0] - a[0], TARGET[1] - a[1]];
        let cos = (step[0] * to_target[0] + step[1] * to_target[1])
            / (2.0f64.sqrt() * rms * to_target[0].hypot(to_target[1]));
        assert!(cos > 0.9, "towards the optimum: cos {cos}");
    }
}

#[test]
fn backtracking_undoes_a_step_into_a_penalised_region() {
    // Actions with a_0 > 0.3 are penalised: the first step of δ = 0.3 (|Δa| ≈ 0.42 mostly
    // along a_0) lands there, its half does not.
    let penalised = |p: &GaussianPolicy| p.mean(&[0.0])[0] > 0.3;
    let means = learn(config(0.3, Some(Safeguard::default())), 1, |p| Verdict {
        value: value(p),
        failure: penalised(p).then(|| "in the penalised region".to_string()),
    });
    let record = &means.1[0];
    assert_eq!(record.rejected.len(), 1, "{:?}", record.rejected);
    assert!(record.rejected[0].reason.contains("penalised"));
    assert!(record.step_size > 0.0 && record.step_size == 0.5 * record.rejected[0].step_size);
    let after = means.0[1];
    assert!(after[0] > 0.0 && after[0] <= 0.3, "{after:?}");
    // δ is halved for the next update
    assert_eq!(record.next_delta_rad, Some(0.15));
}

#[test]
fn a_step_that_lowers_the_return_is_undone_and_delta_halves() {
    // From the optimum every step lowers the deterministic return: all are undone and δ
    // halves; the policy stays put.
    let start_at_target = |p: &GaussianPolicy| {
        let m = p.mean(&[0.0]);
        -((m[0] - 0.0).powi(2) + (m[1] - 0.0).powi(2))
    };
    let guard = Safeguard {
        noise_factor: 0.0,
        ..Safeguard::default()
    };
    let means = learn(config(0.1, Some(guard)), 2, |p| Verdict {
        value: start_at_target(p),
        failure: None,
    });
    assert!(means.0.iter().all(|m| *m == [0.0, 0.0]), "{:?}", means.0);
    assert_eq!(means.1[0].rejected.len(), 4);
    assert_eq!(means.1[0].next_delta_rad, Some(0.05));
    assert_eq!(means.1[1].delta_rad, Some(0.05));
}

#[test]
fn the_return_criterion_stops_a_run_and_a_resumed_one_where_it_stopped() {
    let solver = Enac::new(config(0.05, None)).unwrap();
    let executor = Executor {
        max_updates: 10,
        // the mean return moves by far less than 10 per update
        return_criterion: Some(ReturnCriterion {
            epsilon: 10.0,
            horizon: 2,
        }),
        max_episodes: None,
        max_steps: None,
    };
    assert!(
        executor.return_criterion.unwrap().validate().is_err(),
        "epsilon > 1"
    );
    let executor = Executor {
        return_criterion: Some(ReturnCriterion {
            epsilon: 1.0,
            horizon: 2,
        }),
        ..executor
    };
    let mut history = Vec::new();
    let mut means = Means(Vec::new(), Vec::new(), |_: &GaussianPolicy| Verdict {
        value: 0.0,
        failure: None,
    });
    let mut p = policy();
    let end = executor
        .run(&solver, &mut Bandit, &mut p, 3, &mut history, &mut means)
        .unwrap();
    assert_eq!(end, Termination::ReturnConverged);
    assert_eq!(history.len(), 3, "stops once 2 updates back are within 1");
    // resumed from its records, it runs no episode and says why it stopped
    let before = means.1.len();
    let again = executor
        .run(&solver, &mut Bandit, &mut p, 3, &mut history, &mut means)
        .unwrap();
    assert_eq!(again, Termination::ReturnConverged);
    assert_eq!((history.len(), means.1.len()), (3, before));
}
