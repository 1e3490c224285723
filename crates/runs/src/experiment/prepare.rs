//! A new or resumed experiment's folder: the configuration resolved from the request, the
//! checks a resume makes (the saved configuration, the seed, the runs, each checkpoint) and
//! the folder made to stand alone.

use std::fs::File;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use gaittask::config::ConfigSource;
use gaittask::experiment::{ExperimentConfig, RunRecord};
use gaittask::landscape::Landscape;

use super::ExperimentRequest;
use crate::folder::{Layout, RunFolder};

/// Run `r`'s checkpoint, if it has one; a checkpoint of another run or seed is an error.
pub(crate) fn load_checkpoint(
    config: &ExperimentConfig,
    dir: &Path,
    r: usize,
) -> anyhow::Result<Option<RunRecord>> {
    let path = dir.join(Layout::checkpoint(r));
    if !path.exists() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let record: RunRecord =
        serde_json::from_str(&text).with_context(|| format!("checkpoint {}", path.display()))?;
    let seed = config.run_seed(r);
    anyhow::ensure!(
        record.run == r && record.seed == seed,
        "checkpoint {} is of run {} with seed {}, expected run {r} with seed {seed}: it was edited or copied from elsewhere",
        path.display(),
        record.run,
        record.seed
    );
    Ok(Some(record))
}

/// The sections of `given` that differ from `saved` (the configuration a resumed folder
/// holds), the runs, seed and number of updates apart (flags set those, and are checked on
/// their own); the folder's copy of the landscape counts as the file it was copied from when
/// their contents are equal (a profile ground is inline in both, as loaded). A file that
/// cannot be read is an error, never "no difference".
fn differing_sections(
    given: &ExperimentConfig,
    saved: &ExperimentConfig,
) -> anyhow::Result<Vec<String>> {
    let table = |c: &ExperimentConfig| -> anyhow::Result<toml::Table> {
        let mut c = c.clone();
        (c.experiment.runs, c.experiment.seed, c.experiment.updates) = (0, 0, 0);
        for l in c
            .experiment
            .landscape
            .iter_mut()
            .chain(c.experiment.warm_start.iter_mut().map(|w| &mut w.landscape))
        {
            *l = PathBuf::from(serde_json::to_string(&Landscape::load(l)?)?);
        }
        toml::Table::try_from(c).context("the configuration as a table")
    };
    let (a, b) = (table(given)?, table(saved)?);
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    Ok(keys
        .into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .cloned()
        .collect())
}

/// The resolved configuration of a new or resumed experiment (the file's, with `overrides`
/// merged in), its folder, and the folder's lock (held while the experiment runs).
pub fn prepare(args: &ExperimentRequest) -> anyhow::Result<(ExperimentConfig, RunFolder, File)> {
    let mut config = ExperimentConfig::from_source(
        &ConfigSource::file(&args.config)?.with_overrides(args.overrides.clone()),
    )?;
    if let Some(kind) = &args.learner {
        config = config.with_learner(kind).with_context(|| {
            format!(
                "--learner {kind:?}: expected one of {}",
                enac::LEARNER_KINDS.join(", ")
            )
        })?;
    }
    args.control.apply(&mut config.scenario);
    config.experiment.name.push_str(&args.control.suffix());
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(&config.experiment.name));
    let (folder, lock) = if args.resume {
        let (previous, folder, lock) = open_to_resume(args, &config, &dir)?;
        config = previous;
        if let Some(v) = args.updates {
            config.experiment.updates = v;
        }
        config.validate()?;
        (folder, lock)
    } else {
        if dir.join(Layout::CONFIG).exists() {
            bail!(
                "{} already holds an experiment: use --resume to continue it, or another --out",
                dir.display()
            );
        }
        with_counts(args, &mut config);
        config.validate()?;
        let folder = RunFolder::create_new(&dir)?;
        let lock = folder.lock()?;
        (folder, lock)
    };
    set_up(&config, &folder, !args.resume)?;
    Ok((config, folder, lock))
}

/// A new experiment's runs, seed and updates as the request gives them (none: the file's).
fn with_counts(args: &ExperimentRequest, config: &mut ExperimentConfig) {
    if let Some(v) = args.runs {
        config.experiment.runs = v;
    }
    if let Some(v) = args.seed {
        config.experiment.seed = v;
    }
    if let Some(v) = args.updates {
        config.experiment.updates = v;
    }
}

/// The experiment in `dir` to resume, its folder and the folder's lock: its saved
/// configuration, which `config` (the file's, as given) and the request's seed and runs must
/// match, and whose updates the request may only extend.
fn open_to_resume(
    args: &ExperimentRequest,
    config: &ExperimentConfig,
    dir: &Path,
) -> anyhow::Result<(ExperimentConfig, RunFolder, File)> {
    let saved = dir.join(Layout::CONFIG);
    if !saved.exists() {
        bail!(
            "--resume: {} has no config.toml; nothing to resume",
            dir.display()
        );
    }
    let folder = RunFolder::open(dir, Layout::CONFIG)?;
    let lock = folder.lock()?;
    let previous = ExperimentConfig::load(&saved)?;
    if let Some(seed) = args.seed
        && seed != previous.experiment.seed
    {
        bail!(
            "--seed {seed} differs from the resumed experiment's seed {}",
            previous.experiment.seed
        );
    }
    if let Some(runs) = args.runs
        && runs != previous.experiment.runs
    {
        bail!(
            "--runs {runs} differs from the resumed experiment's {} runs",
            previous.experiment.runs
        );
    }
    let differ = differing_sections(config, &previous)
        .context("--resume: comparing the configuration with the folder's")?;
    if !differ.is_empty() {
        bail!(
            "--resume: {} differs from the experiment in {} (in [{}]); resume with its own configuration, {}, or start a new --out",
            args.config.display(),
            dir.display(),
            differ.join("], ["),
            saved.display()
        );
    }
    if let Some(v) = args.updates
        && v < previous.experiment.updates
    {
        bail!(
            "--updates {v} is fewer than the {} the experiment in {} runs to: a resume can only extend it",
            previous.experiment.updates,
            dir.display()
        );
    }
    Ok((previous, folder, lock))
}

/// The experiment configuration of `source` as `gaitlab experiment` would run it, checked as
/// it is before the runs start: every field's range and their combinations, and the
/// landscapes it reads (the optimum's and a warm start's prior). Nothing is written.
pub fn resolve(source: &ConfigSource) -> anyhow::Result<ExperimentConfig> {
    let config = ExperimentConfig::from_source(source)?;
    config.validate()?;
    for landscape in config
        .experiment
        .landscape
        .iter()
        .chain(config.experiment.warm_start.iter().map(|w| &w.landscape))
    {
        Landscape::load(landscape)?;
    }
    Ok(config)
}

/// Makes `folder` stand alone for `config`: the checkpoints' folder, (with `copy_landscape`)
/// the landscape and a warm start's prior landscape copied into it, and its config.toml
/// naming the copies (a profile ground is inline in it, as loaded).
pub fn set_up(
    config: &ExperimentConfig,
    folder: &RunFolder,
    copy_landscape: bool,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(folder.path().join(Layout::CHECKPOINTS))?;
    let mut saved = config.clone();
    if let Some(path) = &config.experiment.landscape
        && copy_landscape
    {
        folder.write_json_compact(Layout::LANDSCAPE, &Landscape::load(path)?)?;
    }
    if config.experiment.landscape.is_some() {
        saved.experiment.landscape = Some(PathBuf::from(Layout::LANDSCAPE));
    }
    if let (Some(w), Some(kept)) = (
        &config.experiment.warm_start,
        &mut saved.experiment.warm_start,
    ) {
        if copy_landscape {
            folder.write_json_compact(Layout::PRIOR_LANDSCAPE, &Landscape::load(&w.landscape)?)?;
        }
        kept.landscape = PathBuf::from(Layout::PRIOR_LANDSCAPE);
    }
    folder.write_toml(Layout::CONFIG, &saved)?;
    Ok(())
}
