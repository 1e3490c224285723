//! The next point of Bayesian optimisation ([`super::Bayes`]; beyond the thesis): the
//! expected improvement (or the augmented one, Huang et al. 2006) times the probability of
//! feasibility (Gardner et al. 2014) over candidates (uniform over the allowed box, and
//! Gaussian steps around the best samples), refined around its best candidates where
//! `refinement_rounds` asks; from `exploit_from` evaluations on, the hand-over's rule over the
//! candidates instead (a final phase of exploitation, by `exploit_sigmas` where given:
//! docs/learning.md, "The gait's timing learned too" and "Experiment 2").

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::hand_over::replicated;
use super::models::{Models, normal_pdf_cdf};
use super::{Bayes, Sample};

/// The first refinement round's step, a share of the box (halved every round after).
const REFINEMENT_SCALE: f64 = 0.02;
/// The candidates each refinement round steps around (its best so far).
const REFINED: usize = 8;
/// The steps drawn around each of them per round.
const REFINEMENT_DRAWS: usize = 100;

impl Bayes {
    /// The next point (unit cube) and its score: the expected improvement over the best
    /// posterior mean at a feasible sample times the probability of feasibility (augmented
    /// where asked), or, when exploiting, the posterior mean of a point predicted feasible by
    /// the hand-over's standard deviations (`exploit_sigmas` where given; the evaluated points
    /// are candidates then too; where none is predicted feasible the expected improvement
    /// decides).
    pub(super) fn propose(
        &self,
        models: &Models,
        samples: &[Sample],
        rng: &mut ChaCha8Rng,
    ) -> (Vec<f64>, f64) {
        let n = self.config.candidates;
        let mut pool = self.uniform(rng, n);
        let u: Vec<Vec<f64>> = samples.iter().map(|s| self.unit(&s.weights)).collect();
        let values = models.value.as_ref().map(|gp| gp.predict(&u));
        let mean = |i: usize| values.as_ref().map_or(samples[i].value, |p| p[i].0);
        let incumbent = (0..samples.len())
            .filter(|&i| samples[i].feasible())
            .map(mean)
            .fold(f64::NEG_INFINITY, f64::max);
        // local candidates: Gaussian steps of 5% of the box around the four best samples
        let mut order: Vec<usize> = (0..samples.len())
            .filter(|&i| samples[i].feasible())
            .collect();
        order.sort_by(|&i, &j| mean(j).total_cmp(&mean(i)).then(i.cmp(&j)));
        for &i in order.iter().take(4) {
            pool.extend(self.around(&u[i], 0.05, n / 4, rng));
        }
        let noise = match self.config.augmented_improvement {
            true => models.value.as_ref().map_or(0.0, |p| p.noise_std()),
            false => 0.0,
        };
        let mut exploiting = self.exploiting(samples.len());
        let mut scores = Vec::new();
        if exploiting {
            if let Some(again) = self.again(models, samples, &u, &values) {
                let score = self.exploitation(models, std::slice::from_ref(&again), samples.len());
                return (again, score[0]);
            }
            let replicates = self.replicates(samples.len());
            pool.extend(
                (0..u.len())
                    .filter(|&i| replicates.is_none() || replicated(samples, i) > 0)
                    .map(|i| u[i].clone()),
            );
            scores = self.exploitation(models, &pool, samples.len());
            exploiting = scores.iter().any(|s| *s > f64::NEG_INFINITY);
        }
        if !exploiting {
            scores = improvement(models, &pool, incumbent, noise);
        }
        self.refine(
            &mut pool,
            &mut scores,
            rng,
            |p: &[Vec<f64>]| match exploiting {
                true => self.exploitation(models, p, samples.len()),
                false => improvement(models, p, incumbent, noise),
            },
        );
        let best = (0..pool.len())
            .max_by(|&i, &j| scores[i].total_cmp(&scores[j]).then(j.cmp(&i)))
            .expect("the box has allowed points");
        (pool.swap_remove(best), scores[best])
    }

    /// Of `draws` Gaussian steps of `scale` of the box from `centre` (clipped to the box),
    /// those that keep the known constraints.
    fn around(
        &self,
        centre: &[f64],
        scale: f64,
        draws: usize,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec<f64>> {
        (0..draws)
            .map(|_| {
                centre
                    .iter()
                    .map(|x| {
                        let step: f64 = StandardNormal.sample(rng);
                        (x + scale * step).clamp(0.0, 1.0)
                    })
                    .collect::<Vec<f64>>()
            })
            .filter(|p| self.allowed(p))
            .collect()
    }

    /// `refinement_rounds` rounds, each adding steps around the best candidates so far (at
    /// half the previous round's scale) to `pool`, scored by `score`.
    fn refine(
        &self,
        pool: &mut Vec<Vec<f64>>,
        scores: &mut Vec<f64>,
        rng: &mut ChaCha8Rng,
        score: impl Fn(&[Vec<f64>]) -> Vec<f64>,
    ) {
        let mut scale = REFINEMENT_SCALE;
        for _ in 0..self.config.refinement_rounds {
            let mut order: Vec<usize> = (0..pool.len()).collect();
            order.sort_by(|&i, &j| scores[j].total_cmp(&scores[i]).then(i.cmp(&j)));
            let mut extra = Vec::new();
            for &i in order.iter().take(REFINED) {
                extra.extend(self.around(&pool[i], scale, REFINEMENT_DRAWS, rng));
            }
            scores.extend(score(&extra));
            pool.extend(extra);
            scale /= 2.0;
        }
    }

    /// With `hand_over_replicates`, the gait that the hand-over would choose if one feasible
    /// evaluation sufficed, where it has fewer than asked: it is evaluated again (none
    /// otherwise). `u` and `values`: the samples in the unit cube and the return's posterior
    /// there.
    fn again(
        &self,
        models: &Models,
        samples: &[Sample],
        u: &[Vec<f64>],
        values: &Option<Vec<(f64, f64)>>,
    ) -> Option<Vec<f64>> {
        let n = self.replicates(samples.len())?;
        let c = self.best_sure(samples, values, &models.feasibility(u), 1)?;
        (replicated(samples, c) < n).then(|| u[c].clone())
    }

    /// The hand-over's rule as a score, `evaluations` points evaluated: the return's posterior
    /// mean where the constraint's model predicts the point feasible by the hand-over's
    /// standard deviations, else −∞ (the probability of feasibility before the return has a
    /// model).
    fn exploitation(&self, models: &Models, pool: &[Vec<f64>], evaluations: usize) -> Vec<f64> {
        let k = self.sigmas(evaluations);
        scored(models, pool, |(m, _), (_, constraint)| match constraint {
            Some((g, s)) if g < k * s => f64::NEG_INFINITY,
            _ => m,
        })
    }
}

/// The expected improvement over `incumbent` times the probability of feasibility at each
/// point, augmented where `noise` (the observations' standard deviation) is positive.
fn improvement(models: &Models, pool: &[Vec<f64>], incumbent: f64, noise: f64) -> Vec<f64> {
    scored(models, pool, |(m, s), (p, _)| {
        let ei = if s > 0.0 {
            let z = (m - incumbent) / s;
            let (pdf, cdf) = normal_pdf_cdf(z);
            (m - incumbent) * cdf + s * pdf
        } else {
            (m - incumbent).max(0.0)
        };
        match noise > 0.0 {
            true => ei * p * (1.0 - noise / s.hypot(noise)),
            false => ei * p,
        }
    })
}

/// `score` of each point's return prediction (mean, std) and feasibility (probability,
/// the constraint's mean and std), or the probability of feasibility alone before the
/// return has a model (find where the constraint holds).
fn scored(
    models: &Models,
    pool: &[Vec<f64>],
    score: impl Fn((f64, f64), (f64, Option<(f64, f64)>)) -> f64,
) -> Vec<f64> {
    let feasibility = models.feasibility(pool);
    match &models.value {
        None => feasibility.iter().map(|f| f.0).collect(),
        Some(gp) => gp
            .predict(pool)
            .into_iter()
            .zip(feasibility)
            .map(|(value, f)| score(value, f))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::super::models::Priors;
    use super::super::{BayesConfig, LinearConstraint, distance};
    use super::*;

    /// A learner over φ_l ∈ [0, 2], φ_t ∈ [−1.5, 0.8] with φ_t ≤ φ_l − 0.01, and its start
    /// and design evaluated on the return `w₀ + w₁` with the learned constraint `1.6 − w₀ ≥ 0`
    /// (the optimum on the constraint's edge, as the hexapod's).
    fn evaluated(config: BayesConfig) -> (Bayes, Vec<Sample>) {
        let b = Bayes::new(BayesConfig {
            bounds: vec![[0.0, 2.0], [-1.5, 0.8]],
            constraints: vec![LinearConstraint {
                coefficients: vec![-1.0, 1.0],
                bound: -0.01,
            }],
            ..config
        })
        .unwrap();
        let start = b.unit(&[0.4, -0.4]);
        let samples = std::iter::once(start.clone())
            .chain(b.design(5, &start))
            .map(|u| {
                let w = b.weights(&u);
                Sample {
                    value: w[0] + w[1],
                    constraint: Some(1.6 - w[0]),
                    unpenalized_value: None,
                    weights: w,
                }
            })
            .collect();
        (b, samples)
    }

    const NO_PRIOR: Priors = Priors {
        value: None,
        constraint: None,
    };

    #[test]
    fn refinement_adds_candidates_and_never_lowers_the_acquisition() {
        let (plain, samples) = evaluated(BayesConfig::default());
        let (refined, _) = evaluated(BayesConfig {
            refinement_rounds: 3,
            ..BayesConfig::default()
        });
        let models = Models::fit(&plain, &samples, (&[], &[]), &NO_PRIOR);
        let rng = ChaCha8Rng::seed_from_u64(7);
        let (_, a) = plain.propose(&models, &samples, &mut rng.clone());
        let (u, b) = refined.propose(&models, &samples, &mut rng.clone());
        assert!(refined.allowed(&u));
        assert!(b > a, "refined {b} against {a}");
    }

    #[test]
    fn an_exploiting_proposal_is_the_best_point_predicted_feasible() {
        let (b, samples) = evaluated(BayesConfig {
            exploit_from: Some(samples_len()),
            ..BayesConfig::default()
        });
        let models = Models::fit(&b, &samples, (&[], &[]), &NO_PRIOR);
        let (u, score) = b.propose(&models, &samples, &mut ChaCha8Rng::seed_from_u64(7));
        let (m, _) = models
            .value
            .as_ref()
            .unwrap()
            .predict(std::slice::from_ref(&u))[0];
        assert_eq!(score, m, "the score is the return's posterior mean");
        let (g, s) = models.feasibility(std::slice::from_ref(&u))[0].1.unwrap();
        assert!(g >= b.config.hand_over_sigmas * s, "{g} ± {s}");
        // the evaluated points are candidates: at least as good as the hand-over's choice
        let (_, handed) = b.hand_over(&models, &samples);
        assert!(m >= handed.unwrap().value.0);
        // one evaluation fewer, and the expected improvement chooses
        let ei = Bayes::new(BayesConfig {
            exploit_from: Some(samples_len() + 1),
            ..b.config.clone()
        })
        .unwrap()
        .propose(&models, &samples, &mut ChaCha8Rng::seed_from_u64(7));
        assert_ne!(ei.0, u);
    }

    #[test]
    fn the_exploitation_is_surer_of_the_constraint_with_its_own_sigmas() {
        let (b, samples) = evaluated(BayesConfig {
            exploit_from: Some(samples_len()),
            exploit_sigmas: Some(3.0),
            ..BayesConfig::default()
        });
        assert_eq!(b.sigmas(samples_len() - 1), b.config.hand_over_sigmas);
        assert_eq!(b.sigmas(samples_len()), 3.0);
        let models = Models::fit(&b, &samples, (&[], &[]), &NO_PRIOR);
        let (u, _) = b.propose(&models, &samples, &mut ChaCha8Rng::seed_from_u64(7));
        let (g3, s3) = models.feasibility(std::slice::from_ref(&u))[0].1.unwrap();
        assert!(g3 >= 3.0 * s3, "{g3} ± {s3}");
        let (_, handed) = b.hand_over(&models, &samples);
        let (g, s) = handed.unwrap().constraint.unwrap();
        assert!(g >= 3.0 * s, "handed over at {g} ± {s}");
        // with one standard deviation the exploitation goes nearer the edge
        let (b1, _) = evaluated(BayesConfig {
            exploit_from: Some(samples_len()),
            ..BayesConfig::default()
        });
        let (u1, _) = b1.propose(&models, &samples, &mut ChaCha8Rng::seed_from_u64(7));
        let (g1, _) = models.feasibility(std::slice::from_ref(&u1))[0].1.unwrap();
        assert!(g1 < g3, "{g1} against {g3}");
    }

    #[test]
    fn a_replicated_hand_over_evaluates_its_choice_again_and_never_a_gait_that_broke_it() {
        let config = |hand_over_replicates| BayesConfig {
            exploit_from: Some(samples_len()),
            hand_over_replicates,
            ..BayesConfig::default()
        };
        let (b, mut samples) = evaluated(config(Some(2)));
        let (plain, _) = evaluated(config(None));
        let models = Models::fit(&b, &samples, (&[], &[]), &NO_PRIOR);
        // every gait evaluated once: the plain rule's choice is handed over and evaluated again
        let (choice, _) = plain.hand_over(&models, &samples);
        assert_eq!(b.hand_over(&models, &samples).0, choice);
        let (u, _) = b.propose(&models, &samples, &mut ChaCha8Rng::seed_from_u64(7));
        let again = b.weights(&u);
        assert!(
            distance(&again, &samples[choice].weights) < 1e-9,
            "{again:?}"
        );
        let gait = |i: usize, samples: &[Sample]| samples[i].weights.clone();
        // evaluated feasible twice, it is handed over and the search goes on elsewhere
        let twice = Sample {
            weights: again.clone(),
            ..samples[choice].clone()
        };
        let mut feasible = samples.clone();
        feasible.push(twice.clone());
        let models = Models::fit(&b, &feasible, (&[], &[]), &NO_PRIOR);
        let (handed, _) = b.hand_over(&models, &feasible);
        assert!(distance(&gait(handed, &feasible), &again) < 1e-9);
        assert_eq!(replicated(&feasible, handed), 2);
        let (next, _) = b.propose(&models, &feasible, &mut ChaCha8Rng::seed_from_u64(7));
        assert!(distance(&b.weights(&next), &again) > 1e-9);
        // evaluated infeasible the second time, it is neither handed over nor proposed again
        samples.push(Sample {
            constraint: Some(-0.01),
            ..twice
        });
        let models = Models::fit(&b, &samples, (&[], &[]), &NO_PRIOR);
        let (handed, _) = b.hand_over(&models, &samples);
        assert!(distance(&gait(handed, &samples), &again) > 1e-9);
        assert_eq!(replicated(&samples, handed), 1);
        let (next, _) = b.propose(&models, &samples, &mut ChaCha8Rng::seed_from_u64(7));
        assert!(distance(&b.weights(&next), &again) > 1e-9);
        let e = Bayes::new(BayesConfig {
            exploit_from: None,
            ..b.config.clone()
        })
        .unwrap_err();
        assert_eq!(e.field, "hand_over_replicates");
    }

    #[test]
    fn the_augmented_improvement_does_not_return_to_a_point_known_to_its_noise() {
        // a peak at the centre of the unit square, a 5 × 5 grid evaluated, the centre six
        // times more with its return spread as by random starts
        let learner = |augmented_improvement| {
            Bayes::new(BayesConfig {
                bounds: vec![[0.0, 1.0]; 2],
                augmented_improvement,
                ..BayesConfig::default()
            })
            .unwrap()
        };
        let (plain, augmented) = (learner(false), learner(true));
        let sample = |weights: Vec<f64>, noise: f64| Sample {
            value: noise - (weights[0] - 0.5).powi(2) - (weights[1] - 0.5).powi(2),
            constraint: None,
            unpenalized_value: None,
            weights,
        };
        let grid =
            (0..25).map(|i| sample(vec![f64::from(i % 5) / 4.0, f64::from(i / 5) / 4.0], 0.0));
        let repeats = (0..6).map(|k| sample(vec![0.5, 0.5], 0.002 * (f64::from(k) - 2.5)));
        let samples: Vec<Sample> = grid.chain(repeats).collect();
        let models = Models::fit(&plain, &samples, (&[], &[]), &NO_PRIOR);
        let noise = models.value.as_ref().unwrap().noise_std();
        assert!(noise > 0.0);
        let pool = plain.uniform(&mut ChaCha8Rng::seed_from_u64(3), 500);
        let a = improvement(&models, &pool, 0.0, 0.0);
        let b = improvement(&models, &pool, 0.0, noise);
        let predicted = models.value.as_ref().unwrap().predict(&pool);
        for ((a, b), (_, s)) in a.iter().zip(&b).zip(&predicted) {
            assert!((b - a * (1.0 - noise / s.hypot(noise))).abs() <= 1e-12 * a.abs());
        }
        let far = |b: &Bayes| {
            let (u, _) = b.propose(&models, &samples, &mut ChaCha8Rng::seed_from_u64(7));
            distance(&u, &[0.5, 0.5])
        };
        let (d_plain, d_augmented) = (far(&plain), far(&augmented));
        // the expected improvement evaluates the centre again, the augmented one steps off it
        assert!(
            d_plain < 0.005 && d_augmented > 0.01,
            "{d_plain}, {d_augmented}"
        );
    }

    /// The start and the default design.
    fn samples_len() -> usize {
        1 + BayesConfig::default().initial_points
    }
}
