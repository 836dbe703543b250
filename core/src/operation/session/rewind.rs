//! Snapshots and rewind points: the whole simulation state kept under a name or at every
//! [`REWIND_INTERVAL`], with the lesson's grading at the same instant, and restored exactly.

use crate::operation::grading::Grader;
use crate::operation::session::Session;
use crate::sim::engine::Snapshot;

/// Simulated time between automatic rewind points, s.
pub const REWIND_INTERVAL: f64 = 5.0;

/// Automatic rewind points kept (ten minutes of simulated time at the interval).
pub const REWIND_POINTS: usize = 120;

/// A snapshot the session keeps: the engine's, with the lesson's grading at the same instant.
#[derive(Debug)]
pub struct Kept {
    snapshot: Snapshot,
    grader: Option<Grader>,
}

impl Kept {
    /// Simulated time, s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.snapshot.time()
    }
}

impl Session {
    /// The time of the next automatic rewind point after now: the next whole multiple of
    /// [`REWIND_INTERVAL`].
    pub(super) fn next_rewind_time(&self) -> f64 {
        let t = self.engine.time();
        ((t + 0.5 * self.engine.dt()) / REWIND_INTERVAL).floor().mul_add(REWIND_INTERVAL, REWIND_INTERVAL)
    }

    /// Take an automatic rewind point when the engine sits on a whole multiple of
    /// [`REWIND_INTERVAL`] (the session's stepping stops there) and none is kept for it.
    pub(super) fn keep_rewind_point(&mut self) {
        let (t, half) = (self.engine.time(), 0.5 * self.engine.dt());
        let on_point = (t - (t / REWIND_INTERVAL).round() * REWIND_INTERVAL).abs() < half;
        let due = on_point && self.rewind.back().is_none_or(|s| s.time() < t - half);
        if due && self.engine.halt().is_none() {
            if self.rewind.len() == REWIND_POINTS {
                self.rewind.pop_front();
            }
            self.rewind.push_back(self.keep());
        }
    }

    pub(super) fn keep(&self) -> Kept {
        Kept { snapshot: self.engine.snapshot(), grader: self.grader.clone() }
    }

    pub(super) fn restore_snapshot(&mut self, k: &Kept) {
        let from = self.engine.time();
        self.engine.restore(&k.snapshot);
        if self.engine.recording().is_some() {
            // The recording goes on from the earlier time: its rows' time goes back here,
            // and its event log says where and why (a replay compares one run).
            let to = self.engine.time();
            self.engine.note(&format!(
                "recording: time goes back from {from:.3} s to {to:.3} s (rewind or restore); its rows continue from {to:.3} s"
            ));
        }
        self.grader.clone_from(&k.grader);
        if let Some(info) = &mut self.scenario {
            info.ended = false;
        }
        let t = self.engine.time();
        self.history.truncate_after(self.engine.telemetry().latest().map_or(f64::NEG_INFINITY, |r| r.t_s));
        self.history_seen = self.engine.telemetry().total();
        while self.rewind.back().is_some_and(|r| r.time() > t + 1e-9) {
            self.rewind.pop_back();
        }
        self.pacer.reanchor();
    }

    /// The whole state now, with the lesson's grading: what a script keeps to come back to
    /// ([`Session::restore_kept`]); the console's named snapshots are the `snapshot` command's.
    #[must_use]
    pub fn kept(&self) -> Kept {
        self.keep()
    }

    /// Return exactly to a state [`Session::kept`] took (of this session or another of the
    /// same configuration, step and scheme): the chart history and the rewind points after
    /// it are let go, as a restore does.
    ///
    /// # Errors
    /// The state is of another configuration, step or scheme: restored, the session would be
    /// that other one under this one's name, its telemetry mixing both.
    pub fn restore_kept(&mut self, k: &Kept) -> Result<(), String> {
        let (theirs, ours) = (k.snapshot.engine(), &self.engine);
        if theirs.params() != ours.params() {
            return Err(format!(
                "the snapshot is of {}, this session of {}: a snapshot restores only into a session of its own configuration",
                theirs.params().name,
                ours.params().name
            ));
        }
        if theirs.dt().to_bits() != ours.dt().to_bits() || theirs.scheme() != ours.scheme() {
            return Err(format!(
                "the snapshot steps {} s by {}, this session {} s by {}: a snapshot restores only into a session of its own step and scheme",
                theirs.dt(),
                theirs.scheme(),
                ours.dt(),
                ours.scheme()
            ));
        }
        self.restore_snapshot(k);
        Ok(())
    }

    /// Named snapshots, in the order taken.
    #[must_use]
    pub fn snapshots(&self) -> &[(String, Kept)] {
        &self.snapshots
    }

    /// Times of the automatic rewind points held, s.
    pub fn rewind_points(&self) -> impl Iterator<Item = f64> + '_ {
        self.rewind.iter().map(Kept::time)
    }
}
