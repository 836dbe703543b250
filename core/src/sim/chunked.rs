//! An append-mostly list whose copies share their full chunks: the event log, the applied
//! events and the alarm history grow with the session, and every snapshot (120 automatic
//! rewind points, the named ones) holds a copy of each. Copying a `Chunked` copies one partial
//! chunk and a list of shared pointers, so a long session's snapshots cost memory for what
//! changed, not for the whole history again. Changing an old entry (an alarm acknowledged)
//! copies only its chunk, and only if a snapshot still shares it.

use std::sync::Arc;

/// Entries per shared chunk.
pub(crate) const CHUNK: usize = 1024;

/// The list.
#[derive(Debug, Clone)]
pub struct Chunked<T> {
    full: Vec<Arc<Vec<T>>>,
    tail: Vec<T>,
}

impl<T> Default for Chunked<T> {
    fn default() -> Self {
        Self { full: Vec::new(), tail: Vec::new() }
    }
}

impl<T: Clone> Chunked<T> {
    /// Append an entry.
    pub fn push(&mut self, v: T) {
        self.tail.push(v);
        if self.tail.len() == CHUNK {
            self.full.push(Arc::new(std::mem::take(&mut self.tail)));
        }
    }

    /// Entries held.
    #[must_use]
    pub fn len(&self) -> usize {
        self.full.len() * CHUNK + self.tail.len()
    }

    /// Whether it is empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The entry at `i`.
    #[must_use]
    pub fn get(&self, i: usize) -> Option<&T> {
        match self.full.get(i / CHUNK) {
            Some(c) => c.get(i % CHUNK),
            None => self.tail.get(i - self.full.len() * CHUNK),
        }
    }

    /// The last entry.
    #[must_use]
    pub fn last(&self) -> Option<&T> {
        self.tail.last().or_else(|| self.full.last().and_then(|c| c.last()))
    }

    /// Every entry, oldest first.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &T> {
        self.full.iter().flat_map(|c| c.iter()).chain(self.tail.iter())
    }

    /// The entries from index `start` on.
    pub fn iter_from(&self, start: usize) -> impl Iterator<Item = &T> {
        let chunk = start / CHUNK;
        let skip = start % CHUNK;
        self.full.iter().skip(chunk).flat_map(|c| c.iter()).chain(self.tail.iter()).skip(if chunk <= self.full.len() {
            skip
        } else {
            usize::MAX
        })
    }

    /// Empty it.
    pub fn clear(&mut self) {
        self.full.clear();
        self.tail.clear();
    }

    /// Drop the oldest full chunk; returns how many entries went.
    pub fn drop_oldest_chunk(&mut self) -> usize {
        if self.full.is_empty() {
            0
        } else {
            self.full.remove(0);
            CHUNK
        }
    }

    /// The newest entry for which `pred` holds, to change.
    pub fn last_matching_mut(&mut self, pred: impl Fn(&T) -> bool) -> Option<&mut T> {
        if let Some(i) = self.tail.iter().rposition(&pred) {
            return self.tail.get_mut(i);
        }
        let (c, i) =
            self.full.iter().enumerate().rev().find_map(|(c, chunk)| chunk.iter().rposition(&pred).map(|i| (c, i)))?;
        Arc::make_mut(&mut self.full[c]).get_mut(i)
    }

    /// Apply `f` to the newest entries, newest first, while `pred` holds.
    pub fn update_newest_while(&mut self, pred: impl Fn(&T) -> bool, mut f: impl FnMut(&mut T)) {
        for v in self.tail.iter_mut().rev() {
            if !pred(v) {
                return;
            }
            f(v);
        }
        for chunk in self.full.iter_mut().rev() {
            if !chunk.last().is_some_and(&pred) {
                return;
            }
            for v in Arc::make_mut(chunk).iter_mut().rev() {
                if !pred(v) {
                    return;
                }
                f(v);
            }
        }
    }
}

impl<'a, T: Clone> IntoIterator for &'a Chunked<T> {
    type Item = &'a T;
    type IntoIter = Box<dyn DoubleEndedIterator<Item = &'a T> + 'a>;

    fn into_iter(self) -> Self::IntoIter {
        Box::new(self.iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copies_share_their_full_chunks_and_part_on_change() {
        let mut a: Chunked<u32> = Chunked::default();
        for i in 0..(2 * CHUNK as u32 + 10) {
            a.push(i);
        }
        let b = a.clone();
        assert!(Arc::ptr_eq(&a.full[0], &b.full[0]), "a copy shares the full chunks");
        assert_eq!(a.len(), 2 * CHUNK + 10);
        assert_eq!(a.get(CHUNK + 3), Some(&(CHUNK as u32 + 3)));
        assert_eq!(
            a.iter_from(2 * CHUNK + 8).copied().collect::<Vec<_>>(),
            [2 * CHUNK as u32 + 8, 2 * CHUNK as u32 + 9]
        );
        assert_eq!(a.iter_from(5).count(), 2 * CHUNK + 5);
        assert_eq!(a.iter_from(10 * CHUNK).count(), 0);
        *a.last_matching_mut(|v| *v == 7).expect("found") = 70;
        assert!(!Arc::ptr_eq(&a.full[0], &b.full[0]), "a change copies its chunk");
        assert!(Arc::ptr_eq(&a.full[1], &b.full[1]), "and only that one");
        assert_eq!((a.get(7), b.get(7)), (Some(&70), Some(&7)));
        a.update_newest_while(|v| *v >= 2 * CHUNK as u32, |v| *v = 0);
        assert_eq!(a.iter().rev().take(10).sum::<u32>(), 0);
        assert_eq!(a.get(2 * CHUNK - 1), Some(&(2 * CHUNK as u32 - 1)));
        assert_eq!(a.drop_oldest_chunk(), CHUNK);
        assert_eq!(a.len(), CHUNK + 10);
    }
}
