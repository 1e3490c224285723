//! Every configuration field with its default, unit, range and the thesis's table it comes
//! from: what `gaitlab config --defaults` prints and docs/configuration.md holds (a test keeps
//! the two equal, and crates/gaittask/src/fields.tsv complete: a field without its row fails it).

use std::fmt::Write as _;

use enac::{LEARNER_KINDS, LearnerConfig};

use crate::config::{SimulateConfig, TerrainConfig};
use crate::experiment::ExperimentConfig;
use crate::reward::RewardConfig;

/// The documentation of one field: its dotted key (a kind-specific section's key names the
/// kind: `learner(cmaes).sigma0`), unit, range and source.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    /// The dotted key.
    pub key: &'static str,
    /// Its unit (`-` for none).
    pub unit: &'static str,
    /// The values it takes.
    pub range: &'static str,
    /// Where the default comes from: a table or section of the thesis, or gaitlab.
    pub source: &'static str,
}

/// The dotted keys and default values of a TOML table, `prefix` before each key; arrays of
/// tables (`[[learners]]`) and empty tables are left out.
fn flatten(table: &toml::Table, prefix: &str, out: &mut Vec<(String, String)>) {
    for (key, value) in table {
        let path = format!("{prefix}{key}");
        match value {
            toml::Value::Table(t) if t.is_empty() => {}
            toml::Value::Table(t) => flatten(t, &format!("{path}."), out),
            toml::Value::Array(a) if a.iter().all(toml::Value::is_table) => {}
            v => out.push((path, v.to_string())),
        }
    }
}

/// The sections that differ by kind: every kind of learner, reward and terrain, each with its
/// defaults, as `(section label, table)`.
fn kinds() -> anyhow::Result<Vec<(String, toml::Table)>> {
    let mut out = Vec::new();
    for kind in LEARNER_KINDS {
        let config = LearnerConfig::default_of(kind).expect("a known kind");
        out.push((format!("learner({kind})"), toml::Table::try_from(config)?));
    }
    for reward in RewardConfig::all_defaults() {
        out.push((
            format!("reward({})", reward.kind()),
            toml::Table::try_from(reward)?,
        ));
    }
    out.push((
        "terrain(flat)".into(),
        toml::Table::try_from(TerrainConfig::default())?,
    ));
    Ok(out)
}

/// Every field's dotted key and default: the experiment configuration's (the scenario,
/// `[experiment]`, `[policy]`), `simulate`'s own, then each kind of learner, reward and
/// terrain.
pub fn defaults() -> anyhow::Result<Vec<(String, String)>> {
    let mut out = Vec::new();
    let mut experiment = toml::Table::try_from(ExperimentConfig::default())?;
    for kinded in ["learner", "reward", "terrain"] {
        experiment.remove(kinded);
    }
    flatten(&experiment, "", &mut out);
    let simulate = toml::Table::try_from(SimulateConfig::default())?;
    if let Some(toml::Value::Table(policy)) = simulate.get("policy") {
        flatten(policy, "simulate.policy.", &mut out);
    }
    for (label, table) in kinds()? {
        flatten(&table, &format!("{label}."), &mut out);
    }
    Ok(out)
}

/// The table `gaitlab config --defaults` prints (Markdown): a row per field, those with a
/// default first; a section that depends on its kind is named with it, `learner(cmaes)`,
/// `reward(cost_of_transport)`, `terrain(steps)` (write it `[learner] kind = "cmaes"`, ...).
pub fn table() -> anyhow::Result<String> {
    let mut text = String::from(
        "| field | default | unit | range | from |\n| --- | --- | --- | --- | --- |\n",
    );
    let defaults = defaults()?;
    for (key, default) in &defaults {
        let field = fields()
            .iter()
            .find(|f| f.key == key)
            .ok_or_else(|| anyhow::anyhow!("{key}: no entry in crates/gaittask/src/fields.tsv"))?;
        writeln!(
            text,
            "| `{key}` | `{default}` | {} | {} | {} |",
            field.unit, field.range, field.source
        )?;
    }
    for field in fields()
        .iter()
        .filter(|f| defaults.iter().all(|(k, _)| k != f.key))
    {
        writeln!(
            text,
            "| `{}` | none | {} | {} | {} |",
            field.key, field.unit, field.range, field.source
        )?;
    }
    Ok(text)
}
/// The field table: a row per field, tab-separated (key, unit, range, source); those
/// without a default (optional or required) after those with one.
const TABLE: &str = include_str!("fields.tsv");

/// Every field's unit, range and source (fields.tsv, parsed once).
pub fn fields() -> &'static [Field] {
    static FIELDS: std::sync::OnceLock<Vec<Field>> = std::sync::OnceLock::new();
    FIELDS.get_or_init(|| {
        TABLE
            .lines()
            .skip(1)
            .map(|line| {
                let mut cells = line.split('\t');
                let mut next = || cells.next().expect("four cells a row");
                Field {
                    key: next(),
                    unit: next(),
                    range: next(),
                    source: next(),
                }
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_has_its_entry_and_every_entry_its_field_or_no_default() {
        let table = table().expect("every field documented");
        for f in fields() {
            assert!(table.contains(&format!("| `{}` |", f.key)), "{}", f.key);
            assert!(!f.range.is_empty() && !f.source.is_empty(), "{}", f.key);
        }
        let defaults = defaults().unwrap();
        assert!(
            defaults
                .iter()
                .any(|(k, v)| k == "episode.duration_s" && v == "16.0")
        );
        // no entry twice
        for (i, f) in fields().iter().enumerate() {
            assert!(
                fields()[..i].iter().all(|g| g.key != f.key),
                "{} twice",
                f.key
            );
        }
    }
}
