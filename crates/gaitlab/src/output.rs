//! Run folders: every result goes to a folder with the resolved configuration, the seed and
//! the code version beside it. Files are written whole (to a temporary name, then renamed),
//! so an interrupted run never leaves a half-written file under its final name.

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::Serialize;

/// The code version: the crate version and the git commit it was built from.
pub fn code_version() -> String {
    format!(
        "{} ({})",
        env!("CARGO_PKG_VERSION"),
        env!("GAITLAB_GIT_COMMIT")
    )
}

/// A folder that results are written into.
#[derive(Debug, Clone)]
pub struct RunFolder {
    dir: PathBuf,
}

/// What `meta.json` records about a run.
#[derive(Debug, Serialize)]
pub struct Meta<'a> {
    pub command: &'a str,
    pub seed: Option<u64>,
    pub code_version: String,
}

impl RunFolder {
    /// Creates (if needed) the folder `dir`.
    pub fn create(dir: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        Ok(Self {
            dir: dir.to_path_buf(),
        })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Writes `name` whole: to `name.tmp`, then renamed.
    pub fn write(&self, name: &str, contents: &[u8]) -> anyhow::Result<PathBuf> {
        let path = self.dir.join(name);
        let tmp = self.dir.join(format!("{name}.tmp"));
        std::fs::write(&tmp, contents).with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, &path).with_context(|| format!("renaming to {}", path.display()))?;
        Ok(path)
    }

    /// Writes a value as pretty JSON.
    pub fn write_json(&self, name: &str, value: &impl Serialize) -> anyhow::Result<PathBuf> {
        self.write(
            name,
            (serde_json::to_string_pretty(value)? + "\n").as_bytes(),
        )
    }

    /// Writes a value as compact JSON (for large data files).
    pub fn write_json_compact(
        &self,
        name: &str,
        value: &impl Serialize,
    ) -> anyhow::Result<PathBuf> {
        self.write(name, (serde_json::to_string(value)? + "\n").as_bytes())
    }

    /// Writes a value as TOML.
    pub fn write_toml(&self, name: &str, value: &impl Serialize) -> anyhow::Result<PathBuf> {
        self.write(name, toml::to_string_pretty(value)?.as_bytes())
    }
}
