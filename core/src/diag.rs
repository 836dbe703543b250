//! Diagnostics for input files: every error names the file, the line and the field.
//!
//! Parse and type errors come from `toml` (which knows the byte span) and
//! `serde_path_to_error` (which knows the field path). Range errors found after
//! deserialization know only the field path, so [`locate`] finds its line in the text.

pub mod overrides;

use std::fmt;
use std::path::{Path, PathBuf};

/// An error in a parameter or scenario file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct FileError {
    /// The file, as the user named it (or `<embedded NAME>`).
    pub file: PathBuf,
    /// 1-based line of the offending field, when it could be found.
    pub line: Option<usize>,
    /// Dotted field path, e.g. `servovalve.time_constant` or `events[2].amplitude`.
    pub field: String,
    /// What is wrong, in words.
    pub message: String,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if self.field.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": field `{}`: {}", self.field, self.message)
        }
    }
}

/// A field path plus a message, before the file and line are known.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError {
    /// Dotted path of the field.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl FieldError {
    /// A new field error.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self { field: field.into(), message: message.into() }
    }

    /// Attach file and line (found in `text`) to make a [`FileError`].
    #[must_use]
    pub fn in_file(self, file: &Path, text: &str) -> FileError {
        FileError {
            file: file.to_path_buf(),
            line: locate(text, &self.field),
            message: self.message,
            field: self.field,
        }
    }
}

/// Read an input file, with a [`FileError`] naming it when that fails.
///
/// # Errors
/// The file cannot be read.
pub fn read_file(path: &Path) -> Result<String, FileError> {
    use std::io::Read as _;
    let error = |message: String| FileError { file: path.to_path_buf(), line: None, field: String::new(), message };
    // Only regular files, and only so much: `/dev/zero` would grow memory without bound and a
    // FIFO would block the console forever.
    let meta = std::fs::metadata(path).map_err(|e| error(format!("cannot read: {e}")))?;
    if !meta.is_file() {
        return Err(error("not a regular file (a device, a pipe or a folder): input files are TOML files".into()));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(error(format!("{} bytes: input files are at most {MAX_INPUT_BYTES} bytes", meta.len())));
    }
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_INPUT_BYTES + 1).read_to_string(&mut text))
        .map_err(|e| error(format!("cannot read: {e}")))?;
    if text.len() as u64 > MAX_INPUT_BYTES {
        return Err(error(format!("grew past {MAX_INPUT_BYTES} bytes while being read")));
    }
    Ok(text)
}

/// A number in a message, short: `0.25`, `3800`, `1e-300`, `1.5e12` (a huge number is not
/// printed in full).
#[must_use]
pub fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-3..1e7).contains(&x.abs()) {
        let s = format!("{x:.6}");
        let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
        if s == "-0" { "0".into() } else { s }
    } else {
        format!("{x:e}")
    }
}

/// A number as the command language and the trigger lines write it: the shortest digits
/// that read back to the same value, with an exponent when plain digits would be long
/// (1e308, not 309 digits).
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x != 0.0 && !(1e-4..1e9).contains(&x.abs()) { write!(f, "{x:e}") } else { write!(f, "{x}") }
    }
}

/// A change, signed, to `digits` decimals: `+0.0132`, `-0.0132`, and `0.0000` for one that
/// rounds to nothing (never `-0.0000`, which reads as a loss where there is none).
pub struct Delta(pub f64, pub usize);

impl fmt::Display for Delta {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Delta(x, digits) = *self;
        let text = format!("{x:+.digits$}");
        if text[1..].bytes().all(|b| b == b'0' || b == b'.') { f.write_str(&text[1..]) } else { f.write_str(&text) }
    }
}

/// `x` if it is finite and within `[lo, hi]`, else an error on `field` saying so, with
/// short numbers: the one range rule of scenario fields, commands and lesson criteria.
///
/// # Errors
/// `x` is not finite or outside the range.
pub fn in_range(field: impl Into<String>, x: f64, lo: f64, hi: f64) -> Result<f64, FieldError> {
    if x.is_finite() && (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(FieldError::new(field, format!("{} is outside [{}, {}]", short(x), short(lo), short(hi))))
    }
}

/// Largest input file read, bytes: far above any real scenario (a day of events) or
/// parameter file.
pub const MAX_INPUT_BYTES: u64 = 16 * 1024 * 1024;

/// Deserialize `text` as TOML into `T`, turning any failure into a [`FileError`].
///
/// # Errors
/// A syntax error, a wrong type, a missing or an unknown field.
pub fn from_toml<T: serde::de::DeserializeOwned>(file: &Path, text: &str) -> Result<T, FileError> {
    let de = toml::Deserializer::parse(text).map_err(|e| toml_error(file, text, &e, String::new()))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { String::new() } else { path };
        toml_error(file, text, e.inner(), field)
    })
}

fn toml_error(file: &Path, text: &str, e: &toml::de::Error, field: String) -> FileError {
    let line = e.span().map(|s| line_of_offset(text, s.start)).or_else(|| locate(text, &field));
    FileError { file: file.to_path_buf(), line, field, message: e.message().trim().to_string() }
}

/// 1-based line number of a byte offset.
#[must_use]
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1
}

/// Find the line that defines a dotted field path such as `supply.hpu.flow` or
/// `events[3].t`, in the plain TOML our files use (tables, arrays of tables, inline
/// tables). Returns the line of the key, else of its table, else `None`.
#[must_use]
pub fn locate(text: &str, field: &str) -> Option<usize> {
    let parts: Vec<(String, Option<usize>)> = field
        .split('.')
        .filter(|p| !p.is_empty())
        .map(|p| match p.split_once('[') {
            Some((name, rest)) => (name.to_string(), rest.trim_end_matches(']').parse().ok()),
            None => (p.to_string(), None),
        })
        .collect();
    if parts.is_empty() {
        return None;
    }
    // Walk the lines keeping the current table header and array-of-table counters.
    let mut header: Vec<String> = Vec::new();
    let mut array_index: std::collections::BTreeMap<String, usize> = std::collections::BTreeMap::new();
    let mut current_index: Option<usize> = None;
    let mut table_line = None;
    // A field that is missing has no line: its table's header stands for it (the deepest one
    // on its path), or the file's first line for a top-level field.
    let mut header_line: (usize, Option<usize>) = (0, (parts.len() == 1).then_some(1));
    let on_path = |header: &[String], index: Option<usize>| {
        let hl = header.len();
        parts.len() > hl
            && parts
                .iter()
                .zip(header)
                .enumerate()
                .all(|(i, ((name, idx), h))| name == h && (i + 1 != hl || idx.is_none() || *idx == index))
    };
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if let Some(h) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
            let h = h.trim().to_string();
            let i = array_index.entry(h.clone()).and_modify(|i| *i += 1).or_insert(0);
            current_index = Some(*i);
            header = h.split('.').map(|s| s.trim().to_string()).collect();
            if on_path(&header, current_index) && header.len() > header_line.0 {
                header_line = (header.len(), Some(n + 1));
            }
        } else if let Some(h) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            current_index = None;
            header = h.split('.').map(|s| s.trim().to_string()).collect();
            if on_path(&header, None) && header.len() > header_line.0 {
                header_line = (header.len(), Some(n + 1));
            }
        } else if let Some((key, _)) = line.split_once('=') {
            let key = key.trim();
            // Does header + key (or header + key + inline-table key) match the path?
            let hl = header.len();
            if parts.len() < hl {
                continue;
            }
            let header_matches = parts
                .iter()
                .zip(&header)
                .enumerate()
                .all(|(i, ((name, idx), h))| name == h && (i + 1 != hl || idx.is_none() || *idx == current_index));
            if !header_matches {
                continue;
            }
            if parts.len() == hl {
                table_line.get_or_insert(n + 1);
                continue;
            }
            if parts[hl].0 == key {
                if parts.len() == hl + 1 {
                    return Some(n + 1);
                }
                // Inline table: key = { sub = 1 } -- the line holds the sub-field.
                if raw.contains(&format!("{} ", parts[hl + 1].0)) || raw.contains(&format!("{}=", parts[hl + 1].0)) {
                    return Some(n + 1);
                }
                table_line.get_or_insert(n + 1);
            }
        }
    }
    table_line.or(header_line.1)
}

/// The first of the optional fields given that a kind does not allow: a criterion or an
/// event names its kind, and every other field it sets must be one that kind reads.
/// `given!(raw; a, b, c)` lists which of the fields `raw.a`, `raw.b`, `raw.c` are set.
#[must_use]
pub fn first_not_allowed(given: &[(&'static str, bool)], allowed: &[&str]) -> Option<&'static str> {
    given.iter().find(|(field, set)| *set && !allowed.contains(field)).map(|(field, _)| *field)
}

/// Which optional fields of a raw input are set, by name, for [`first_not_allowed`].
macro_rules! given {
    ($raw:expr; $($field:ident),* $(,)?) => {
        [$((stringify!($field), $raw.$field.is_some())),*]
    };
}
pub(crate) use given;

#[cfg(test)]
mod tests {

    #[test]
    fn a_delta_that_rounds_to_nothing_has_no_sign() {
        assert_eq!(Delta(-0.000_01, 4).to_string(), "0.0000");
        assert_eq!(Delta(0.000_01, 4).to_string(), "0.0000");
        assert_eq!(Delta(-0.013_24, 4).to_string(), "-0.0132");
        assert_eq!(Delta(0.5, 1).to_string(), "+0.5");
        assert_eq!(Delta(-0.0, 0).to_string(), "0");
        assert_eq!(Delta(f64::NAN, 2).to_string(), "NaN");
    }

    use super::*;

    const DOC: &str = "name = \"x\"\n[a]\nb = 1\n[a.c]\nd = { e = 2, f = 3 }\n[[ev]]\nt = 1\n[[ev]]\nt = 2\n";

    #[test]
    fn locates_plain_nested_inline_and_array_fields() {
        assert_eq!(locate(DOC, "name"), Some(1));
        assert_eq!(locate(DOC, "a.b"), Some(3));
        assert_eq!(locate(DOC, "a.c.d.f"), Some(5));
        assert_eq!(locate(DOC, "ev[0].t"), Some(7));
        assert_eq!(locate(DOC, "ev[1].t"), Some(9));
        // Missing fields: the header of their table, or the first line for a top-level one.
        assert_eq!(locate(DOC, "ev[1].amplitude"), Some(8));
        assert_eq!(locate(DOC, "a.c.z"), Some(4));
        assert_eq!(locate(DOC, "missing"), Some(1));
    }

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(super::short(0.25), "0.25");
        assert_eq!(super::short(3800.0), "3800");
        assert_eq!(super::short(1e-300), "1e-300");
        assert_eq!(super::short(1.5e12), "1.5e12");
        assert_eq!(super::short(-2e-3), "-0.002");
        assert_eq!(super::short(f64::NAN), "NaN");
    }
}
