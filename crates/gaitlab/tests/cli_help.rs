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
