//! `gaitlab config [--defaults]`: every configuration field with its default, unit, range and
//! the thesis's table it comes from (gaittask::fields); docs/configuration.md is its output.
//! `gaitlab config CONFIG [--simulate]`: a configuration checked and printed resolved, as
//! `gaitlab experiment` would run it (runs::experiment::resolve) or `gaitlab simulate
//! --config` would read it.

use std::path::{Path, PathBuf};

use clap::Args;

/// Arguments of `gaitlab config`.
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// A configuration (TOML) to check, as `gaitlab experiment` checks it before its runs
    /// start, and print resolved: every field, the defaults filled in (an error names the
    /// field and its range). Without it, the table of every field.
    pub config: Option<PathBuf>,
    /// Check CONFIG as `gaitlab simulate --config` reads it instead (the scenario and a
    /// constant policy).
    #[arg(long, requires = "config")]
    pub simulate: bool,
    /// Print every field of an experiment's (and simulate's) configuration: default, unit,
    /// range and where it comes from, as a Markdown table (what `gaitlab config` prints
    /// without CONFIG).
    #[arg(long, conflicts_with = "config")]
    pub defaults: bool,
}

/// The page `--defaults` prints.
const INTRO: &str = "# Configuration fields

Every field of a configuration file (TOML) with its default, unit, range and where the
default comes from: the thesis's tables, or gaitlab where the thesis has none. Printed by
`gaitlab config --defaults`; a test keeps this page equal to it. A section that depends on
its kind is named with it: `learner(cmaes).sigma0` is `sigma0` of `[learner] kind =
\"cmaes\"` (or of a `[[learners]]` entry of that kind); `reward(...)` and `terrain(...)` the
same. Fields with default none are optional or, where the range says so, required. An
unknown key is an error that names it; a value out of range an error that names the field
and the range (docs/limits.md).

";

/// Runs `gaitlab config`.
pub fn run(args: &ConfigArgs) -> anyhow::Result<String> {
    match &args.config {
        None => Ok(format!("{INTRO}{}", gaittask::fields::table()?)),
        Some(path) if args.simulate => {
            let config = gaittask::config::SimulateConfig::load(&std::path::absolute(path)?)?;
            config.validate()?;
            Ok(format!(
                "# {} as gaitlab simulate --config reads it, every default filled in and checked\n{}",
                path.display(),
                toml::to_string_pretty(&config)?
            ))
        }
        Some(path) => as_experiment(path),
    }
}

/// The experiment configuration in `path` resolved, after comment lines with its size and,
/// where the file names no experiment or learner, a hint that it may be `simulate`'s.
fn as_experiment(path: &Path) -> anyhow::Result<String> {
    // absolute, so that the printed paths hold wherever the copy is loaded from
    let source = gaittask::config::ConfigSource::file(&std::path::absolute(path)?)?;
    let config = runs::experiment::resolve(&source)?;
    let hint = match ["experiment", "learner", "learners"]
        .iter()
        .any(|k| source.has(k))
    {
        true => "",
        false => {
            "# it has no [experiment] or [learner] section: every experiment field is its default; for gaitlab simulate, check it with --simulate\n"
        }
    };
    Ok(format!(
        "# {} as gaitlab experiment runs it, every default filled in and checked: {}\n{hint}{}",
        path.display(),
        runs::experiment::size(&config),
        toml::to_string_pretty(&config)?
    ))
}
