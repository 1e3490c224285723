//! Reports as a user opens them: every figure exists and is an SVG document, the page
//! references only files that exist, and `gaitlab report` redraws them from the saved files.

use std::path::Path;

mod common;
use common::{gaitlab, ok, small_config, temp_dir};

/// The text elements of an SVG that plotters wrote: `(x, y, text)`.
fn svg_texts(svg: &str) -> Vec<(String, String, String)> {
    svg.split("<text x=\"")
        .skip(1)
        .filter_map(|rest| {
            let (x, rest) = rest.split_once('"')?;
            let (_, rest) = rest.split_once("y=\"")?;
            let (y, rest) = rest.split_once('"')?;
            let (_, rest) = rest.split_once('>')?;
            let (text, _) = rest.split_once("</text>")?;
            Some((x.into(), y.into(), text.trim().into()))
        })
        .collect()
}

/// Every SVG in `dir` is fit for a paper: its tick labels (the numbers sharing an x or a y
/// coordinate, three or more: an axis) have at most six significant digits and repeat none,
/// and each heatmap (`landscape-*.svg`) has its colour bar. Returns how many it read.
fn check_figures(dir: &Path) -> usize {
    let mut read = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "svg") {
            continue;
        }
        read += 1;
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let svg = std::fs::read_to_string(&path).unwrap();
        let numbers: Vec<(String, String, String)> = svg_texts(&svg)
            .into_iter()
            .filter(|(_, _, t)| !t.is_empty() && t.parse::<f64>().is_ok())
            .collect();
        for (_, _, t) in &numbers {
            let digits = t.chars().filter(char::is_ascii_digit).collect::<String>();
            let significant = digits.trim_start_matches('0').len();
            assert!(
                significant <= 6,
                "{name}: tick label {t} has {significant} digits"
            );
            let negative_zero = t.starts_with('-') && t[1..].chars().all(|c| c == '0' || c == '.');
            assert!(!negative_zero, "{name}: tick label {t}");
        }
        for axis in [0, 1] {
            let mut groups: std::collections::BTreeMap<&str, Vec<&str>> = Default::default();
            for (x, y, t) in &numbers {
                groups
                    .entry(if axis == 0 { x } else { y })
                    .or_default()
                    .push(t);
            }
            for labels in groups.values().filter(|l| l.len() >= 3) {
                let mut sorted = labels.clone();
                sorted.sort();
                sorted.dedup();
                assert_eq!(
                    sorted.len(),
                    labels.len(),
                    "{name}: repeated tick labels {labels:?}"
                );
            }
        }
        if name.starts_with("landscape-") {
            assert!(svg.contains("scale: "), "{name}: no colour bar");
        }
    }
    read
}

/// Runs the experiment `config` with 2 runs of 2 updates into `dir/run`; returns the folder
/// and what it printed.
fn small_experiment(config: &Path, dir: &Path) -> (std::path::PathBuf, String) {
    let out = dir.join("run");
    let text = ok(&[
        "experiment",
        config.to_str().unwrap(),
        "--runs",
        "2",
        "--updates",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    (out, text)
}

/// The `src` and `href` targets of a page.
fn references(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["src=\"", "href=\""] {
        for part in html.split(attr).skip(1) {
            out.push(part.split('"').next().unwrap().to_string());
        }
    }
    out
}

fn check_report(dir: &Path, figures: &[&str]) {
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    let refs = references(&html);
    for f in figures {
        assert!(refs.iter().any(|r| r == f), "report.html shows {f}");
        let svg = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(
            svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
            "{f} is an SVG document"
        );
        assert!(svg.contains("<text"), "{f} has labels");
    }
    for r in refs {
        assert!(!r.contains("://"), "no network reference: {r}");
        assert!(
            dir.join(&r).exists(),
            "report.html references {r}, which exists"
        );
    }
}

#[test]
fn simulate_writes_a_report_with_figures_and_animation() {
    let dir = temp_dir("report-sim");
    ok(&[
        "simulate",
        "--duration",
        "3.2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(check_figures(&dir) >= 7, "the episode's figures read");
    let figures = [
        "body.svg",
        "velocity.svg",
        "power.svg",
        "tracking.svg",
        "voltage.svg",
        "tip-path.svg",
    ];
    check_report(&dir, &figures);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        html.contains("<canvas id=\"anim\"") && html.contains("gaitlabPlayer('anim', [["),
        "animation embedded"
    );
    // 3.2 s at one frame per 20 ms: 160 frames
    assert!(html.matches("],[").count() > 150, "frames every 20 ms");
    // the summary in units, no number written to 17 digits
    let summary = html.split("<h2>Summary</h2>").nth(1).unwrap();
    let summary = summary.split("</table>").next().unwrap();
    assert!(
        summary.contains(" m/s") && summary.contains(" W over the whole episode"),
        "{summary}"
    );
    assert!(
        !summary
            .as_bytes()
            .windows(10)
            .any(|w| w.iter().all(u8::is_ascii_digit)),
        "{summary}"
    );
    // redrawn from the saved files
    std::fs::remove_file(dir.join("power.svg")).unwrap();
    ok(&["report", dir.to_str().unwrap()]);
    check_report(&dir, &figures);
    // PNG on request, rasterized with the embedded font
    ok(&["report", dir.to_str().unwrap(), "--png"]);
    for f in figures {
        let png = std::fs::read(dir.join(f.replace(".svg", ".png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{f} as PNG");
        assert!(png.len() > 5_000, "{f}: a real picture");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn experiment_writes_a_report_next_to_the_thesis() {
    let dir = temp_dir("report-exp");
    std::fs::create_dir_all(&dir).unwrap();
    let path = small_config(&dir, "thesis/exp1-flat.toml", &[]);
    let (out, text) = small_experiment(&path, &dir);
    assert!(text.contains("report.html"));
    check_report(&out, &["returns.svg", "runs.svg", "parameters.svg"]);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    // counts as whole numbers, changes in percent, beside the thesis's
    assert!(
        html.contains("<tr><th>valid runs</th><td>2</td><td>29</td>"),
        "valid runs"
    );
    assert!(html.contains("<tr><th>runs failed (the simulation)</th><td>0</td>"));
    let improvement = html
        .split("<tr><th>mean improvement</th><td>")
        .nth(1)
        .unwrap();
    assert!(improvement.split("</td>").next().unwrap().ends_with('%'));
    assert!(
        improvement.contains("<td>+17.0%</td>"),
        "the thesis's +17% as a percentage"
    );
    // before / after of the chosen runs: figures and two animations each
    let runs: Vec<String> = std::fs::read_dir(out.join("episodes"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        runs.iter().any(|f| f.ends_with("-before-trajectory.csv"))
            && runs.iter().any(|f| f.ends_with("-after-samples.csv")),
        "{runs:?}"
    );
    let r = runs
        .iter()
        .find(|f| f.ends_with("-after-samples.csv"))
        .unwrap()[4..7]
        .to_string();
    let figures: Vec<String> = [
        "actions",
        "state-z",
        "state-phase",
        "power",
        "reference",
        "rewards",
        "influence-phi_l",
        "influence-phi_t",
    ]
    .iter()
    .map(|f| format!("run-{r}-{f}.svg"))
    .collect();
    check_report(
        &out,
        &figures.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    let n: usize = r.parse().unwrap();
    assert!(
        html.contains(&format!("id=\"anim-{n}-before\""))
            && html.contains(&format!("id=\"anim-{n}-after\""))
    );
    assert!(
        html.contains("0.2285"),
        "the thesis's initial return is shown"
    );
    let err = gaitlab(&["report", dir.join("nothing").to_str().unwrap()]);
    assert!(!err.status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Debian's Chromium, where the machine has it (`.ci/run` installs it).
fn chromium() -> Option<&'static str> {
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .into_iter()
        .find(|p| Path::new(p).exists())
}

/// The page's DOM after `budget_ms` of virtual time in headless Chromium.
fn dom_after(browser: &str, page: &Path, budget_ms: u32, profile: &Path) -> String {
    let out = std::process::Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            &format!("--user-data-dir={}", profile.display()),
            &format!("--virtual-time-budget={budget_ms}"),
            "--dump-dom",
        ])
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("chromium starts");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn readout(dom: &str) -> String {
    dom.split("<span id=\"anim-readout\"")
        .nth(1)
        .and_then(|s| s.split_once('>'))
        .and_then(|(_, s)| s.split("</span>").next())
        .unwrap_or("")
        .to_string()
}

#[test]
fn report_renders_in_a_browser_and_the_animation_advances() {
    let Some(browser) = chromium() else {
        eprintln!(
            "SKIPPED: no Chromium at /usr/bin/chromium (install Debian's chromium package to run this test)"
        );
        return;
    };
    let dir = temp_dir("report-browser");
    ok(&[
        "simulate",
        "--duration",
        "3.2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let page = dir.join("report.html");
    let early = dom_after(browser, &page, 100, &dir.join("profile-a"));
    let late = dom_after(browser, &page, 1500, &dir.join("profile-b"));
    for dom in [&early, &late] {
        assert!(dom.contains("<canvas id=\"anim\""), "the page rendered");
        let errors = dom
            .split("<div id=\"errors\"")
            .nth(1)
            .and_then(|s| s.split("</div>").next())
            .unwrap_or("");
        assert!(
            !errors.contains("script error"),
            "no script errors: {errors}"
        );
    }
    let (a, b) = (readout(&early), readout(&late));
    assert!(
        a.starts_with("t = ") && b.starts_with("t = "),
        "the animation drew: {a:?} {b:?}"
    );
    assert_ne!(a, b, "the animation advances");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_experiment_with_a_landscape_draws_the_runs_over_it() {
    let dir = temp_dir("report-landscape");
    let landscape =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/landscape/exp1-flat.json");
    let path = small_config(
        &dir,
        "exp1-flat.toml",
        &[(
            "experiment",
            "landscape",
            toml::Value::String(landscape.to_string_lossy().into_owned()),
        )],
    );
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&landscape).unwrap()).unwrap();
    let best = &best["best"];
    let (out, text) = small_experiment(&path, &dir);
    let optimum = format!(
        "landscape optimum  {:.4}",
        best["average_return"].as_f64().unwrap()
    );
    assert!(text.contains(&optimum), "{optimum}: {text}");
    check_report(&out, &["landscape-return.svg", "returns.svg"]);
    let svg = std::fs::read_to_string(out.join("landscape-return.svg")).unwrap();
    assert!(
        svg.contains("run 0") && svg.contains("run 1"),
        "both runs' paths"
    );
    let label = format!(
        "best feasible ({:.2}, {:.2})",
        best["phi_l"].as_f64().unwrap(),
        best["phi_t"].as_f64().unwrap()
    );
    assert!(svg.contains(&label), "{label}");
    assert!(check_figures(&out) >= 5, "the report's figures read");
    // the landscape travels with the folder: the report redraws without the configs/ file
    assert!(out.join("landscape.json").exists());
    ok(&["report", out.to_str().unwrap()]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_experiment_2_folder_stands_alone() {
    // The ground profile's points are inline in the folder's config.toml, so that the report
    // redraws and the run resumes from any working directory.
    let dir = temp_dir("report-standalone");
    let config = small_config(&dir, "exp2-rough.toml", &[]);
    let (run, _) = small_experiment(&config, &dir);
    let saved = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(saved.contains("kind = \"points\""), "{saved}");
    assert!(!saved.contains("exp2-profile.csv"), "{saved}");
    let profile =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/terrain/exp2-profile.csv");
    let inline = gaittask::experiment::ExperimentConfig::load(&run.join("config.toml")).unwrap();
    let file = gaittask::config::TerrainConfig::Profile { file: profile };
    let height = |t: &gaittask::config::TerrainConfig| t.build().unwrap().height(1.234);
    assert_eq!(height(&inline.scenario.terrain), height(&file));
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let absolute = run.canonicalize().unwrap();
    let in_dir = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_gaitlab"))
            .args(args)
            .current_dir(&elsewhere)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    in_dir(&["report", absolute.to_str().unwrap()]);
    in_dir(&[
        "experiment",
        config.to_str().unwrap(),
        "--resume",
        "--updates",
        "3",
        "--out",
        absolute.to_str().unwrap(),
    ]);
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("results.json")).unwrap()).unwrap();
    assert_eq!(
        results["summary"]["mean_return"].as_array().unwrap().len(),
        3
    );
    let _ = std::fs::remove_dir_all(&dir);
}
