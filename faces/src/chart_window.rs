//! The charts' time window and the keys that move it, kept once for both consoles: following
//! the simulation or paused at an end time, the read-out cursor on a paused view, scrolling,
//! zooming, the session's start and live again; and the confirmation a reset key asks for.
//! Each face draws from it (the terminal's braille strips, the desktop's plots) and tells the
//! operator what it says; neither keeps a rule of its own.

use tvc_core::Effect;
use tvc_core::bindings::ViewChange;

/// The default chart window, s.
pub const DEFAULT_WINDOW: f64 = 5.0;
/// The narrowest chart window, s: a few servovalve time constants.
pub const MIN_WINDOW: f64 = 0.05;
/// The widest chart window, s (an hour).
pub const MAX_WINDOW: f64 = 3_600.0;

/// The chart window, with what is held given each time as its span: the oldest and the newest
/// chart times (the session's history is the face's, not this).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartWindow {
    window: f64,
    end: Option<f64>,
    cursor: Option<f64>,
}

impl Default for ChartWindow {
    fn default() -> Self {
        Self::new(DEFAULT_WINDOW)
    }
}

/// A window width within [`MIN_WINDOW`], [`MAX_WINDOW`]; not a number is the default.
#[must_use]
pub fn sanitized(window: f64) -> f64 {
    if window.is_nan() { DEFAULT_WINDOW } else { window.clamp(MIN_WINDOW, MAX_WINDOW) }
}

impl ChartWindow {
    /// Following the simulation, `window` seconds wide (brought within the limits).
    #[must_use]
    pub fn new(window: f64) -> Self {
        Self { window: sanitized(window), end: None, cursor: None }
    }

    /// The window's width, s.
    #[must_use]
    pub fn window(&self) -> f64 {
        self.window
    }

    /// The end time it is paused at, s; `None` while it follows the simulation.
    #[must_use]
    pub fn end(&self) -> Option<f64> {
        self.end
    }

    /// The read-out cursor on the paused charts, s.
    #[must_use]
    pub fn cursor(&self) -> Option<f64> {
        self.cursor
    }

    /// Paused (the simulation runs on).
    #[must_use]
    pub fn paused(&self) -> bool {
        self.end.is_some()
    }

    /// The time range shown, `[t0, t1]`, when the newest chart time is `latest`.
    #[must_use]
    pub fn range(&self, latest: f64) -> (f64, f64) {
        let end = self.end.map_or(latest, |e| e.min(latest));
        (end - self.window, end)
    }

    /// Follow the simulation again.
    pub fn live(&mut self) {
        (self.end, self.cursor) = (None, None);
    }

    /// Follow what a command did: a jump in simulated time (reset, restore, rewind, load, a
    /// followed trainee changed) takes paused charts back to live.
    pub fn follow(&mut self, effect: Effect) {
        if effect == Effect::Jump {
            self.live();
        }
    }

    /// Live, at the default width (a double click on the desktop's charts, its "reset zoom").
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Set the width (limited), a paused view kept where it ends.
    pub fn set_window(&mut self, window: f64) {
        self.window = sanitized(window);
    }

    /// Pause at `end`, kept within what is held (`span`: the oldest and newest chart times)
    /// and the cursor in view: not before the first full window, unless the view already
    /// sits earlier (a pause in the session's first seconds stays where it was).
    pub fn pause_at(&mut self, end: f64, (oldest, latest): (f64, f64)) {
        let lowest = (oldest + self.window).min(latest).min(self.end.unwrap_or(latest));
        let end = end.clamp(lowest, latest);
        self.end = Some(end);
        self.cursor = Some(self.cursor.unwrap_or(end).clamp(end - self.window, end));
    }

    /// Carry out a key that moves the charts, with `span` the oldest and newest chart times
    /// held: `Ok` with what to tell the operator, or the key back when it is not a chart key.
    ///
    /// # Errors
    /// The key is not one of the chart window's (the face carries it out).
    pub fn key(&mut self, v: ViewChange, span: (f64, f64)) -> Result<Option<String>, ViewChange> {
        let (oldest, latest) = span;
        let said = match v {
            ViewChange::ToggleChartPause if self.paused() => {
                self.live();
                Some("charts follow the simulation".into())
            }
            ViewChange::ToggleChartPause => {
                self.cursor = None;
                self.pause_at(latest, span);
                Some("charts paused: ← → move the cursor, Shift+← → scroll, Home start, End live".into())
            }
            ViewChange::Scroll(frac) => {
                let end = self.end.unwrap_or(latest) + frac * self.window;
                self.cursor = self.cursor.map(|c| c + frac * self.window);
                self.pause_at(end, span);
                None
            }
            ViewChange::Cursor(frac) => {
                let end = self.end.unwrap_or(latest);
                let c = (self.cursor.unwrap_or(end) + frac * self.window).clamp(oldest, latest);
                self.cursor = Some(c);
                // A cursor past an edge takes the window with it.
                let end = if c > end {
                    c
                } else if c < end - self.window {
                    c + self.window
                } else {
                    end
                };
                self.pause_at(end, span);
                None
            }
            ViewChange::ChartsToStart => {
                self.cursor = Some(oldest);
                self.pause_at(oldest + self.window, span);
                Some(format!("charts at the start of the session (t = {oldest:.3} s)"))
            }
            ViewChange::ChartsToLive => {
                self.live();
                Some("charts live".into())
            }
            ViewChange::Zoom(k) => {
                self.set_window(self.window * k);
                if let Some(end) = self.end {
                    self.pause_at(end, span);
                }
                Some(format!("chart window {} s (0: back to {DEFAULT_WINDOW} s)", self.window))
            }
            other => return Err(other),
        };
        Ok(said)
    }
}

/// A reset asks for a second press: the first arms it (the face shows the session's prompt),
/// the second resets, any other key disarms it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ResetConfirmation {
    armed: bool,
}

/// What a reset key press comes to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResetPress {
    /// The first press: show the prompt and wait for the second.
    Ask,
    /// The second: reset now.
    Reset,
}

impl ResetConfirmation {
    /// Waiting for the second press.
    #[must_use]
    pub fn armed(&self) -> bool {
        self.armed
    }

    /// The reset key was pressed.
    pub fn press(&mut self) -> ResetPress {
        self.armed = !self.armed;
        if self.armed { ResetPress::Ask } else { ResetPress::Reset }
    }

    /// A key was pressed (`is_reset`: the reset key itself): any other key disarms a pending
    /// reset, answering what to tell the operator.
    pub fn other_key(&mut self, is_reset: bool) -> Option<&'static str> {
        if self.armed && !is_reset {
            self.armed = false;
            Some("reset cancelled")
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPAN: (f64, f64) = (0.0, 30.0);

    fn press(w: &mut ChartWindow, v: ViewChange, span: (f64, f64)) -> Option<String> {
        w.key(v, span).expect("a chart key")
    }

    #[test]
    fn a_pause_stays_put_and_scrolls_within_what_is_held() {
        let mut w = ChartWindow::default();
        assert_eq!(w.range(20.0), (15.0, 20.0));
        assert!(press(&mut w, ViewChange::ToggleChartPause, (0.0, 20.0)).is_some());
        assert_eq!(w.range(30.0), (15.0, 20.0), "a paused view stays where it was");
        assert_eq!(w.cursor(), Some(20.0), "the cursor starts at the pause");
        press(&mut w, ViewChange::Scroll(-10.0), SPAN);
        assert_eq!(w.range(30.0), (0.0, 5.0), "back no further than the first full window");
        press(&mut w, ViewChange::Scroll(100.0), SPAN);
        assert_eq!(w.range(30.0), (25.0, 30.0), "forward no further than the newest");
        assert!((25.0..=30.0).contains(&w.cursor().expect("a cursor")), "the cursor kept in view");
        press(&mut w, ViewChange::ChartsToLive, SPAN);
        assert_eq!((w.end(), w.cursor()), (None, None));
    }

    #[test]
    fn a_cursor_past_an_edge_takes_the_window_with_it() {
        let mut w = ChartWindow::default();
        press(&mut w, ViewChange::ToggleChartPause, SPAN);
        for _ in 0..30 {
            press(&mut w, ViewChange::Cursor(-0.05), SPAN);
        }
        // 30 moves of 0.25 s back from 30 s: the cursor at 22.5 s, the window [22.5, 27.5].
        let c = w.cursor().expect("a cursor");
        assert!((c - 22.5).abs() < 1e-9, "{c}");
        let (t0, t1) = w.range(30.0);
        assert!((t0 - 22.5).abs() < 1e-9 && (t1 - 27.5).abs() < 1e-9, "{t0} {t1}");
    }

    #[test]
    fn the_start_zoom_and_limits() {
        let mut w = ChartWindow::default();
        let said = press(&mut w, ViewChange::ChartsToStart, (2.0, 30.0)).expect("said");
        assert!(said.contains("t = 2.000 s"), "{said}");
        assert_eq!(w.range(30.0), (2.0, 7.0));
        press(&mut w, ViewChange::Zoom(2.0), (2.0, 30.0));
        assert_eq!(w.window(), 10.0);
        for _ in 0..40 {
            press(&mut w, ViewChange::Zoom(0.5), SPAN);
        }
        assert_eq!(w.window(), MIN_WINDOW);
        w.set_window(1e308);
        assert_eq!(w.window(), MAX_WINDOW);
        assert_eq!(ChartWindow::new(f64::NAN).window(), DEFAULT_WINDOW);
        w.reset();
        assert_eq!(w, ChartWindow::default());
    }

    #[test]
    fn a_jump_takes_paused_charts_live_and_other_keys_are_given_back() {
        let mut w = ChartWindow::default();
        press(&mut w, ViewChange::ToggleChartPause, SPAN);
        w.follow(Effect::Report);
        assert!(w.paused());
        w.follow(Effect::Jump);
        assert!(!w.paused());
        assert_eq!(w.key(ViewChange::ToggleHelp, SPAN), Err(ViewChange::ToggleHelp));
    }

    #[test]
    fn a_reset_needs_a_second_press_and_another_key_cancels_it() {
        let mut r = ResetConfirmation::default();
        assert_eq!(r.press(), ResetPress::Ask);
        assert_eq!(r.other_key(true), None, "the reset key itself does not cancel");
        assert_eq!(r.press(), ResetPress::Reset);
        assert!(!r.armed());
        r.press();
        assert_eq!(r.other_key(false), Some("reset cancelled"));
        assert_eq!(r.press(), ResetPress::Ask, "cancelled: the next press asks again");
        assert_eq!(ResetConfirmation::default().other_key(false), None);
    }
}
