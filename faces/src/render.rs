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

#[cfg(test)]
mod tests {
    use super::*;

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
