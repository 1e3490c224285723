//! Every subcommand's help shows an example, and the example is a valid command line.

use gaitlab::cli::{command, examples, try_parse_from};

#[test]
fn every_subcommand_has_an_example_that_parses() {
    let names: Vec<String> = command()
        .get_subcommands()
        .map(|s| s.get_name().to_string())
        .collect();
    let examples = examples();
    assert_eq!(examples.len(), names.len(), "{examples:?}");
    for (name, example) in &examples {
        let words = shell_words(example);
        assert_eq!(
            words[..2],
            ["gaitlab".to_string(), name.clone()],
            "{example}"
        );
        if let Err(e) = try_parse_from(&words) {
            panic!("{example}: {e}");
        }
    }
}

/// The command lines of README.md's shell blocks: `gaitlab ...` and `cargo run ... -p gaitlab
/// -- ...`, as the words after the program's name, comments cut off.
fn readme_command_lines() -> Vec<Vec<String>> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md"))
        .expect("README.md");
    let mut lines = Vec::new();
    for block in readme.split("```sh\n").skip(1) {
        let block = block.split("```").next().unwrap_or_default();
        for line in block.lines() {
            let line = line.split(" # ").next().unwrap_or_default().trim();
            let rest = line
                .strip_prefix("cargo run --release -p gaitlab -- ")
                .or_else(|| line.strip_prefix("gaitlab "));
            if let Some(rest) = rest {
                lines.push(shell_words(&format!("gaitlab {rest}")));
            }
        }
    }
    lines
}

#[test]
fn every_gaitlab_line_of_the_readme_parses() {
    let lines = readme_command_lines();
    assert!(lines.len() >= 8, "{lines:?}");
    for words in &lines {
        if let Err(e) = try_parse_from(words) {
            panic!("README.md: {}: {e}", words.join(" "));
        }
    }
}

#[test]
fn the_readme_starts_with_what_install_a_first_command_and_the_quick_start() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md"))
        .expect("README.md");
    let first: String = readme.lines().take(60).collect::<Vec<_>>().join("\n");
    for expected in [
        "## Install",
        "cargo install --path crates/gaitlab",
        "gaitlab simulate",
        "cargo run --release -p gaitlab -- experiment configs/exp1-flat.toml",
        ".ci/run",
    ] {
        assert!(
            first.contains(expected),
            "the README's first 60 lines lack {expected:?}"
        );
    }
}

/// The words of a one-line example: split at spaces, single quotes keeping a word whole.
fn shell_words(line: &str) -> Vec<String> {
    let (mut words, mut word, mut quoted) = (Vec::new(), String::new(), false);
    for c in line.chars() {
        match c {
            '\'' => quoted = !quoted,
            ' ' if !quoted => words.extend((!word.is_empty()).then(|| std::mem::take(&mut word))),
            c => word.push(c),
        }
    }
    words.extend((!word.is_empty()).then_some(word));
    words
}

#[test]
fn docs_configuration_md_is_what_config_defaults_prints() {
    let page = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/configuration.md"
    ))
    .expect("docs/configuration.md");
    let printed = gaitlab::cli::run(try_parse_from(["gaitlab", "config", "--defaults"]).unwrap())
        .expect("config --defaults");
    assert!(
        page == printed,
        "docs/configuration.md differs from `gaitlab config --defaults`: regenerate it with `gaitlab config --defaults > docs/configuration.md`"
    );
}
