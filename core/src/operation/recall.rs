//! The command line's recall: the lines typed, oldest first, as both a local session and a
//! console on a server keep them (Up and Down walk them in either console).

use std::collections::VecDeque;

/// Typed command lines kept for recall.
pub const LINE_HISTORY: usize = 200;

/// The lines typed, at most [`LINE_HISTORY`]: blank lines and a repeat of the last are not
/// kept again, and the oldest falls off.
#[derive(Debug, Clone, Default)]
pub struct Recall {
    lines: VecDeque<String>,
}

impl Recall {
    /// Keep `line` (trimmed) for recall.
    pub fn keep(&mut self, line: &str) {
        let line = line.trim();
        if line.is_empty() || self.lines.back().is_some_and(|l| l == line) {
            return;
        }
        if self.lines.len() == LINE_HISTORY {
            self.lines.pop_front();
        }
        self.lines.push_back(line.to_string());
    }

    /// The lines, oldest first.
    #[must_use]
    pub fn lines(&self) -> &VecDeque<String> {
        &self.lines
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_lines_once_each_time_and_at_most_the_limit() {
        let mut r = Recall::default();
        for l in ["step pitch 1", "  step pitch 1 ", "", "   ", "pause"] {
            r.keep(l);
        }
        assert_eq!(r.lines(), &["step pitch 1", "pause"]);
        r.keep("step pitch 1");
        assert_eq!(r.lines().len(), 3, "a line again after another is kept again");
        for i in 0..LINE_HISTORY + 5 {
            r.keep(&format!("step pitch {i}"));
        }
        assert_eq!(r.lines().len(), LINE_HISTORY);
        assert_eq!(r.lines().front().map(String::as_str), Some("step pitch 5"));
    }
}
