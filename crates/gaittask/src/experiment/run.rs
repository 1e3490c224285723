//! One run (or its continuation from a checkpoint): any learner through the executor, an
//! evaluation after each update shared with the safeguard's judgement, checkpoints, the
//! validity checks and the reference check.

use crate::experiment::compiled::Compiled;
use crate::experiment::config::ExperimentConfig;
use crate::experiment::evaluate::Evaluator;
use crate::experiment::record::RunRecord;
use crate::experiment::record::RunStatus;
use crate::experiment::record::UpdateSummary;
use crate::experiment::reference::reference_check;
use crate::experiment::timing::Stopwatch;
use crate::experiment::timing::TimeSplit;
use crate::experiment::timing::Timed;

use std::cell::RefCell;

use anyhow::Context;
use enac::LearnerRecord;
use enac::{Executor, GaussianPolicy, Judge, Learner, Observer, Termination, UpdateStats, Verdict};

use crate::task::Starts;

/// Observer of one run: evaluation, records, checkpoint, progress.
pub(super) struct RunObserver<'a, R, F: FnMut(&RunRecord<R>)> {
    pub(super) evaluator: &'a Evaluator<'a>,
    pub(super) record: RunRecord<R>,
    pub(super) on_checkpoint: F,
    pub(super) error: Option<anyhow::Error>,
    /// The checkpoints' time.
    pub(super) checkpoints: Stopwatch,
}

impl<R, F: FnMut(&RunRecord<R>)> Judge for RunObserver<'_, R, F> {
    fn judge(&mut self, policy: &GaussianPolicy) -> Verdict {
        self.evaluator.verdict(policy)
    }
}

impl<R: UpdateStats + Clone, F: FnMut(&RunRecord<R>)> Observer<crate::task::StepInfo, R>
    for RunObserver<'_, R, F>
{
    fn on_update(&mut self, update: usize, r: &R, policy: &GaussianPolicy) -> bool {
        let eval = match self.evaluator.evaluate(policy) {
            Ok(e) => e,
            Err(e) => {
                self.error = Some(e);
                return false;
            }
        };
        self.record.updates.push(UpdateSummary {
            update,
            episodes: r.episode_returns().len(),
            episode_returns: r.episode_returns(),
            mean_return: r.mean_return(),
            deterministic_return: eval.average_return,
            deterministic_velocity: eval.mean_velocity,
            angle_deg: r.angle_deg(),
            converged: r.converged(),
            weights: policy.weights().to_vec(),
            sigma: policy.sigma().to_vec(),
            rejected_steps: r.rejected_steps(),
        });
        self.record.learner.push(r.clone());
        self.record.policy = policy.params();
        self.record.final_evaluation = Some(eval);
        self.checkpoints.time(|| (self.on_checkpoint)(&self.record));
        true
    }
}

/// What a run reports as it goes.
pub enum RunEvent<'a, R = LearnerRecord> {
    /// An update finished, or the run ended: the record so far, to checkpoint.
    Checkpoint(&'a RunRecord<R>),
    /// The learning ended and the reference check begins: this many reference episodes
    /// (the nominal start and the random starts).
    ReferenceCheck {
        /// Episodes the check simulates with the reference integrator at most.
        episodes: usize,
    },
    /// The run ended (this session's part of it, for a resumed run): where its time went.
    Timing(TimeSplit),
}

/// Runs (or, given its checkpoint, continues) run `r`; `on_event` hears of every update
/// (with the record so far), of the reference check's start and of the run's time split.
pub fn run_one(
    config: &ExperimentConfig,
    r: usize,
    checkpoint: Option<RunRecord>,
    on_event: impl FnMut(RunEvent<'_>),
) -> anyhow::Result<RunRecord> {
    let learner = config.run_learner()?;
    run_with(&learner, config, r, checkpoint, on_event)
}

/// [`run_one`] with `learner`.
/// The executor of a run: the experiment's updates, return criterion and budgets (the
/// simulated budget in samples).
fn executor(config: &ExperimentConfig) -> Executor {
    Executor {
        max_updates: config.experiment.updates,
        return_criterion: config.experiment.return_criterion,
        max_episodes: config.experiment.episode_budget,
        max_steps: config
            .experiment
            .simulated_budget_s
            .map(|s| (s * config.scenario.episode.sample_rate_hz).ceil() as usize),
    }
}

/// The status of a run whose learning ended with `outcome` and the observer's `error`.
fn final_status<R>(
    record: &RunRecord<R>,
    outcome: Result<Termination, String>,
    error: Option<anyhow::Error>,
) -> RunStatus {
    match (outcome, error) {
        (Err(e), _) => RunStatus::Failed { error: e },
        (Ok(_), Some(e)) => RunStatus::Failed {
            error: format!("{e:#}"),
        },
        (Ok(_), None) => match &record.final_evaluation {
            Some(e) if e.constraint_violations > 0 => RunStatus::Discarded {
                reason: format!(
                    "the deterministic policy had phi_t >= phi_l at {} of {} samples",
                    e.constraint_violations,
                    e.actions.len()
                ),
            },
            _ => RunStatus::Valid,
        },
    }
}

pub(super) fn run_with<L: Learner>(
    learner: &L,
    config: &ExperimentConfig,
    r: usize,
    checkpoint: Option<RunRecord<L::Record>>,
    mut on_event: impl FnMut(RunEvent<'_, L::Record>),
) -> anyhow::Result<RunRecord<L::Record>> {
    let compiled = Compiled::new(config)?;
    let mut policy = config.initial_policy()?;
    let seed = config.run_seed(r);
    let evaluator = Evaluator {
        config,
        compiled: &compiled,
        seen: RefCell::new(Vec::new()),
        watch: Stopwatch::default(),
    };
    let record = match checkpoint {
        // A failed run stays failed; a finished one is only continued to more updates.
        Some(c) if matches!(c.status, RunStatus::Failed { .. }) => return Ok(c),
        Some(c)
            if c.updates.len() >= config.experiment.updates
                && !matches!(c.status, RunStatus::InProgress) =>
        {
            return Ok(c);
        }
        Some(mut c) => {
            policy
                .set_params(&c.policy)
                .map_err(|e| anyhow::anyhow!("checkpoint of run {r}: {e}"))?;
            c.status = RunStatus::InProgress;
            c
        }
        None => RunRecord {
            run: r,
            seed,
            status: RunStatus::InProgress,
            initial: evaluator
                .evaluate(&policy)
                .with_context(|| format!("run {r}: the initial policy's deterministic episode"))?,
            final_evaluation: None,
            updates: Vec::new(),
            learner: Vec::new(),
            policy: policy.params(),
            reference_check: None,
            stopped_by_return_criterion: false,
        },
    };
    let executor = executor(config);
    let episodes = Stopwatch::default();
    let mut env = Timed {
        env: compiled.env(Starts::Random)?,
        watch: &episodes,
    };
    let mut history = record.learner.clone();
    let mut observer = RunObserver {
        evaluator: &evaluator,
        record,
        on_checkpoint: |rec: &RunRecord<L::Record>| on_event(RunEvent::Checkpoint(rec)),
        error: None,
        checkpoints: Stopwatch::default(),
    };
    let evaluated_before = evaluator.watch.seconds();
    let updates = Stopwatch::default();
    let outcome = updates.time(|| {
        executor.run(
            learner,
            &mut env,
            &mut policy,
            seed,
            &mut history,
            &mut observer,
        )
    });
    let mut split = TimeSplit {
        simulation_s: episodes.seconds() + evaluator.watch.seconds(),
        checkpoint_s: observer.checkpoints.seconds(),
        ..TimeSplit::default()
    };
    split.learner_s = (updates.seconds()
        - episodes.seconds()
        - (evaluator.watch.seconds() - evaluated_before)
        - split.checkpoint_s)
        .max(0.0);
    let mut record = observer.record;
    record.stopped_by_return_criterion = matches!(outcome, Ok(Termination::ReturnConverged))
        && record.updates.len() < config.experiment.updates;
    record.status = final_status(&record, outcome.map_err(|e| e.to_string()), observer.error);
    if config.experiment.reference_check && record.status == RunStatus::Valid {
        on_event(RunEvent::ReferenceCheck {
            episodes: 1 + config.experiment.reference_starts,
        });
        let watch = Stopwatch::default();
        record.reference_check =
            Some(watch.time(|| reference_check(config, &compiled, &policy, seed))?);
        split.verification_s = watch.seconds();
    }
    on_event(RunEvent::Timing(split));
    on_event(RunEvent::Checkpoint(&record));
    Ok(record)
}
