//! Chart history: the whole session's telemetry for strip charts in bounded memory.
//!
//! The engine's telemetry ring holds the last two minutes at full resolution; an operator who
//! pauses the charts and scrolls back expects the whole session. As strip-chart recorders do,
//! the history keeps a recent window at full resolution and, for older time, min/max levels:
//! spans of fixed width holding each column's lowest and highest value. Every level fills from
//! the first sample, so the coarsest reaches back to t = 0 while the finer ones hold the
//! recent past. A chart asks for a trace with as many buckets as it has pixels and gets at
//! most two points per bucket (min and max, in time order), from the coarsest source that
//! still resolves a bucket: no spike narrower than a pixel is lost, and no chart draws more
//! points than it has pixels.

use std::collections::VecDeque;

use crate::sim::telemetry::{COLUMNS, Sample};

/// Columns of a telemetry row.
pub const WIDTH: usize = COLUMNS.len();

/// One telemetry row as its columns.
pub type Row = [f64; WIDTH];

/// A stretch of time with each column's extremes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// First sample's time, s.
    pub t0: f64,
    /// Last sample's time, s.
    pub t1: f64,
    /// Each column's minimum.
    pub lo: Row,
    /// Each column's maximum.
    pub hi: Row,
}

impl Span {
    fn new(r: &Row) -> Self {
        Self { t0: r[0], t1: r[0], lo: *r, hi: *r }
    }

    fn extend(&mut self, r: &Row) {
        self.t1 = r[0];
        for ((lo, hi), v) in self.lo.iter_mut().zip(self.hi.iter_mut()).zip(r) {
            // NaN never reaches a chart: the engine halts first, and a NaN compares false.
            if *v < *lo {
                *lo = *v;
            }
            if *v > *hi {
                *hi = *v;
            }
        }
    }
}

/// One min/max level: spans `width` seconds wide, at most `capacity` of them.
#[derive(Debug, Clone)]
struct Level {
    width: f64,
    capacity: usize,
    spans: VecDeque<Span>,
    open: Option<(i64, Span)>,
}

impl Level {
    fn push(&mut self, r: &Row) {
        let k = (r[0] / self.width).floor() as i64;
        match &mut self.open {
            Some((open_k, span)) if *open_k == k => span.extend(r),
            _ => {
                if let Some((_, done)) = self.open.take() {
                    if self.spans.len() == self.capacity {
                        self.spans.pop_front();
                    }
                    self.spans.push_back(done);
                }
                self.open = Some((k, Span::new(r)));
            }
        }
    }

    fn oldest(&self) -> Option<f64> {
        self.spans.front().or(self.open.as_ref().map(|(_, s)| s)).map(|s| s.t0)
    }

    fn spans(&self) -> impl Iterator<Item = &Span> {
        self.spans.iter().chain(self.open.as_ref().map(|(_, s)| s))
    }
}

/// How much a [`History`] keeps.
#[derive(Debug, Clone, PartialEq)]
pub struct HistoryConfig {
    /// Full-resolution rows kept.
    pub recent: usize,
    /// Min/max levels as (span width s, spans kept), finest first.
    pub levels: Vec<(f64, usize)>,
}

impl Default for HistoryConfig {
    /// A minute at full resolution (at the 1 ms logging interval), 50 ms spans for twenty
    /// minutes, 2 s spans for a day: at most about 52 MB, 37 MB after eight hours.
    fn default() -> Self {
        Self { recent: 60_000, levels: vec![(0.05, 24_000), (2.0, 43_200)] }
    }
}

/// The session's chart history.
#[derive(Debug, Clone)]
pub struct History {
    recent: VecDeque<Row>,
    recent_capacity: usize,
    levels: Vec<Level>,
}

/// Where a trace comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Full-resolution rows.
    Recent,
    /// The min/max level of this index (0 finest).
    Level(usize),
}

impl Default for History {
    fn default() -> Self {
        Self::new(&HistoryConfig::default())
    }
}

impl History {
    /// An empty history.
    #[must_use]
    pub fn new(config: &HistoryConfig) -> Self {
        Self {
            recent: VecDeque::new(),
            recent_capacity: config.recent.max(1),
            levels: config
                .levels
                .iter()
                .map(|&(width, capacity)| Level {
                    width,
                    capacity: capacity.max(1),
                    spans: VecDeque::new(),
                    open: None,
                })
                .collect(),
        }
    }

    /// Add a sample (times must not decrease).
    pub fn push(&mut self, s: &Sample) {
        self.push_row(s.values());
    }

    /// Add a row as its columns (times must not decrease): what a console attached to a
    /// remote session keeps of the rows the server sends.
    pub fn push_row(&mut self, r: Row) {
        if self.recent.len() == self.recent_capacity {
            self.recent.pop_front();
        }
        self.recent.push_back(r);
        for level in &mut self.levels {
            level.push(&r);
        }
    }

    /// Forget everything (a reset starts time again at zero).
    pub fn clear(&mut self) {
        self.recent.clear();
        for level in &mut self.levels {
            level.spans.clear();
            level.open = None;
        }
    }

    /// Drop what lies after `t` (a restored snapshot goes on from there). A span that
    /// straddles `t` goes too: its extremes cannot be split.
    pub fn truncate_after(&mut self, t: f64) {
        let keep = self.recent.partition_point(|r| r[0] <= t);
        self.recent.truncate(keep);
        for level in &mut self.levels {
            while level.spans.back().is_some_and(|s| s.t1 > t) {
                level.spans.pop_back();
            }
            if level.open.as_ref().is_some_and(|(_, s)| s.t1 > t) {
                level.open = None;
            }
        }
    }

    /// The newest row.
    #[must_use]
    pub fn latest(&self) -> Option<&Row> {
        self.recent.back()
    }

    /// The oldest time any level still holds, s (the start of the session while the coarsest
    /// level has room).
    #[must_use]
    pub fn start(&self) -> Option<f64> {
        let levels = self.levels.iter().filter_map(Level::oldest);
        levels.chain(self.recent.front().map(|r| r[0])).reduce(f64::min)
    }

    /// Full-resolution rows held.
    #[must_use]
    pub fn recent_len(&self) -> usize {
        self.recent.len()
    }

    /// The most memory this history can take, bytes, whatever the session's length.
    #[must_use]
    pub fn memory_bound(&self) -> usize {
        let row = std::mem::size_of::<Row>();
        let span = std::mem::size_of::<Span>();
        self.recent_capacity * row + self.levels.iter().map(|l| (l.capacity + 1) * span).sum::<usize>()
    }

    /// The memory it holds now, bytes (contents, not allocator slack).
    #[must_use]
    pub fn memory_used(&self) -> usize {
        let row = std::mem::size_of::<Row>();
        let span = std::mem::size_of::<Span>();
        self.recent.len() * row + self.levels.iter().map(|l| (l.spans.len() + 1) * span).sum::<usize>()
    }

    /// The coarsest level's spans, oldest first: the whole session at its lowest resolution.
    pub fn coarsest(&self) -> impl Iterator<Item = &Span> {
        self.levels.last().into_iter().flat_map(Level::spans)
    }

    /// The oldest full-resolution row's time.
    #[must_use]
    pub fn recent_start(&self) -> Option<f64> {
        self.recent.front().map(|r| r[0])
    }

    /// Full-resolution rows with `t0 ≤ t ≤ t1`.
    pub fn recent_between(&self, t0: f64, t1: f64) -> impl Iterator<Item = &Row> {
        let a = self.recent.partition_point(|r| r[0] < t0);
        let b = self.recent.partition_point(|r| r[0] <= t1);
        self.recent.range(a..b.max(a))
    }

    /// The largest |commanded − measured| tilt or rock angle over the full-resolution rows,
    /// deg (a debrief's and a training record's peak error).
    #[must_use]
    pub fn peak_position_error(&self) -> Option<f64> {
        use crate::sim::telemetry::column;
        let (tc, ta, rc, ra) =
            (column("tilt_cmd_deg")?, column("tilt_deg")?, column("rock_cmd_deg")?, column("rock_deg")?);
        self.recent_between(f64::NEG_INFINITY, f64::INFINITY)
            .map(|r| (r[tc] - r[ta]).abs().max((r[rc] - r[ra]).abs()))
            .reduce(f64::max)
    }

    /// Which source serves a window `[t0, t1]` drawn in `buckets` buckets: among those that
    /// still hold `t0`, the coarsest whose spans are no wider than a bucket; if none is fine
    /// enough, the finest that holds `t0`; if none holds it, the coarsest (the oldest data).
    #[must_use]
    pub fn source(&self, t0: f64, t1: f64, buckets: usize) -> Source {
        let bucket = (t1 - t0) / buckets.max(1) as f64;
        // Before the session began there is nothing to hold: a window reaching back past the
        // start is held by whatever holds the start.
        let t0 = t0.max(self.start().unwrap_or(t0));
        let recent_holds = self.recent.front().is_some_and(|r| r[0] <= t0);
        let mut finest_holding = recent_holds.then_some(Source::Recent);
        let mut best = finest_holding;
        for (i, level) in self.levels.iter().enumerate() {
            if level.oldest().is_some_and(|o| o <= t0 + level.width) {
                finest_holding = finest_holding.or(Some(Source::Level(i)));
                if level.width <= bucket {
                    best = Some(Source::Level(i));
                }
            }
        }
        best.or(finest_holding).unwrap_or(if self.levels.is_empty() {
            Source::Recent
        } else {
            Source::Level(self.levels.len() - 1)
        })
    }

    /// The trace of column `col` over `[t0, t1]` in at most `2·buckets` points.
    #[must_use]
    pub fn trace(&self, col: usize, t0: f64, t1: f64, buckets: usize) -> Vec<[f64; 2]> {
        let mut d = Decimator::new(t0, t1, buckets);
        match self.source(t0, t1, buckets) {
            Source::Recent => {
                for r in self.recent_between(t0, t1) {
                    d.add(r[0], r[col]);
                }
            }
            Source::Level(i) => {
                for s in self.levels[i].spans().filter(|s| s.t1 >= t0 && s.t0 <= t1) {
                    // A span at the window's edge is drawn at the edge, not past it.
                    let mid = (0.5 * (s.t0 + s.t1)).clamp(t0, t1);
                    d.add(mid, s.lo[col]);
                    d.add(mid, s.hi[col]);
                }
            }
        }
        d.finish()
    }

    /// Column `col` at time `t`: `(v, v)` from the nearest full-resolution row, or the
    /// `(min, max)` of the span holding `t` in the finest level that has it.
    #[must_use]
    pub fn value_at(&self, col: usize, t: f64) -> Option<(f64, f64)> {
        if self.recent.front().is_some_and(|r| r[0] <= t) {
            let i = self.recent.partition_point(|r| r[0] < t);
            let near = [i.checked_sub(1), Some(i)]
                .into_iter()
                .flatten()
                .filter_map(|k| self.recent.get(k))
                .min_by(|a, b| (a[0] - t).abs().total_cmp(&(b[0] - t).abs()))?;
            return Some((near[col], near[col]));
        }
        let holds = |l: &Level, s: &Span| (t / l.width).floor() == (s.t0 / l.width).floor();
        self.levels.iter().find_map(|l| l.spans().find(|s| holds(l, s))).map(|s| (s.lo[col], s.hi[col]))
    }
}

/// Min/max decimation into buckets across `[t0, t1]`: each bucket keeps its lowest and its
/// highest point, in the order they occurred, so the line passes through both.
#[derive(Debug)]
pub struct Decimator {
    t0: f64,
    width: f64,
    buckets: usize,
    out: Vec<[f64; 2]>,
    current: Option<(usize, [f64; 2], [f64; 2])>,
}

impl Decimator {
    /// Buckets across `[t0, t1]`.
    #[must_use]
    pub fn new(t0: f64, t1: f64, buckets: usize) -> Self {
        let buckets = buckets.max(1);
        Self {
            t0,
            width: ((t1 - t0) / buckets as f64).max(f64::MIN_POSITIVE),
            buckets,
            out: Vec::with_capacity(2 * buckets),
            current: None,
        }
    }

    /// Add a point (times in order); non-finite values are skipped.
    pub fn add(&mut self, t: f64, v: f64) {
        if !v.is_finite() {
            return;
        }
        let k = (((t - self.t0) / self.width).max(0.0) as usize).min(self.buckets - 1);
        match &mut self.current {
            Some((b, lo, hi)) if *b == k => {
                if v < lo[1] {
                    *lo = [t, v];
                }
                if v > hi[1] {
                    *hi = [t, v];
                }
            }
            _ => {
                self.flush();
                self.current = Some((k, [t, v], [t, v]));
            }
        }
    }

    fn flush(&mut self) {
        if let Some((_, lo, hi)) = self.current.take() {
            if lo == hi {
                self.out.push(lo);
            } else if lo[0] <= hi[0] {
                self.out.extend([lo, hi]);
            } else {
                self.out.extend([hi, lo]);
            }
        }
    }

    /// The decimated points.
    #[must_use]
    pub fn finish(mut self) -> Vec<[f64; 2]> {
        self.flush();
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::telemetry::column;

    fn sample(t: f64, dp: f64) -> Sample {
        Sample { t_s: t, tilt_dp_psi: dp, ..Sample::default() }
    }

    #[test]
    fn a_one_sample_spike_survives_decimation_at_every_level() {
        let mut h = History::new(&HistoryConfig { recent: 2_000, levels: vec![(0.05, 100), (1.0, 1_000)] });
        let col = column("tilt_dp_psi").expect("column");
        for i in 0..100_000 {
            let t = f64::from(i) * 1e-3;
            h.push(&sample(t, if i == 4321 { 50.0 } else { (t * 3.0).sin() }));
        }
        // 0-10 s has left the recent rows and the 50 ms level; the 1 s level holds it.
        assert_eq!(h.source(0.0, 10.0, 80), Source::Level(1));
        let pts = h.trace(col, 0.0, 10.0, 80);
        assert!(pts.len() <= 160, "{} points for 80 buckets", pts.len());
        assert!(pts.iter().any(|p| p[1] == 50.0), "the spike must be drawn");
        assert_eq!(h.start(), Some(0.0), "the coarsest level reaches back to the start");
        let mut young = History::new(&HistoryConfig { recent: 2_000, levels: vec![(1.0, 10)] });
        young.push(&sample(0.0, 0.0));
        young.push(&sample(0.001, 1.0));
        assert_eq!(young.source(-5.0, 0.001, 100), Source::Recent, "a window before the start: still full resolution");
        // The newest second comes from the full-resolution rows, exactly.
        assert_eq!(h.source(99.0, 99.999, 2_000), Source::Recent);
        let exact = h.trace(col, 99.0, 99.999, 2_000);
        assert_eq!(exact.len(), 1_000);
        assert!(exact.iter().all(|p| p[1] == (p[0] * 3.0).sin()));
    }

    #[test]
    fn memory_stays_within_its_bound_over_a_long_session() {
        // Eight simulated hours at a 10 ms logging interval into a history sized like the
        // default: what it holds never exceeds the bound it states, and t = 0 stays reachable.
        let mut h = History::new(&HistoryConfig { recent: 6_000, levels: vec![(0.5, 2_400), (20.0, 4_320)] });
        let bound = h.memory_bound();
        for i in 0..(8 * 3600 * 100) {
            let t = f64::from(i) * 1e-2;
            h.push(&sample(t, t.sin()));
        }
        assert!(h.memory_used() <= bound, "{} > {bound}", h.memory_used());
        assert_eq!(h.start(), Some(0.0));
        let first_hour = h.trace(column("tilt_dp_psi").expect("col"), 0.0, 3600.0, 500);
        assert!(first_hour.len() > 100 && first_hour.iter().all(|p| p[0] <= 3600.0));
        assert_eq!(h.recent_len(), 6_000);
        // The recent window is the samples themselves, exactly.
        let col = column("tilt_dp_psi").expect("col");
        let end = f64::from(8 * 3600 * 100 - 1) * 1e-2;
        let recent: Vec<[f64; 2]> = h.recent_between(end - 59.99, end).map(|r| [r[0], r[col]]).collect();
        assert_eq!(recent.len(), 6_000);
        for [t, v] in recent {
            assert_eq!(v.to_bits(), t.sin().to_bits(), "the row of t = {t} as pushed");
        }
    }

    #[test]
    fn value_at_reads_the_nearest_row_or_the_span() {
        let mut h = History::new(&HistoryConfig { recent: 100, levels: vec![(1.0, 100)] });
        for i in 0..1_000 {
            h.push(&sample(f64::from(i) * 0.01, f64::from(i)));
        }
        let col = column("tilt_dp_psi").expect("col");
        assert_eq!(h.value_at(col, 9.5), Some((950.0, 950.0)));
        assert_eq!(h.value_at(col, 2.5), Some((200.0, 299.0)), "an older time reads its span's range");
    }
}
