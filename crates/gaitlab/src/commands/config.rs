//! `gaitlab config --defaults`: every configuration field with its default, unit, range and
//! the thesis's table it comes from (gaittask::fields); docs/configuration.md is its output.

use clap::Args;

/// Arguments of `gaitlab config`.
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// Print every field of an experiment's (and simulate's) configuration: default, unit,
    /// range and where it comes from, as a Markdown table.
    #[arg(long, required = true)]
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
pub fn run(_args: &ConfigArgs) -> anyhow::Result<String> {
    Ok(format!("{INTRO}{}", gaittask::fields::table()?))
}
