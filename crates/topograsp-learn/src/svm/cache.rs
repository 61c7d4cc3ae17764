//! A least-recently-used cache of kernel-matrix rows, sized in bytes, as libsvm's `Cache`:
//! rows hold `f32` values (as libsvm's `Qfloat`), may be partially filled (only the first
//! `len` columns, the active set of the solver), and support swapping two indices, which the
//! solver does when it shrinks the active set.

const NONE: usize = usize::MAX;

/// The LRU row cache.
#[derive(Debug)]
pub struct RowCache {
    rows: Vec<Vec<f32>>,
    prev: Vec<usize>,
    next: Vec<usize>,
    /// Head of the LRU list (least recently used) and its tail (most recent).
    head: usize,
    tail: usize,
    /// Floats that may still be allocated.
    budget: usize,
}

impl RowCache {
    /// A cache for `n` rows of at most `n` values each, using about `bytes` bytes (at least two
    /// full rows, so that the two rows of one solver step always fit together).
    pub fn new(n: usize, bytes: usize) -> Self {
        let budget = (bytes / std::mem::size_of::<f32>()).max(2 * n);
        Self {
            rows: vec![Vec::new(); n],
            prev: vec![NONE; n],
            next: vec![NONE; n],
            head: NONE,
            tail: NONE,
            budget,
        }
    }

    fn unlink(&mut self, i: usize) {
        let (p, n) = (self.prev[i], self.next[i]);
        if p != NONE {
            self.next[p] = n;
        } else if self.head == i {
            self.head = n;
        }
        if n != NONE {
            self.prev[n] = p;
        } else if self.tail == i {
            self.tail = p;
        }
        self.prev[i] = NONE;
        self.next[i] = NONE;
    }

    fn push_back(&mut self, i: usize) {
        self.prev[i] = self.tail;
        self.next[i] = NONE;
        if self.tail != NONE {
            self.next[self.tail] = i;
        } else {
            self.head = i;
        }
        self.tail = i;
    }

    fn is_linked(&self, i: usize) -> bool {
        self.head == i || self.prev[i] != NONE
    }

    fn free(&mut self, i: usize) {
        self.unlink(i);
        self.budget += self.rows[i].len();
        self.rows[i] = Vec::new();
    }

    /// Makes row `i` hold at least `len` values; `fill(row, start)` computes the values
    /// `row[start..]` that were missing. Returns nothing; read the row with [`RowCache::row`].
    pub fn ensure(&mut self, i: usize, len: usize, fill: impl FnOnce(&mut [f32], usize)) {
        if self.is_linked(i) {
            self.unlink(i);
        }
        let have = self.rows[i].len();
        if have < len {
            let more = len - have;
            while self.budget < more && self.head != NONE {
                let old = self.head;
                self.free(old);
            }
            self.budget = self.budget.saturating_sub(more);
            let row = &mut self.rows[i];
            row.reserve_exact(len - row.len());
            row.resize(len, 0.0);
            fill(&mut row[have..], have);
        }
        self.push_back(i);
    }

    /// Row `i` (as filled by the last [`RowCache::ensure`]).
    #[inline]
    pub fn row(&self, i: usize) -> &[f32] {
        &self.rows[i]
    }

    /// Swaps indices `i` and `j`: the rows themselves and their entries `i` and `j` in every
    /// cached row (a row holding `i` but not `j` is dropped, as libsvm does).
    pub fn swap_index(&mut self, i: usize, j: usize) {
        if i == j {
            return;
        }
        let (i, j) = (i.min(j), i.max(j));
        let li = self.is_linked(i);
        let lj = self.is_linked(j);
        if li {
            self.unlink(i);
        }
        if lj {
            self.unlink(j);
        }
        self.rows.swap(i, j);
        if li {
            self.push_back(j);
        }
        if lj {
            self.push_back(i);
        }
        let mut h = self.head;
        while h != NONE {
            let nxt = self.next[h];
            let len = self.rows[h].len();
            if len > i {
                if len > j {
                    self.rows[h].swap(i, j);
                } else {
                    self.free(h);
                }
            }
            h = nxt;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fill_with(i: usize) -> impl FnOnce(&mut [f32], usize) {
        move |row: &mut [f32], start: usize| {
            for (k, v) in row.iter_mut().enumerate() {
                *v = (i * 100 + start + k) as f32;
            }
        }
    }

    #[test]
    fn rows_are_computed_once_extended_and_evicted_least_recent_first() {
        // Budget: 2 full rows of 4 (the minimum).
        let mut c = RowCache::new(4, 0);
        c.ensure(0, 4, fill_with(0));
        c.ensure(1, 2, fill_with(1));
        assert_eq!(c.row(1), &[100.0, 101.0]);
        c.ensure(1, 4, |_, _| {}); // extension computes only the tail
        assert_eq!(c.row(1), &[100.0, 101.0, 0.0, 0.0]);
        c.ensure(0, 4, |_, _| panic!("row 0 is cached"));
        // Row 2 needs room: row 1 (least recently used) goes.
        c.ensure(2, 4, fill_with(2));
        assert!(c.row(1).is_empty());
        assert_eq!(c.row(0), &[0.0, 1.0, 2.0, 3.0]);
    }

    #[test]
    fn swap_index_swaps_rows_and_entries() {
        let mut c = RowCache::new(4, 1 << 20);
        c.ensure(0, 4, fill_with(0));
        c.ensure(3, 2, fill_with(3));
        c.swap_index(1, 2);
        assert_eq!(c.row(0), &[0.0, 2.0, 1.0, 3.0]);
        assert!(c.row(3).is_empty(), "row 3 held index 1 but not 2");
        c.swap_index(0, 1);
        assert!(c.row(0).is_empty());
        assert_eq!(c.row(1), &[2.0, 0.0, 1.0, 3.0]);
    }
}
