//! The CSV tables the reports read (trajectory.csv, the experiments' tables), by column.

use std::path::Path;

use anyhow::Context;

use crate::chart::Series;

/// Columns of a CSV file by header name.
pub(crate) struct Table {
    pub(crate) header: Vec<String>,
    pub(crate) rows: Vec<Vec<f64>>,
}

impl Table {
    pub(crate) fn read(path: &Path) -> anyhow::Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .context("empty CSV")?
            .split(',')
            .map(str::to_string)
            .collect();
        let rows = lines
            .enumerate()
            .map(|(n, l)| {
                l.split(',')
                    .map(|f| {
                        // an empty field is a value that is not there
                        if f.is_empty() {
                            return Ok(f64::NAN);
                        }
                        f.parse::<f64>()
                            .with_context(|| format!("{} line {}: {f:?}", path.display(), n + 2))
                    })
                    .collect::<anyhow::Result<Vec<f64>>>()
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(Self { header, rows })
    }

    pub(crate) fn col(&self, name: &str) -> anyhow::Result<usize> {
        self.header
            .iter()
            .position(|h| h == name)
            .with_context(|| format!("the table has no column {name}"))
    }

    pub(crate) fn series(&self, x: &str, y: &str, label: &str) -> anyhow::Result<Series> {
        let (i, j) = (self.col(x)?, self.col(y)?);
        Ok(Series {
            color: None,
            name: label.to_string(),
            points: self.rows.iter().map(|r| (r[i], r[j])).collect(),
        })
    }
}
