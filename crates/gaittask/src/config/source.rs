//! Configuration sources: a TOML file or text with overrides merged in, loaded with unknown
//! keys as errors that name them (also across serde's `flatten`) and every other error with
//! the path of the field it is about.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// Where a configuration comes from: the table of a TOML file or text (empty: the defaults),
/// with overrides merged on top (the Python package's keyword arguments), the name its errors
/// give it, and the folder its relative paths are taken from.
#[derive(Debug, Clone)]
pub struct ConfigSource {
    table: toml::Table,
    origin: String,
    base: PathBuf,
}

impl ConfigSource {
    /// A TOML file; its relative paths are relative to its folder.
    pub fn file(path: &Path) -> anyhow::Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        Self::text(
            &text,
            &path.display().to_string(),
            path.parent().unwrap_or(Path::new(".")),
        )
    }

    /// TOML text named `origin` in errors, its relative paths relative to `base`.
    pub fn text(text: &str, origin: &str, base: &Path) -> anyhow::Result<Self> {
        Ok(Self {
            table: toml::from_str(text).with_context(|| format!("in {origin}"))?,
            origin: origin.to_string(),
            base: base.to_path_buf(),
        })
    }

    /// `overrides` merged in, table into table: a key given there replaces the source's.
    pub fn with_overrides(mut self, overrides: toml::Table) -> Self {
        fn merge(base: &mut toml::Table, overrides: toml::Table) {
            for (key, value) in overrides {
                match (base.get_mut(&key), value) {
                    (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
                    (_, value) => {
                        base.insert(key, value);
                    }
                }
            }
        }
        if !overrides.is_empty() {
            merge(&mut self.table, overrides);
            self.origin.push_str(" with the overrides");
        }
        self
    }

    /// Whether the configuration has the top-level key (section) `key`.
    pub fn has(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    /// The folder relative paths are taken from.
    pub fn base(&self) -> &Path {
        &self.base
    }

    /// The configuration as `T`, naming the source in every error. A key that `T` does not
    /// know is an error: at the top level and in each of `flattened`, the sections whose
    /// fields are gathered from more than one type (serde's `deny_unknown_fields` does not
    /// work across `flatten`), it is checked against the keys of `T::default()` and the
    /// section's optional keys (none by default, so absent from it); every other section
    /// checks its own.
    pub fn parse<T: DeserializeOwned + Serialize + Default>(
        &self,
        flattened: &[(&str, &[&str])],
    ) -> anyhow::Result<T> {
        let origin = &self.origin;
        let known = toml::Table::try_from(T::default()).context("the default configuration")?;
        let check = |given: &toml::Table, known: &toml::Table, section: &str| {
            if let Some(key) = given.keys().find(|k| !known.contains_key(*k)) {
                let mut keys: Vec<&String> = known.keys().collect();
                keys.sort();
                bail!(
                    "in {origin}: unknown key {section}{key}; expected one of {}",
                    keys.iter()
                        .map(|k| k.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            Ok(())
        };
        check(&self.table, &known, "")?;
        for (section, optional) in flattened {
            if let (Some(toml::Value::Table(given)), Some(toml::Value::Table(known))) =
                (self.table.get(*section), known.get(*section))
            {
                let mut known = known.clone();
                for key in *optional {
                    known.insert((*key).into(), toml::Value::Table(toml::Table::new()));
                }
                check(given, &known, &format!("{section}."))?;
            }
        }
        serde_path_to_error::deserialize(self.table.clone()).map_err(|e| {
            let message = e.inner().to_string();
            // (toml's own "in `section`" line: the path below says more)
            let message = message
                .split("\nin `")
                .next()
                .unwrap_or_default()
                .trim_end();
            match error_path(&self.table, &e.path().to_string(), message) {
                Some(path) => anyhow::anyhow!("in {origin}: {path}: {message}"),
                None => anyhow::anyhow!("in {origin}: {message}"),
            }
        })
    }
}

/// The dotted path of the value a deserialisation error `message` is about: where serde
/// tracked it (`serde_path_to_error`), else, where a flattened section or a tagged table lost
/// the track, the one key the message names (an unknown field) or the one array of the
/// length it names; `None` where neither finds exactly one.
pub(super) fn error_path(table: &toml::Table, tracked: &str, message: &str) -> Option<String> {
    let between = |start: &str, end: &str| {
        let (_, rest) = message.split_once(start)?;
        rest.split_once(end).map(|(inside, _)| inside.to_string())
    };
    let found = if let Some(field) = between("unknown field `", "`") {
        unique_path(table, &|k, _| k == field)
    } else if let Some(n) = between("invalid length ", ",").and_then(|n| n.parse::<usize>().ok()) {
        unique_path(table, &|_, v| v.as_array().is_some_and(|a| a.len() == n))
    } else {
        None
    };
    let tracked = (!matches!(tracked, "" | ".")).then(|| tracked.to_string());
    match (found, tracked) {
        // the search's path is the longer where the tracked one stops at a tagged table
        (Some(f), Some(t)) if f.starts_with(&t) => Some(f),
        (_, Some(t)) => Some(t),
        (f, None) => f,
    }
}

/// The dotted path (arrays of tables indexed, `learners[1].step`) of the one entry of
/// `table` or its tables for which `pick(key, value)` holds; `None` unless exactly one.
pub(super) fn unique_path(
    table: &toml::Table,
    pick: &dyn Fn(&str, &toml::Value) -> bool,
) -> Option<String> {
    fn search(
        value: &toml::Value,
        path: &str,
        pick: &dyn Fn(&str, &toml::Value) -> bool,
        found: &mut Vec<String>,
    ) {
        match value {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let p = match path {
                        "" => k.clone(),
                        _ => format!("{path}.{k}"),
                    };
                    if pick(k, v) {
                        found.push(p.clone());
                    }
                    search(v, &p, pick, found);
                }
            }
            toml::Value::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    search(v, &format!("{path}[{i}]"), pick, found);
                }
            }
            _ => {}
        }
    }
    let mut found = Vec::new();
    search(&toml::Value::Table(table.clone()), "", pick, &mut found);
    (found.len() == 1).then(|| found.remove(0))
}
