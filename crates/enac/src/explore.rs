//! What the learners other than eNAC share: the return that ranks an episode, the seeded
//! stream of exploration noise of an update, and a deterministic episode of a candidate
//! policy (the parameter-exploring learners: finite differences, PGPE, CMA-ES, ARS).

use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::learner::{LearnError, Observer, UpdateId};
use crate::{Environment, EpisodeOutcome, GaussianPolicy, Setting, episode_seed, run_episode};

/// The episode index whose seed draws an update's exploration noise (no episode has it).
const NOISE_STREAM: u64 = u64::MAX - 1;

/// The stream of an update's parameter perturbations: the same for the same run and update,
/// whatever the threads and after a resume.
pub(crate) fn noise(id: UpdateId) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(episode_seed(id.run_seed, id.update as u64, NOISE_STREAM))
}

/// `n` standard normal draws.
pub(crate) fn normal(rng: &mut ChaCha8Rng, n: usize) -> DVector<f64> {
    DVector::from_fn(n, |_, _| StandardNormal.sample(rng))
}

/// The return that ranks an episode: its average reward (average-reward setting) or its
/// discounted return.
pub(crate) fn episode_return<I>(out: &EpisodeOutcome<I>, setting: Setting) -> f64 {
    match setting {
        Setting::AverageReward => out.record.average_reward,
        Setting::Discounted { .. } => out.record.target,
    }
}

/// An episode and the return that ranks it.
pub(crate) type Scored<I> = (f64, EpisodeOutcome<I>);

/// Episode `e` of update `step` of `policy` from the start of seed
/// `episode_seed(run, update, seed_index)`, exploring or not, reported to `observer`.
pub(crate) fn episode<E: Environment, R>(
    env: &mut E,
    policy: &GaussianPolicy,
    (id, e, seed_index): (UpdateId, usize, usize),
    (explore, setting): (bool, Setting),
    observer: &mut impl Observer<E::Info, R>,
) -> Result<EpisodeOutcome<E::Info>, LearnError<E::Error>> {
    let seed = episode_seed(id.run_seed, id.update as u64, seed_index as u64);
    let out = run_episode(env, policy, seed, explore, setting, 0.0).map_err(|source| {
        LearnError::Environment {
            update: id.update,
            episode: e,
            source,
        }
    })?;
    observer.on_episode(id.update, e, &out);
    Ok(out)
}

/// Episode `e` of update `step`: the deterministic policy with mean weights `weights`
/// from the start of seed index `seed_index` (a pair of mirrored candidates shares one).
/// Returns its return and the episode.
pub(crate) fn candidate<E: Environment, R>(
    env: &mut E,
    policy: &GaussianPolicy,
    weights: &[f64],
    at: (UpdateId, usize, usize),
    setting: Setting,
    observer: &mut impl Observer<E::Info, R>,
) -> Result<Scored<E::Info>, LearnError<E::Error>> {
    let trial = policy
        .with_weights(weights)
        .expect("a candidate has the policy's number of weights");
    let out = episode(env, &trial, at, (false, setting), observer)?;
    Ok((episode_return(&out, setting), out))
}

/// The mirrored pair `i` of update `step`, `centre ± delta`, episodes `2i` and `2i + 1` from
/// one start (seed index `seed_index`): their returns `[r⁺, r⁻]`; the episodes are appended
/// to `episodes`.
pub(crate) fn mirrored_pair<E: Environment, R>(
    env: &mut E,
    policy: &GaussianPolicy,
    (centre, delta): (&DVector<f64>, &DVector<f64>),
    (id, i, seed_index): (UpdateId, usize, usize),
    setting: Setting,
    (observer, episodes): (
        &mut impl Observer<E::Info, R>,
        &mut Vec<EpisodeOutcome<E::Info>>,
    ),
) -> Result<[f64; 2], LearnError<E::Error>> {
    let mut r = [0.0; 2];
    for (k, sign) in [1.0, -1.0].into_iter().enumerate() {
        let weights = centre + sign * delta;
        let (j, out) = candidate(
            env,
            policy,
            weights.as_slice(),
            (id, 2 * i + k, seed_index),
            setting,
            observer,
        )?;
        r[k] = j;
        episodes.push(out);
    }
    Ok(r)
}

/// Mean and (sample) standard deviation (of one value: the value and 0; of none: NaN).
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, var.sqrt())
}
