//! Run folders: every result goes to a folder with the resolved configuration, the seed and
//! the code version beside it. Files are written whole (to a temporary name, then renamed),
//! so an interrupted run never leaves a half-written file under its final name.

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

/// The code version: the crate version and the git commit it was built from.
pub fn code_version() -> String {
    format!(
        "{} ({})",
        env!("CARGO_PKG_VERSION"),
        env!("GAITLAB_GIT_COMMIT")
    )
}

/// The files of a run folder, relative to it: every name is given here once.
pub struct Layout;

impl Layout {
    /// The resolved configuration (`gaitlab simulate --out` and `experiment`).
    pub const CONFIG: &'static str = "config.toml";
    /// Command, seed, code version, wall time.
    pub const META: &'static str = "meta.json";
    /// The report page.
    pub const REPORT: &'static str = "report.html";
    /// An episode's trajectory (`gaitlab simulate --out`).
    pub const TRAJECTORY: &'static str = "trajectory.csv";
    /// `simulate`: each cycle's planned, scheduled and actual events per leg.
    pub const EVENTS: &'static str = "events.csv";
    /// An episode's measures (`gaitlab simulate --out`).
    pub const SUMMARY_JSON: &'static str = "summary.json";
    /// An experiment's results ([`gaittask::experiment::Results`]).
    pub const RESULTS: &'static str = "results.json";
    /// An experiment's returns, a row per run and update.
    pub const RETURNS: &'static str = "returns.csv";
    /// An experiment's mean returns, a row per update.
    pub const SUMMARY_CSV: &'static str = "summary.csv";
    /// A comparison of learners (`gaitlab compare`): the table and the curves.
    pub const COMPARE: &'static str = "compare.json";
    /// A velocity–power front (`gaitlab pareto`).
    pub const PARETO: &'static str = "pareto.json";
    /// The landscape an experiment is compared with, copied (and `gaitlab landscape`'s).
    pub const LANDSCAPE: &'static str = "landscape.json";
    /// A warm start's prior: the related task's landscape, copied.
    pub const PRIOR_LANDSCAPE: &'static str = "prior-landscape.json";
    /// A warm-started experiment's cold counterpart (a folder).
    pub const COLD: &'static str = "cold";
    /// `gaitlab landscape`: a row per policy of the grid.
    pub const LANDSCAPE_CSV: &'static str = "landscape.csv";
    /// The folder of the runs' checkpoints.
    pub const CHECKPOINTS: &'static str = "runs";
    /// The folder of the recorded episodes of the runs shown.
    pub const EPISODES: &'static str = "episodes";
    /// The lock a command holds while it writes the folder.
    pub const LOCK: &'static str = ".lock";

    /// The stem of run `r`'s files: `run-007`.
    pub fn run(r: usize) -> String {
        format!("run-{r:03}")
    }

    /// Run `r`'s checkpoint.
    pub fn checkpoint(r: usize) -> String {
        format!("{}/{}.json", Self::CHECKPOINTS, Self::run(r))
    }

    /// A recorded episode of run `r`, before or after its learning: its trajectory or its
    /// samples.
    pub fn episode(r: usize, when: When, what: Recorded) -> String {
        let when = match when {
            When::Before => "before",
            When::After => "after",
        };
        let what = match what {
            Recorded::Trajectory => "trajectory",
            Recorded::Samples => "samples",
        };
        format!("{}/{}-{when}-{what}.csv", Self::EPISODES, Self::run(r))
    }
}

/// Which of a run's policies a recorded episode ran: the initial or the learned one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum When {
    /// The configuration's initial policy.
    Before,
    /// The run's final policy.
    After,
}

/// What of a recorded episode a file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Recorded {
    /// The trajectory, a row every `episode.record_interval_s`.
    Trajectory,
    /// The samples: the states, actions and rewards of the sample intervals.
    Samples,
}

/// A folder that results are written into.
#[derive(Debug, Clone)]
pub struct RunFolder {
    dir: PathBuf,
}

/// The kind of result a run folder holds: the command that wrote it, recorded in
/// `meta.json` (`"command"`), by which its report is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunKind {
    /// One episode (`gaitlab simulate --out`).
    Simulate,
    /// A learning experiment (`gaitlab experiment`).
    Experiment,
    /// Learners side by side (`gaitlab compare`).
    Compare,
    /// A velocity–power front (`gaitlab pareto`).
    Pareto,
    /// The constant policies of a grid (`gaitlab landscape`).
    Landscape,
}

/// What `meta.json` records about a run.
#[derive(Debug, Serialize, Deserialize)]
pub struct Meta {
    /// The kind of run (the command that wrote the folder).
    pub command: RunKind,
    /// The seed of the run's random draws, where it has one.
    pub seed: Option<u64>,
    /// The code version that wrote the folder ([`code_version`]).
    pub code_version: String,
    /// Wall-clock time of the whole command (s), where it is long.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall_time_s: Option<f64>,
    /// Worker threads (results do not depend on them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jobs: Option<usize>,
    /// An experiment's thread time by part, summed over the runs that ran here (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_split: Option<gaittask::experiment::TimeSplit>,
}

impl RunFolder {
    /// Checks that `dir` can take a new result: it must not exist, or be an empty folder, so
    /// that nothing already there is overwritten. Creates nothing.
    pub fn ensure_new(dir: &Path) -> anyhow::Result<()> {
        if dir.exists() {
            let empty = std::fs::read_dir(dir)
                .map(|mut d| d.next().is_none())
                .unwrap_or(false);
            anyhow::ensure!(
                dir.is_dir() && empty,
                "{} already exists{}: choose another --out; nothing was written",
                dir.display(),
                if dir.is_dir() {
                    " and holds files"
                } else {
                    " and is not a folder"
                }
            );
        }
        Ok(())
    }

    /// Creates the folder `dir` for a new result ([`RunFolder::ensure_new`]).
    pub fn create_new(dir: &Path) -> anyhow::Result<Self> {
        Self::ensure_new(dir)?;
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        Ok(Self {
            dir: dir.to_path_buf(),
        })
    }

    /// An existing run folder: one that holds `expected` (the file its kind of result
    /// needs).
    pub fn open(dir: &Path, expected: &str) -> anyhow::Result<Self> {
        anyhow::ensure!(
            dir.is_dir(),
            "{}: no such folder (expected a run folder written by gaitlab)",
            dir.display()
        );
        anyhow::ensure!(
            dir.join(expected).is_file(),
            "{} holds no {expected}: not a run folder of this kind",
            dir.display()
        );
        Ok(Self {
            dir: dir.to_path_buf(),
        })
    }

    /// Takes the folder's lock for as long as the returned file lives (the operating system
    /// releases it when the process ends, however it ends): a second command on the same
    /// folder is refused while one runs.
    pub fn lock(&self) -> anyhow::Result<std::fs::File> {
        let path = self.dir.join(Layout::LOCK);
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .with_context(|| format!("opening {}", path.display()))?;
        match file.try_lock() {
            Ok(()) => Ok(file),
            Err(std::fs::TryLockError::WouldBlock) => anyhow::bail!(
                "{} is in use by another gaitlab command; wait for it to finish",
                self.dir.display()
            ),
            Err(std::fs::TryLockError::Error(e)) => {
                Err(e).with_context(|| format!("locking {}", path.display()))
            }
        }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Writes `name` whole: to `name.tmp`, then renamed.
    pub fn write(&self, name: &str, contents: &[u8]) -> anyhow::Result<PathBuf> {
        let path = self.dir.join(name);
        let tmp = self.dir.join(format!("{name}.tmp"));
        let written = std::fs::write(&tmp, contents)
            .with_context(|| format!("writing {}", tmp.display()))
            .and_then(|()| {
                std::fs::rename(&tmp, &path)
                    .with_context(|| format!("renaming to {}", path.display()))
            });
        if written.is_err() {
            // a full disk leaves no half-written file behind, under any name
            let _ = std::fs::remove_file(&tmp);
        }
        written.map(|()| path)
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

    /// The kind of run the folder holds, from its `meta.json`.
    pub fn kind(&self) -> anyhow::Result<RunKind> {
        let path = self.dir.join(Layout::META);
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "{}: reading it (a run folder written by gaitlab has one)",
                path.display()
            )
        })?;
        let meta: Meta = serde_json::from_str(&text)
            .with_context(|| format!("{}: not gaitlab's meta.json", path.display()))?;
        Ok(meta.command)
    }

    /// Writes a value as TOML.
    pub fn write_toml(&self, name: &str, value: &impl Serialize) -> anyhow::Result<PathBuf> {
        self.write(name, toml::to_string_pretty(value)?.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layout_names_each_runs_files() {
        assert_eq!(Layout::run(7), "run-007");
        assert_eq!(Layout::checkpoint(12), "runs/run-012.json");
        assert_eq!(
            Layout::episode(3, When::After, Recorded::Samples),
            "episodes/run-003-after-samples.csv"
        );
    }

    #[test]
    fn a_write_that_fails_leaves_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("gaitlab-output-{}", std::process::id()));
        let folder = RunFolder::create_new(&dir.join("run")).unwrap();
        // (here its name is taken by a folder)
        std::fs::create_dir_all(folder.path().join("taken/inside")).unwrap();
        assert!(folder.write("taken", b"data").is_err());
        assert!(!folder.path().join("taken.tmp").exists());
        folder.write("written", b"data").unwrap();
        assert_eq!(
            std::fs::read(folder.path().join("written")).unwrap(),
            b"data"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
