//! docs/architecture.md's "where a new piece goes" row for a report kind, checked by adding a
//! throwaway one from the building blocks alone (the table, the chart, the HTML), as a module
//! of this crate drawing a folder's files; `write_report`'s arm for its `runs::RunKind` is
//! the other place the row names.

use std::path::Path;

use runs::RunFolder;

use crate::chart::{Figure, draw_figures};
use crate::html::{html_escape, page};
use crate::table::Table;

/// The throwaway kind's report: `curve.csv`'s `y` against `x`, drawn with its title.
fn curve_report(folder: &RunFolder, title: &str) -> anyhow::Result<()> {
    let table = Table::read(&folder.path().join("curve.csv"))?;
    let mut figure = Figure::new("curve", "y against x");
    figure.title = title.into();
    figure.x_label = "x".into();
    figure.y_label = "y".into();
    figure.series.push(table.series("x", "y", "the curve")?);
    let figures = draw_figures(folder, &[figure], false)?;
    let body = format!("<p>{}</p>\n{figures}", html_escape(title));
    folder.write("report.html", page(title, &body).as_bytes())?;
    Ok(())
}

#[test]
fn a_new_report_kind_is_one_module_of_building_blocks() {
    let dir = std::env::temp_dir().join(format!("gaitlab-new-kind-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let folder = RunFolder::create_new(&dir).unwrap();
    folder.write("curve.csv", b"x,y\n0,1\n1,3\n2,2\n").unwrap();
    curve_report(&folder, "a <throwaway> kind").unwrap();
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("<img src=\"curve.svg\""), "{html}");
    assert!(html.contains("a &lt;throwaway&gt; kind"));
    let svg = std::fs::read_to_string(dir.join("curve.svg")).unwrap();
    // the curve: a line through the three points
    let line = |l: &&str| {
        let points = l.split("points=\"").nth(1).unwrap_or("");
        points
            .split('"')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .count()
            == 3
    };
    assert!(svg.lines().filter(line).count() == 1, "{svg}");
    std::fs::remove_dir_all(Path::new(&dir)).unwrap();
}
