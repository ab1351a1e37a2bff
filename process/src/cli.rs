//! The command line's conventions: the parsers every binary's ids and skills go through, and the
//! exit code of a mistake of the user's.

use tennis_protocol::{valid_id, InvalidId};
use tennis_sim::BestOf;

/// For a mistake of the user's (an argument, a file they named): prints `error: ...` on one line
/// and exits with code 2, the convention of every binary here.
pub fn exit_bad_input(error: impl std::fmt::Display) -> ! {
    eprintln!("error: {error}");
    std::process::exit(2)
}

/// The command-line parser of every opponent skill: a number in [0, 1].
pub fn parse_skill(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(skill) if (0.0..=1.0).contains(&skill) => Ok(skill),
        _ => Err(format!("{text:?} is not an opponent skill: use a number in [0, 1]")),
    }
}

/// The command-line parser of every `--best-of`: 1 or 3 sets.
pub fn parse_best_of(text: &str) -> Result<BestOf, String> {
    match text {
        "1" => Ok(BestOf::One),
        "3" => Ok(BestOf::Three),
        other => Err(format!("best of {other:?}: use 1 or 3")),
    }
}

/// The command-line parser of every `--run-id` and `--actor-id`: a bad id is refused by the
/// argument parser (one line, exit 2) before anything is opened or written.
pub fn parse_id(id: &str) -> Result<String, InvalidId> {
    if valid_id(id) {
        Ok(id.to_string())
    } else {
        Err(InvalidId(id.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_and_skills_are_checked_as_the_command_line_is_parsed() {
        assert_eq!(parse_id("seed.1"), Ok("seed.1".to_string()));
        for bad in ["", "..", "a/b", ".hidden"] {
            assert!(parse_id(bad).is_err(), "{bad:?}");
        }
        assert_eq!(parse_skill("0.9"), Ok(0.9));
        assert_eq!(parse_best_of("1"), Ok(BestOf::One));
        assert!(parse_best_of("5").is_err());
        for bad in ["1.5", "-0.1", "x", "NaN"] {
            assert!(parse_skill(bad).is_err(), "{bad:?}");
        }
    }
}
