//! What both faces' headless renders share: the session as a scenario leaves it at a
//! simulated time, run on the engine alone (no wall clock, no pacing, no debrief), so the
//! same inputs draw the same screen on any run.

use std::path::Path;

use tvc_core::{Command, Opening, RunState, Session};

/// The scenario's session at simulated time `at`, s: a lesson started from its briefing,
/// with its model answer when `answer`, randomised failure times drawn from `seed`.
///
/// # Errors
/// The scenario does not load, `at` is outside it (the message names its end), or the run
/// halts before `at`.
pub fn session_at(
    scenario: &Path,
    at: f64,
    answer: bool,
    seed: u64,
    set: &[tvc_core::Override],
) -> Result<Session, String> {
    let mut opening = Opening::resolve_with(None, Some(scenario), "flight", set).map_err(|e| e.to_string())?;
    if opening.is_randomised() {
        opening = opening.with_seed(seed);
    }
    let Opening::Scenario(s) = &opening else { return Err(format!("{}: not a scenario", scenario.display())) };
    let end = s.duration;
    if !(at.is_finite() && (0.0..=end).contains(&at)) {
        return Err(format!(
            "--at {}: outside the scenario, which runs from 0 to {} s",
            tvc_core::diag::Num(at),
            tvc_core::diag::Num(end)
        ));
    }
    let mut session = opening.session(answer);
    // No debrief: nothing of the machine or the moment is in the picture.
    session.set_auto_debrief(false);
    if session.run_state() == RunState::Briefing {
        session.execute(Command::Start).map_err(|e| format!("starting the lesson: {e}"))?;
    }
    session
        .run_headless(at)
        .map_err(|h| format!("{}: the run halted before {} s: {h}", scenario.display(), tvc_core::diag::Num(at)))?;
    // The picture says "t 8.000 s": its charts end on the row of that time.
    session.log_present_state();
    Ok(session)
}

/// A snapshot's file name: `STEM@Ts.VIEW.SIZE.EXT`
/// (`lesson-both-pumps-fail@5.1s.charts.120x40.txt`, `…@5.1s.circuit.1600x1000.png`).
#[must_use]
pub fn snapshot_name(scenario: &Path, at: f64, view: &str, size: &str, extension: &str) -> String {
    let stem = scenario.file_stem().map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned());
    format!("{stem}@{}s.{view}.{size}.{extension}", tvc_core::diag::Num(at))
}

/// What a snapshot's name says: its scenario's stem, the time, the view, the size and the
/// extension, as written by [`snapshot_name`].
#[must_use]
pub fn parse_snapshot_name(name: &str) -> Option<(&str, f64, &str, &str, &str)> {
    let (stem, rest) = name.rsplit_once('@')?;
    let (at, rest) = rest.split_once("s.")?;
    let mut parts = rest.split('.');
    let (view, size, extension) = (parts.next()?, parts.next()?, parts.next()?);
    if parts.next().is_some() || stem.is_empty() {
        return None;
    }
    Some((stem, at.parse().ok()?, view, size, extension))
}

/// How a picture's size is written: a terminal's `COLSxROWS` or a window's `WIDTHxHEIGHT`.
#[derive(Debug, Clone)]
pub struct SizeForm<T> {
    /// The form, `"COLSxROWS"`.
    pub shape: &'static str,
    /// A good size, `"120x40"`.
    pub example: &'static str,
    /// The two numbers' names, `"columns and rows"`.
    pub names: &'static str,
    /// The bounds of each.
    pub range: std::ops::RangeInclusive<T>,
}

/// A picture's size in `form`: two numbers, an `x` between, each within the form's range;
/// an error says what a size is, or the bounds.
///
/// # Errors
/// No `x`, or either number is not one or outside the range.
pub fn parse_size<T>(s: &str, form: &SizeForm<T>) -> Result<(T, T), String>
where
    T: std::str::FromStr + PartialOrd + std::fmt::Display,
{
    let SizeForm { shape, example, names, range } = form;
    let (a, b) = s.split_once('x').ok_or_else(|| format!("{s}: a size is {shape}, as {example}"))?;
    let n = |v: &str| v.parse::<T>().ok().filter(|n| range.contains(n));
    match (n(a), n(b)) {
        (Some(a), Some(b)) => Ok((a, b)),
        _ => Err(format!("{s}: {names} from {} to {}", range.start(), range.end())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_size_is_two_numbers_within_their_bounds() {
        let form = SizeForm { shape: "COLSxROWS", example: "120x40", names: "columns and rows", range: 10u16..=1000 };
        assert_eq!(parse_size("120x40", &form), Ok((120, 40)));
        assert_eq!(parse_size("120", &form), Err("120: a size is COLSxROWS, as 120x40".into()));
        assert_eq!(parse_size("9x40", &form), Err("9x40: columns and rows from 10 to 1000".into()));
        assert_eq!(parse_size("10x1001", &form), Err("10x1001: columns and rows from 10 to 1000".into()));
        assert!(parse_size("ax40", &form).is_err());
    }

    #[test]
    fn a_snapshot_name_reads_back() {
        let name = snapshot_name(Path::new("a/lesson-x.toml"), 5.1, "circuit", "1600x1000", "png");
        assert_eq!(name, "lesson-x@5.1s.circuit.1600x1000.png");
        assert_eq!(parse_snapshot_name(&name), Some(("lesson-x", 5.1, "circuit", "1600x1000", "png")));
        assert_eq!(parse_snapshot_name("lesson-x@5.1s.circuit.1600x1000.diff.png"), None);
        assert_eq!(parse_snapshot_name("notes.txt"), None);
    }

    #[test]
    fn a_time_past_the_end_is_refused_with_the_end() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
        let Err(e) = session_at(&path, 99.0, false, 1, &[]) else { panic!("a time past the end ran") };
        assert!(e.contains("--at 99") && e.contains("0 to 21 s"), "{e}");
    }
}
