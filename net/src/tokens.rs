//! Who may attach: a token per seat, random from the operating system, compared in constant
//! time. The seat comes from the token and from nothing a client says.

use std::path::Path;

use serde::Deserialize;
use subtle::ConstantTimeEq;

use crate::protocol::Seat;

/// Shortest token a file may give, characters.
pub const MIN_TOKEN: usize = 16;

/// What a token opens.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Grant {
    /// The seat.
    pub seat: Seat,
    /// A trainee's own session (its index).
    pub session: Option<usize>,
}

/// The tokens of one server.
#[derive(Clone)]
pub struct Tokens {
    entries: Vec<(String, String, Grant)>,
}

impl std::fmt::Debug for Tokens {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Never the tokens themselves.
        f.debug_struct("Tokens").field("seats", &self.entries.len()).finish()
    }
}

/// A token file: `instructor`, optionally `observer`, and a token per trainee.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TokenFile {
    instructor: String,
    observer: Option<String>,
    #[serde(default)]
    trainees: std::collections::BTreeMap<String, String>,
}

fn random_token() -> Result<String, String> {
    let mut b = [0u8; 24];
    getrandom::fill(&mut b).map_err(|e| format!("no random numbers from the operating system: {e}"))?;
    Ok(b.iter().map(|x| format!("{x:02x}")).collect())
}

impl Tokens {
    /// Fresh tokens: the instructor's, the observers', and one for each trainee (in order).
    ///
    /// # Errors
    /// The operating system gave no random numbers.
    pub fn generate(trainees: &[String]) -> Result<Self, String> {
        let mut entries = vec![
            ("instructor".to_string(), random_token()?, Grant { seat: Seat::Instructor, session: None }),
            ("observer".to_string(), random_token()?, Grant { seat: Seat::Observer, session: None }),
        ];
        for (i, t) in trainees.iter().enumerate() {
            entries.push((format!("trainee {t}"), random_token()?, Grant { seat: Seat::Trainee, session: Some(i) }));
        }
        Ok(Self { entries })
    }

    /// Tokens from a TOML file (`instructor = "…"`, `observer = "…"`, `[trainees] name = "…"`),
    /// with one for every trainee served.
    ///
    /// # Errors
    /// The file cannot be read or parsed, a token is short or repeated, or a trainee served
    /// has none; the message names the file and the field.
    pub fn from_file(path: &Path, trainees: &[String]) -> Result<Self, String> {
        let at = path.display();
        let text = std::fs::read_to_string(path).map_err(|e| format!("{at}: {e}"))?;
        let file: TokenFile = toml::from_str(&text).map_err(|e| format!("{at}: {e}"))?;
        let mut entries =
            vec![("instructor".to_string(), file.instructor, Grant { seat: Seat::Instructor, session: None })];
        if let Some(o) = file.observer {
            entries.push(("observer".into(), o, Grant { seat: Seat::Observer, session: None }));
        }
        for name in file.trainees.keys() {
            if !trainees.contains(name) {
                return Err(format!(
                    "{at}: trainees.{name}: no such trainee is served (served: {})",
                    trainees.join(", ")
                ));
            }
        }
        for (i, t) in trainees.iter().enumerate() {
            let Some(tok) = file.trainees.get(t) else {
                return Err(format!("{at}: trainees.{t}: missing (every trainee served needs a token)"));
            };
            entries.push((format!("trainee {t}"), tok.clone(), Grant { seat: Seat::Trainee, session: Some(i) }));
        }
        for (i, (label, tok, _)) in entries.iter().enumerate() {
            let field = label.replace("trainee ", "trainees.");
            if tok.chars().count() < MIN_TOKEN || tok.len() > crate::protocol::MAX_TOKEN {
                return Err(format!(
                    "{at}: {field}: a token is {MIN_TOKEN} to {} characters",
                    crate::protocol::MAX_TOKEN
                ));
            }
            if entries[..i].iter().any(|(_, other, _)| other == tok) {
                return Err(format!("{at}: {field}: the same token as another seat"));
            }
        }
        Ok(Self { entries })
    }

    /// The seat a token opens. Every token is compared, each in constant time, so the time
    /// taken tells nothing of which one came close.
    #[must_use]
    pub fn check(&self, token: &str) -> Option<Grant> {
        let mut found = None;
        for (_, t, g) in &self.entries {
            if bool::from(t.as_bytes().ct_eq(token.as_bytes())) {
                found = Some(*g);
            }
        }
        found
    }

    /// Each seat with its token, to print once at start.
    #[must_use]
    pub fn listing(&self) -> Vec<(String, String)> {
        self.entries.iter().map(|(l, t, _)| (l.clone(), t.clone())).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_token_opens_its_seat_and_nothing_else_does() {
        let t = Tokens::generate(&["ada".into(), "bo".into()]).expect("random");
        let list = t.listing();
        assert_eq!(list.len(), 4);
        assert_eq!(t.check(&list[0].1), Some(Grant { seat: Seat::Instructor, session: None }));
        assert_eq!(t.check(&list[3].1), Some(Grant { seat: Seat::Trainee, session: Some(1) }));
        assert_eq!(t.check(""), None);
        assert_eq!(t.check(&list[0].1[..10]), None);
        assert!(list.iter().all(|(_, tok)| tok.len() == 48));
    }

    #[test]
    fn a_token_file_names_its_faults() {
        let dir = std::env::temp_dir().join(format!("tvc-tokens-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp");
        let f = dir.join("t.toml");
        std::fs::write(&f, "instructor = \"0123456789abcdef\"\n[trainees]\nada = \"short\"\n").expect("write");
        let e = Tokens::from_file(&f, &["ada".into()]).expect_err("short");
        assert!(e.contains("t.toml: trainees.ada: a token is 16"), "{e}");
        std::fs::write(&f, "instructor = \"0123456789abcdef\"\n").expect("write");
        let e = Tokens::from_file(&f, &["ada".into()]).expect_err("missing");
        assert!(e.contains("trainees.ada: missing"), "{e}");
        std::fs::write(&f, "instructor = \"0123456789abcdef\"\nrole = \"x\"\n").expect("write");
        assert!(Tokens::from_file(&f, &[]).expect_err("unknown").contains("role"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
