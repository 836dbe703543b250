//! `--set PATH=VALUE`: a field of a scenario (`duration=12`, `events[1].amplitude=0.5`) or of
//! its configuration (`params.supply.hpu.max_flow=300`) given on the command line. The file
//! is checked as it is first, then with the overrides written into its TOML, through the same
//! validation: an override breaks exactly the rules the file would, and its error names the
//! file, the field and the limit.

use std::fmt;
use std::str::FromStr;

/// One step of a path: a table's key or an array's index.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// One override: where, and the value (a TOML value: `5`, `0.5`, `true`, `"text"`, or a
/// bare word taken as text: `controller=ilcu`).
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    path: String,
    steps: Vec<Step>,
    value: toml::Value,
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.path, self.value)
    }
}

impl FromStr for Override {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (path, value) = s.split_once('=').ok_or_else(|| format!("`{s}`: PATH=VALUE, as duration=12"))?;
        let path = path.trim();
        let mut steps = Vec::new();
        for part in path.split('.') {
            let (key, mut rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
            if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(format!("`{path}`: a field is letters, digits and `_` (as events[2].t)"));
            }
            steps.push(Step::Key(key.to_string()));
            while !rest.is_empty() {
                let (index, after) =
                    rest.split_once(']').ok_or_else(|| format!("`{path}`: an index is closed by `]`"))?;
                let i = index.parse().map_err(|_| format!("`{path}`: `{index}` is not an index (0, 1, …)"))?;
                steps.push(Step::Index(i));
                rest = after.strip_prefix('[').unwrap_or(after);
                if !after.is_empty() && !after.starts_with('[') {
                    return Err(format!("`{path}`: `{after}` after an index"));
                }
            }
        }
        let value = value.trim();
        let value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
            Ok(mut t) => t.remove("v").unwrap_or_else(|| unreachable!("parsed as `v`")),
            Err(_) => toml::Value::String(value.to_string()),
        };
        Ok(Self { path: path.to_string(), steps, value })
    }
}

impl Override {
    /// The field it sets, as errors name it (`events[1].amplitude`).
    #[must_use]
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The same override one table down: `params.supply.qg` as `supply.qg` (for the
    /// configuration's own file), if it lies under `key`.
    #[must_use]
    pub fn under(&self, key: &str) -> Option<Override> {
        match self.steps.split_first() {
            Some((Step::Key(k), rest)) if k == key && !rest.is_empty() => Some(Override {
                path: self.path[key.len() + 1..].to_string(),
                steps: rest.to_vec(),
                value: self.value.clone(),
            }),
            _ => None,
        }
    }

    /// Write it into a TOML document: a field that is there is replaced (an integer given
    /// for a number becomes one), an index must be one the array has, a missing table on
    /// the way is made.
    ///
    /// # Errors
    /// The path runs through something that is not a table or an array, or past an array's end.
    pub fn apply(&self, doc: &mut toml::Table) -> Result<(), String> {
        let mut root = toml::Value::Table(std::mem::take(doc));
        let result = set(&mut root, &self.steps, &self.value);
        if let toml::Value::Table(t) = root {
            *doc = t;
        }
        result
    }
}

/// The value given, as the field there takes it: an integer for a number is a number.
fn coerced(old: Option<&toml::Value>, new: &toml::Value) -> toml::Value {
    match (old, new) {
        (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(*i as f64),
        (_, v) => v.clone(),
    }
}

fn set(here: &mut toml::Value, steps: &[Step], value: &toml::Value) -> Result<(), String> {
    let Some((step, rest)) = steps.split_first() else { return Ok(()) };
    match (step, here) {
        (Step::Key(key), toml::Value::Table(t)) => {
            if rest.is_empty() {
                let v = coerced(t.get(key), value);
                t.insert(key.clone(), v);
                return Ok(());
            }
            let next = t.entry(key.clone()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            set(next, rest, value)
        }
        (Step::Index(i), toml::Value::Array(a)) => {
            let n = a.len();
            let item =
                a.get_mut(*i).ok_or_else(|| format!("has {n} entries (0 to {}), no [{i}]", n.saturating_sub(1)))?;
            if rest.is_empty() {
                *item = coerced(Some(item), value);
                return Ok(());
            }
            set(item, rest, value)
        }
        (Step::Key(key), _) => Err(format!("`{key}`: what holds it is not a table")),
        (Step::Index(i), _) => Err(format!("[{i}]: what holds it is not a list")),
    }
}

/// Apply `overrides` to a TOML text, giving the text to validate.
///
/// # Errors
/// An override that does not fit the document, named.
pub fn apply_all(text: &str, overrides: &[Override]) -> Result<String, (String, String)> {
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| (String::new(), e.message().to_string()))?;
    for o in overrides {
        o.apply(&mut doc).map_err(|m| (o.path.clone(), format!("--set {o}: {m}")))?;
    }
    toml::to_string(&doc).map_err(|e| (String::new(), e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(text: &str) -> toml::Table {
        toml::from_str(text).expect("toml")
    }

    #[test]
    fn paths_and_values_parse() {
        let o: Override = "events[2].amplitude=0.5".parse().expect("parses");
        assert_eq!(o.steps, vec![Step::Key("events".into()), Step::Index(2), Step::Key("amplitude".into())]);
        assert_eq!(o.value, toml::Value::Float(0.5));
        let o: Override = "controller=ilcu".parse().expect("a bare word");
        assert_eq!(o.value, toml::Value::String("ilcu".into()));
        let o: Override = "params.supply.hpu.max_flow=300".parse().expect("parses");
        assert_eq!(o.under("params").expect("under").path(), "supply.hpu.max_flow");
        for bad in ["duration", "=5", "events[x].t=1", "events[1.t=1", "a-b=1"] {
            assert!(bad.parse::<Override>().is_err(), "{bad}");
        }
    }

    #[test]
    fn an_override_replaces_in_place_and_refuses_what_is_not_there() {
        let mut d = doc("duration = 2.0\n[[events]]\nt = 0.1\n[[events]]\nt = 1.0\n");
        "duration=12".parse::<Override>().expect("o").apply(&mut d).expect("applies");
        assert_eq!(d["duration"], toml::Value::Float(12.0), "an integer for a number is a number");
        "events[1].t=5".parse::<Override>().expect("o").apply(&mut d).expect("applies");
        assert_eq!(d["events"][1]["t"], toml::Value::Float(5.0));
        let e = "events[2].t=5".parse::<Override>().expect("o").apply(&mut d).expect_err("no third");
        assert!(e.contains("has 2 entries (0 to 1), no [2]"), "{e}");
        let e = "duration.x=1".parse::<Override>().expect("o").apply(&mut d).expect_err("not a table");
        assert!(e.contains("not a table"), "{e}");
        "initial.tilt=1.5".parse::<Override>().expect("o").apply(&mut d).expect("a table made on the way");
        assert_eq!(d["initial"]["tilt"], toml::Value::Float(1.5));
    }
}
