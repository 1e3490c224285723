//! `gaitlab maxplus`: max-plus matrix operations on JSON input (Section 2-2-1,
//! runs::algebra).

use std::io::Read;

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use maxplus::Matrix;
use runs::algebra::{eigen, mul, parse_matrix, star};

/// Arguments of `gaitlab maxplus`.
#[derive(Debug, Args)]
pub struct MaxplusArgs {
    #[command(subcommand)]
    pub op: MaxplusOp,
}

/// A matrix is a JSON array of rows, numbers for finite entries and `null` for ε, given as
/// an argument or, when the argument is `-` or absent, on standard input.
#[derive(Debug, Subcommand)]
pub enum MaxplusOp {
    /// Kleene star A* = E (+) A (+) A^2 (+) ... (Eq. 2-46); an error if A has a positive cycle.
    Star {
        /// The matrix, e.g. '[[null, 1], [-2, null]]'; `-` or absent: standard input.
        matrix: Option<String>,
    },
    /// Eigenvalue per node and eigenvector (Eq. 2-48) by Howard's policy iteration.
    Eigen {
        /// The matrix, e.g. '[[3, 7], [2, 4]]'; `-` or absent: standard input.
        matrix: Option<String>,
    },
    /// Max-plus product A (x) B (Eq. 2-41).
    Mul {
        /// Left matrix; `-`: standard input.
        a: String,
        /// Right matrix; `-`: standard input.
        b: String,
    },
}

fn read_matrix(name: &str, arg: Option<&str>, stdin_used: &mut bool) -> anyhow::Result<Matrix> {
    let text = match arg {
        Some(text) if text != "-" => text.to_string(),
        _ => {
            if *stdin_used {
                bail!("matrix {name}: standard input was already read for another matrix");
            }
            *stdin_used = true;
            let mut s = String::new();
            std::io::stdin()
                .read_to_string(&mut s)
                .with_context(|| format!("matrix {name}: reading standard input"))?;
            s
        }
    };
    parse_matrix(name, &text)
}

/// Runs `gaitlab maxplus`.
pub fn run(args: &MaxplusArgs) -> anyhow::Result<String> {
    let mut stdin_used = false;
    let value = match &args.op {
        MaxplusOp::Star { matrix } => star(&read_matrix("A", matrix.as_deref(), &mut stdin_used)?)?,
        MaxplusOp::Eigen { matrix } => {
            eigen(&read_matrix("A", matrix.as_deref(), &mut stdin_used)?)?
        }
        MaxplusOp::Mul { a, b } => {
            let a = read_matrix("A", Some(a), &mut stdin_used)?;
            let b = read_matrix("B", Some(b), &mut stdin_used)?;
            mul(&a, &b)?
        }
    };
    Ok(serde_json::to_string(&value)? + "\n")
}
