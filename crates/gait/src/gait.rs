//! Gaits as sequences of leg sets (Eq. 2-51, 2-52) and their text notation.

use std::fmt;

use thiserror::Error;

/// A gait: leg sets that lift off together, in order; set `j` lifts off only after set `j-1`
/// touched down (`≺`, Eq. 2-52), and set 1 after set `m` of the previous cycle.
///
/// Every leg `0..n_legs` is in exactly one set.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Gait {
    n_legs: usize,
    sets: Vec<Vec<usize>>,
}

/// Named gaits of a six-legged robot with the numbering of the thesis: front-left 1,
/// front-right 2, middle-left 3, middle-right 4, rear-left 5, rear-right 6.
///
/// - `tripod`: `{1,4,5} ≺ {2,3,6}` (Section 2-2-2), the gait of the thesis's experiments.
/// - `tetrapod`: `{1,4} ≺ {5,2} ≺ {3,6}`: two legs swing at a time, one of each side, and
///   each side runs a rear-to-front wave.
/// - `ripple`: `{5} ≺ {2} ≺ {3} ≺ {6} ≺ {1} ≺ {4}`: one leg at a time, the two sides'
///   rear-to-front waves interleaved half a cycle apart.
/// - `wave`: `{5} ≺ {3} ≺ {1} ≺ {6} ≺ {4} ≺ {2}`: one leg at a time, a rear-to-front wave on
///   the left side, then on the right.
/// - `pronk`: `{1,2,3,4,5,6}`: all legs together.
pub const NAMED_GAITS: [(&str, &str); 5] = [
    ("tripod", "{1,4,5} < {2,3,6}"),
    ("tetrapod", "{1,4} < {5,2} < {3,6}"),
    ("ripple", "{5} < {2} < {3} < {6} < {1} < {4}"),
    ("wave", "{5} < {3} < {1} < {6} < {4} < {2}"),
    ("pronk", "{1,2,3,4,5,6}"),
];

/// Why a gait text was rejected. Leg numbers are as written (from 1); positions are
/// character offsets from 0.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum GaitError {
    #[error("empty gait: expected leg sets such as {{1,4,5}} < {{2,3,6}}")]
    /// No leg set at all.
    Empty,
    #[error("unexpected {found} at position {position}: expected {expected}")]
    /// A character that does not belong where it stands.
    BadToken {
        /// Character offset in the text, from 0.
        position: usize,
        /// What the text has there.
        found: String,
        /// What was expected.
        expected: &'static str,
    },
    #[error("leg set {set} is empty: every set needs at least one leg")]
    /// A leg set without legs.
    EmptySet {
        /// The leg set, numbered from 1.
        set: usize,
    },
    #[error("unknown leg {leg} at position {position}: legs are numbered 1..={n_legs}")]
    /// A leg number beyond the robot.
    UnknownLeg {
        /// The leg, numbered from 1.
        leg: usize,
        /// Character offset in the text, from 0.
        position: usize,
        /// The robot's number of legs.
        n_legs: usize,
    },
    #[error("leg {leg} is in leg set {first} and again in leg set {second}")]
    /// A leg in two sets.
    DuplicateLeg {
        /// The leg, numbered from 1.
        leg: usize,
        /// The first leg set holding it, from 1.
        first: usize,
        /// The second, from 1.
        second: usize,
    },
    #[error("legs {legs:?} are in no leg set: every leg of the {n_legs}-legged robot needs one")]
    /// Legs in no set.
    MissingLegs {
        /// The legs missing, numbered from 1.
        legs: Vec<usize>,
        /// The robot's number of legs.
        n_legs: usize,
    },
    /// A named gait for a robot that has not six legs.
    #[error(
        "the named gait {name:?} is for six legs; for a robot of {n_legs} legs give its leg sets, e.g. {{1,4}} < {{2,3}} for four"
    )]
    NamedForSixLegs {
        /// The name given.
        name: String,
        /// The robot's number of legs.
        n_legs: usize,
    },
    /// A name that is not a named gait.
    #[error(
        "unknown gait name {name:?}: expected one of {known} or a gait such as {{1,4,5}} < {{2,3,6}}"
    )]
    UnknownName {
        /// The name given.
        name: String,
        /// The names known.
        known: String,
    },
}

impl Gait {
    /// A gait from leg sets of 0-based legs, checked as the parser checks text.
    pub fn from_sets(sets: Vec<Vec<usize>>, n_legs: usize) -> Result<Self, GaitError> {
        if sets.is_empty() {
            return Err(GaitError::Empty);
        }
        let mut owner: Vec<Option<usize>> = vec![None; n_legs];
        for (s, set) in sets.iter().enumerate() {
            if set.is_empty() {
                return Err(GaitError::EmptySet { set: s + 1 });
            }
            for &leg in set {
                if leg >= n_legs {
                    return Err(GaitError::UnknownLeg {
                        leg: leg + 1,
                        position: 0,
                        n_legs,
                    });
                }
                if let Some(first) = owner[leg] {
                    return Err(GaitError::DuplicateLeg {
                        leg: leg + 1,
                        first: first + 1,
                        second: s + 1,
                    });
                }
                owner[leg] = Some(s);
            }
        }
        let missing: Vec<usize> = (0..n_legs)
            .filter(|&l| owner[l].is_none())
            .map(|l| l + 1)
            .collect();
        if !missing.is_empty() {
            return Err(GaitError::MissingLegs {
                legs: missing,
                n_legs,
            });
        }
        Ok(Self { n_legs, sets })
    }

    /// Parses the thesis's notation, `{1,4,5} < {2,3,6}` (`≺` also accepted), for a robot
    /// with `n_legs` legs numbered from 1.
    pub fn parse(text: &str, n_legs: usize) -> Result<Self, GaitError> {
        let tokens = tokenize(text)?;
        if tokens.is_empty() {
            return Err(GaitError::Empty);
        }
        let mut sets: Vec<Vec<usize>> = Vec::new();
        let mut it = tokens.into_iter().peekable();
        loop {
            expect(it.next(), Tok::Open, "'{' opening a leg set", text)?;
            let mut set = Vec::new();
            if matches!(it.peek(), Some((_, Tok::Close))) {
                return Err(GaitError::EmptySet {
                    set: sets.len() + 1,
                });
            }
            loop {
                match it.next() {
                    Some((pos, Tok::Leg(leg))) => {
                        if leg == 0 || leg > n_legs {
                            return Err(GaitError::UnknownLeg {
                                leg,
                                position: pos,
                                n_legs,
                            });
                        }
                        set.push(leg - 1);
                    }
                    other => return Err(bad(other, "a leg number", text)),
                }
                match it.next() {
                    Some((_, Tok::Comma)) => continue,
                    Some((_, Tok::Close)) => break,
                    other => return Err(bad(other, "',' or '}'", text)),
                }
            }
            sets.push(set);
            match it.next() {
                None => break,
                Some((_, Tok::Precedes)) => continue,
                other => return Err(bad(other, "'<' between leg sets, or the end", text)),
            }
        }
        Self::from_sets(sets, n_legs)
    }

    /// A named gait of [`NAMED_GAITS`] (six legs).
    pub fn named(name: &str) -> Result<Self, GaitError> {
        let (_, text) = NAMED_GAITS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .ok_or_else(|| GaitError::UnknownName {
                name: name.to_string(),
                known: NAMED_GAITS
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        Self::parse(text, 6)
    }

    /// A gait name of [`NAMED_GAITS`] or a gait in the thesis's notation: text containing
    /// `{` is parsed, anything else is looked up as a name.
    pub fn from_name_or_notation(text: &str, n_legs: usize) -> Result<Self, GaitError> {
        if text.contains('{') {
            Self::parse(text, n_legs)
        } else {
            let gait = Self::named(text.trim())?;
            if gait.n_legs != n_legs {
                return Err(GaitError::NamedForSixLegs {
                    name: text.trim().to_string(),
                    n_legs,
                });
            }
            Ok(gait)
        }
    }

    /// The number of legs `n`.
    pub fn n_legs(&self) -> usize {
        self.n_legs
    }

    /// The number of leg sets `m`.
    pub fn n_sets(&self) -> usize {
        self.sets.len()
    }

    /// The leg sets, 0-based legs, in order.
    pub fn sets(&self) -> &[Vec<usize>] {
        &self.sets
    }

    /// The index of the set that holds `leg` (0-based).
    pub fn set_of(&self, leg: usize) -> usize {
        self.sets
            .iter()
            .position(|s| s.contains(&leg))
            .expect("every leg is in a set")
    }
}

impl fmt::Display for Gait {
    /// The thesis's notation with legs from 1: `{1,4,5} < {2,3,6}`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sets: Vec<String> = self
            .sets
            .iter()
            .map(|s| {
                let legs: Vec<String> = s.iter().map(|l| (l + 1).to_string()).collect();
                format!("{{{}}}", legs.join(","))
            })
            .collect();
        f.write_str(&sets.join(" < "))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tok {
    Open,
    Close,
    Comma,
    Precedes,
    Leg(usize),
}

fn tokenize(text: &str) -> Result<Vec<(usize, Tok)>, GaitError> {
    let mut out = Vec::new();
    let chars: Vec<(usize, char)> = text.chars().enumerate().collect();
    let mut i = 0;
    while i < chars.len() {
        let (pos, c) = chars[i];
        match c {
            c if c.is_whitespace() => {}
            '{' => out.push((pos, Tok::Open)),
            '}' => out.push((pos, Tok::Close)),
            ',' => out.push((pos, Tok::Comma)),
            '<' | '≺' => out.push((pos, Tok::Precedes)),
            c if c.is_ascii_digit() => {
                let start = i;
                while i < chars.len() && chars[i].1.is_ascii_digit() {
                    i += 1;
                }
                let digits: String = chars[start..i].iter().map(|&(_, c)| c).collect();
                let leg = digits.parse().map_err(|_| GaitError::BadToken {
                    position: pos,
                    found: format!("leg number {digits}"),
                    expected: "a leg number of the robot",
                })?;
                out.push((pos, Tok::Leg(leg)));
                continue;
            }
            other => {
                return Err(GaitError::BadToken {
                    position: pos,
                    found: format!("character {other:?}"),
                    expected: "'{', '}', ',', '<' or a leg number",
                });
            }
        }
        i += 1;
    }
    Ok(out)
}

fn describe(tok: Option<(usize, Tok)>, text: &str) -> (usize, String) {
    match tok {
        None => (text.chars().count(), "end of input".to_string()),
        Some((p, Tok::Open)) => (p, "'{'".into()),
        Some((p, Tok::Close)) => (p, "'}'".into()),
        Some((p, Tok::Comma)) => (p, "','".into()),
        Some((p, Tok::Precedes)) => (p, "'<'".into()),
        Some((p, Tok::Leg(l))) => (p, format!("leg number {l}")),
    }
}

fn bad(tok: Option<(usize, Tok)>, expected: &'static str, text: &str) -> GaitError {
    let (position, found) = describe(tok, text);
    GaitError::BadToken {
        position,
        found,
        expected,
    }
}

fn expect(
    tok: Option<(usize, Tok)>,
    want: Tok,
    expected: &'static str,
    text: &str,
) -> Result<(), GaitError> {
    match tok {
        Some((_, t)) if t == want => Ok(()),
        other => Err(bad(other, expected, text)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_tripod() {
        let g = Gait::parse("{1,4,5} < {2,3,6}", 6).unwrap();
        assert_eq!(g.sets(), &[vec![0, 3, 4], vec![1, 2, 5]]);
        assert_eq!(g.to_string(), "{1,4,5} < {2,3,6}");
        assert_eq!(Gait::parse("{1,4,5}≺{2,3,6}", 6).unwrap(), g);
        assert_eq!(Gait::named("tripod").unwrap(), g);
        assert_eq!(g.set_of(5), 1);
    }

    #[test]
    fn all_named_gaits_are_valid() {
        for (name, _) in NAMED_GAITS {
            let g = Gait::named(name).unwrap();
            assert_eq!(g.n_legs(), 6, "{name}");
        }
        assert_eq!(Gait::named("pronk").unwrap().n_sets(), 1);
        assert_eq!(Gait::named("wave").unwrap().n_sets(), 6);
    }

    #[test]
    fn errors_name_the_problem() {
        assert_eq!(Gait::parse("  ", 6), Err(GaitError::Empty));
        assert_eq!(
            Gait::parse("{1,4,7} < {2,3,6}", 6),
            Err(GaitError::UnknownLeg {
                leg: 7,
                position: 5,
                n_legs: 6
            })
        );
        assert_eq!(
            Gait::parse("{1,4,5} < {2,3,5,6}", 6),
            Err(GaitError::DuplicateLeg {
                leg: 5,
                first: 1,
                second: 2
            })
        );
        assert_eq!(
            Gait::parse("{1,4,5} < {} < {2,3,6}", 6),
            Err(GaitError::EmptySet { set: 2 })
        );
        assert_eq!(
            Gait::parse("{1,4,5} < {2,3}", 6),
            Err(GaitError::MissingLegs {
                legs: vec![6],
                n_legs: 6
            })
        );
        assert!(matches!(
            Gait::parse("{1,4,5} ; {2,3,6}", 6),
            Err(GaitError::BadToken { position: 8, .. })
        ));
        assert!(matches!(
            Gait::parse("{1,4,5} {2,3,6}", 6),
            Err(GaitError::BadToken { position: 8, .. })
        ));
        assert!(matches!(
            Gait::parse("{1,4,5", 6),
            Err(GaitError::BadToken { position: 6, .. })
        ));
        assert!(matches!(
            Gait::named("gallop"),
            Err(GaitError::UnknownName { .. })
        ));
        let msg = Gait::parse("{1,4,5} < {2,3}", 6).unwrap_err().to_string();
        assert!(msg.contains("[6]"), "{msg}");
    }

    #[test]
    fn other_robots() {
        let biped = Gait::parse("{1} < {2}", 2).unwrap();
        assert_eq!(biped.n_sets(), 2);
        let trot = Gait::parse("{1,4} < {2,3}", 4).unwrap();
        assert_eq!(trot.sets(), &[vec![0, 3], vec![1, 2]]);
        assert!(Gait::from_name_or_notation("tripod", 4).is_err());
        assert!(Gait::from_name_or_notation("tripod", 6).is_ok());
    }
}
