//! The event log as an operator reads it: repeated conditions collapsed into one line with a
//! count and the time span (a square wave raises "spool at stop" on every edge, a piston held
//! at its stop every few tens of milliseconds), and filtered to what is being looked for.
//! Both consoles draw it; the full log stays in the engine and goes to the recording folder.

use std::path::{Path, PathBuf};

use crate::sim::chunked::Chunked;

/// Lines looked back over for a repeat to merge into (alternating repeats, such as tilt's and
/// rock's alarms on each edge, collapse too).
pub const MERGE_WINDOW: usize = 6;

/// What the log shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogFilter {
    /// Everything.
    #[default]
    All,
    /// What the operator did.
    Operator,
    /// Faults injected and their alarms.
    Faults,
    /// Alarms and halts.
    Alarms,
}

impl LogFilter {
    /// Every filter, in the order a console cycles them.
    pub const ALL: [LogFilter; 4] = [LogFilter::All, LogFilter::Operator, LogFilter::Faults, LogFilter::Alarms];

    /// Name for a console.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            LogFilter::All => "all",
            LogFilter::Operator => "operator actions",
            LogFilter::Faults => "faults",
            LogFilter::Alarms => "alarms",
        }
    }

    /// The next filter.
    #[must_use]
    pub fn next(self) -> Self {
        let i = Self::ALL.iter().position(|f| *f == self).unwrap_or(0);
        Self::ALL[(i + 1) % Self::ALL.len()]
    }

    /// Whether a log line passes.
    #[must_use]
    pub fn matches(self, text: &str) -> bool {
        let fault = |t: &str| {
            t.starts_with("pump ")
                || t.contains(" servovalve: ")
                || t.contains(" transducer ")
                || t.contains("failed")
                || t.contains("torque motors")
        };
        match self {
            LogFilter::All => true,
            LogFilter::Operator => text.starts_with("operator:"),
            LogFilter::Faults => fault(text) && !text.starts_with("operator:"),
            LogFilter::Alarms => text.starts_with("ALARM"),
        }
    }
}

/// One line as shown: a message, how often it came and from when to when.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLine {
    /// First time, s.
    pub first: f64,
    /// Last time, s.
    pub last: f64,
    /// Times it came.
    pub count: u32,
    /// The message.
    pub text: String,
}

impl std::fmt::Display for LogLine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.count > 1 {
            write!(f, "{:9.3}–{:.3}  {} (×{})", self.first, self.last, self.text, self.count)
        } else {
            write!(f, "{:9.3}  {}", self.first, self.text)
        }
    }
}

/// Whether a log line tells the lesson's schedule (what is armed, what a trigger will do):
/// the instructor's to read, never the trainee's.
#[must_use]
pub fn tells_the_schedule(text: &str) -> bool {
    text.starts_with("armed #") || text.starts_with("disarmed #") || text.starts_with("trigger fired")
}

/// The last `newest` entries of `log` that pass `filter`, with repeats merged into the line
/// they repeat (within the last [`MERGE_WINDOW`] lines); the lines that tell the schedule
/// only when `schedule` (the console may see it: `Session::sees_schedule`).
#[must_use]
pub fn collapsed(log: &Chunked<(f64, String)>, filter: LogFilter, newest: usize, schedule: bool) -> Vec<LogLine> {
    let mut out: Vec<LogLine> = Vec::new();
    let shown = |m: &str| filter.matches(m) && (schedule || !tells_the_schedule(m));
    for (t, text) in log.iter_from(log.len().saturating_sub(newest)).filter(|(_, m)| shown(m)) {
        let from = out.len().saturating_sub(MERGE_WINDOW);
        if let Some(line) = out[from..].iter_mut().find(|l| l.text == *text) {
            line.count += 1;
            line.last = *t;
        } else {
            out.push(LogLine { first: *t, last: *t, count: 1, text: text.clone() });
        }
    }
    out
}

/// The last line of a recording's events log when the recording was closed whole (a
/// recording stopped by a failure, or by the program's death, has none).
pub const COMPLETE: &str = "recording complete";

/// Whether the recording at `csv` was closed whole, as its events log says: `None` when it
/// has none (a `tvc run --csv` file, say), else whether its last line is the mark.
#[must_use]
pub fn recording_complete(csv: &Path) -> Option<bool> {
    let text = std::fs::read_to_string(events_path(csv)).ok()?;
    let last = text.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("");
    Some(last.trim_start().split_once("  ").is_some_and(|(_, m)| m.starts_with(COMPLETE)))
}

/// Where a recording's event log goes: `STEM-events.log` next to `STEM.csv`.
#[must_use]
pub fn events_path(recording: &Path) -> PathBuf {
    let stem = recording.file_stem().map_or_else(|| "recording".into(), |s| s.to_string_lossy().into_owned());
    recording.with_file_name(format!("{stem}-events.log"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeats_collapse_with_their_count_and_span() {
        let mut log = Chunked::default();
        log.push((0.5, "operator: controller: ilcu".to_string()));
        for k in 0..10 {
            let t = 1.0 + f64::from(k);
            log.push((t, "ALARM tilt spool at stop".to_string()));
            log.push((t + 0.01, "ALARM rock spool at stop".to_string()));
        }
        let lines = collapsed(&log, LogFilter::All, 1000, true);
        assert_eq!(lines.len(), 3, "{lines:?}");
        assert_eq!(lines[1].to_string(), "    1.000–10.000  ALARM tilt spool at stop (×10)");
        assert_eq!(lines[0].text, "operator: controller: ilcu", "the switch stays in view");
        assert_eq!(collapsed(&log, LogFilter::Operator, 1000, true).len(), 1);
        assert_eq!(collapsed(&log, LogFilter::Alarms, 1000, true).len(), 2);
        assert!(collapsed(&log, LogFilter::Faults, 1000, true).is_empty());
    }

    #[test]
    fn the_schedule_is_shown_only_to_who_may_see_it() {
        let mut log = Chunked::default();
        log.push((0.0, "armed #1: when t_s above 5: pump B: FAILED".to_string()));
        log.push((5.0, "trigger fired (t_s above 5): pump B: FAILED at 5.000 s".to_string()));
        log.push((5.0, "pump B: FAILED".to_string()));
        log.push((6.0, "disarmed #2: when alarm any: note".to_string()));
        assert_eq!(collapsed(&log, LogFilter::All, 100, true).len(), 4);
        let trainee = collapsed(&log, LogFilter::All, 100, false);
        assert_eq!(trainee.iter().map(|l| l.text.as_str()).collect::<Vec<_>>(), ["pump B: FAILED"]);
    }
}
