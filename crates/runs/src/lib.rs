//! runs: gaitlab's application services (docs/architecture.md), below the command line and
//! the Python package and above the task (`gaittask`): each kind of result a typed request
//! turns into a run folder with the resolved configuration, the seed and the code version
//! beside it ([`folder`]). Nothing here draws a report (the `report` crate does, from the
//! folder) or parses a command line.
//!
//! - [`experiment`]: the thesis's learning experiments (Chapter 5) with checkpoints, resume
//!   and the run pool; [`portable`] splits one into runs done elsewhere.
//! - [`compare`]: learners side by side; [`pareto`]: the velocity–power front;
//!   [`landscape`]: every constant policy of a grid.
//! - [`simulate`]: one episode (Sections 4-3, 5-1); [`schedule`]: a gait's max-plus schedule
//!   (Section 2-2-2); [`algebra`]: max-plus matrix operations (Section 2-2-1).
//! - [`bench`]: the simulator's benchmarks (speed, accuracy against RK4, the benchmark set's
//!   figures and robust verdicts) and the learning task's episodes timed.

pub mod algebra;
pub mod bench;
pub mod compare;
pub mod control;
pub mod experiment;
pub mod folder;
pub mod landscape;
pub mod pareto;
pub mod portable;
pub mod schedule;
pub mod simulate;
mod stats;

use std::path::{Path, PathBuf};

pub use control::Control;
pub use folder::{Layout, Meta, Recorded, RunFolder, RunKind, When, code_version};

/// What a request wrote: its folder, the folders of the experiments within it (a
/// comparison's learners, a front's weights), and what the command prints. Each folder's
/// report is the caller's to draw.
#[derive(Debug)]
pub struct Written {
    /// The request's folder.
    pub folder: PathBuf,
    /// The experiments' folders within it.
    pub parts: Vec<PathBuf>,
    /// What the command prints.
    pub text: String,
}

impl Written {
    /// Every folder written, the parts first (the report of the whole links to theirs).
    pub fn folders(&self) -> impl Iterator<Item = &Path> {
        self.parts
            .iter()
            .map(PathBuf::as_path)
            .chain(std::iter::once(self.folder.as_path()))
    }
}
