//! The bounded ring of samples the charts draw from.

use std::collections::VecDeque;

use super::Sample;

/// The newest samples, at most `capacity` of them; the oldest fall off.
#[derive(Debug, Clone)]
pub struct Ring {
    samples: VecDeque<Sample>,
    capacity: usize,
    total: u64,
}

impl Ring {
    /// An empty ring holding up to `capacity` samples.
    #[must_use]
    pub fn new(capacity: usize) -> Self {
        Self { samples: VecDeque::new(), capacity: capacity.max(1), total: 0 }
    }

    /// Add a sample, dropping the oldest when full.
    pub fn push(&mut self, s: Sample) {
        if self.samples.len() == self.capacity {
            self.samples.pop_front();
        }
        self.samples.push_back(s);
        self.total += 1;
    }

    /// Samples held, oldest first.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &Sample> + ExactSizeIterator {
        self.samples.iter()
    }

    /// Samples with `t0 ≤ t_s ≤ t1`, oldest first, found by bisection (the ring is ordered).
    pub fn between(&self, t0: f64, t1: f64) -> impl Iterator<Item = &Sample> {
        let a = self.samples.partition_point(|s| s.t_s < t0);
        let b = self.samples.partition_point(|s| s.t_s <= t1);
        self.samples.range(a..b.max(a))
    }

    /// The newest sample.
    #[must_use]
    pub fn latest(&self) -> Option<&Sample> {
        self.samples.back()
    }

    /// Samples held.
    #[must_use]
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Samples ever pushed (held or fallen off).
    #[must_use]
    pub fn total(&self) -> u64 {
        self.total
    }

    /// Capacity.
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Forget everything.
    pub fn clear(&mut self) {
        self.samples.clear();
        self.total = 0;
    }

    /// The samples pushed after the first `seen` ever pushed (those still held), oldest first:
    /// what a reader that last saw [`Ring::total`] = `seen` has not read yet.
    pub fn since(&self, seen: u64) -> impl Iterator<Item = &Sample> {
        let new = usize::try_from(self.total.saturating_sub(seen)).unwrap_or(usize::MAX).min(self.samples.len());
        self.samples.range(self.samples.len() - new..)
    }

    /// Drop the samples after `t` (a restored snapshot goes on from there).
    pub fn truncate_after(&mut self, t: f64) {
        let keep = self.samples.partition_point(|s| s.t_s <= t);
        let dropped = self.samples.len() - keep;
        self.samples.truncate(keep);
        self.total -= dropped as u64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_drops_oldest() {
        let mut r = Ring::new(3);
        for i in 0..5 {
            r.push(Sample { t_s: f64::from(i), ..Sample::default() });
        }
        let ts: Vec<f64> = r.iter().map(|s| s.t_s).collect();
        assert_eq!(ts, [2.0, 3.0, 4.0]);
        assert_eq!(r.total(), 5);
    }
}
