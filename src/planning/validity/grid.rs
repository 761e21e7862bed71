//! The uniform-grid broad phase: which obstacle entries a footprint's bounding box may
//! touch.

use crate::geometry::P;

/// Candidate entry indices: on the stack while few (the usual case), else on the heap.
pub(super) struct CandBuf {
    len: usize,
    stack: [u32; CandBuf::STACK],
    heap: Option<Vec<u32>>,
}

impl CandBuf {
    const STACK: usize = 48;

    #[inline]
    pub(super) fn new() -> Self {
        CandBuf {
            len: 0,
            stack: [0; CandBuf::STACK],
            heap: None,
        }
    }

    #[inline]
    pub(super) fn clear(&mut self) {
        self.len = 0;
        self.heap = None;
    }

    #[inline]
    pub(super) fn extend_from_slice(&mut self, v: &[u32]) {
        match &mut self.heap {
            Some(h) => h.extend_from_slice(v),
            None if self.len + v.len() <= Self::STACK => {
                self.stack[self.len..self.len + v.len()].copy_from_slice(v);
                self.len += v.len();
            }
            None => {
                let mut h = self.stack[..self.len].to_vec();
                h.extend_from_slice(v);
                self.heap = Some(h);
            }
        }
    }

    /// Sorts and removes duplicates (as `sort_unstable` + `dedup`).
    #[inline]
    pub(super) fn sort_dedup(&mut self) {
        match &mut self.heap {
            Some(h) => {
                h.sort_unstable();
                h.dedup();
            }
            None => {
                let s = &mut self.stack[..self.len];
                s.sort_unstable();
                let mut w = 0;
                for r in 0..s.len() {
                    if w == 0 || s[r] != s[w - 1] {
                        s[w] = s[r];
                        w += 1;
                    }
                }
                self.len = w;
            }
        }
    }

    #[inline]
    pub(super) fn as_slice(&self) -> &[u32] {
        match &self.heap {
            Some(h) => h,
            None => &self.stack[..self.len],
        }
    }
}

#[inline]
pub(super) fn cell_of(lo: P, cell: f64, nx: usize, ny: usize, x: f64, y: f64) -> (usize, usize) {
    // clamped first, then truncated: the floor of the clamped value, i.e. the clamped
    // floor, without a call to libm's `floor` (the baseline x86-64 target has no `roundsd`)
    let i = (x - lo.x) / cell;
    let j = (y - lo.y) / cell;
    let ci = if i.is_finite() {
        i.clamp(0.0, (nx - 1) as i64 as f64)
    } else {
        0.0
    };
    let cj = if j.is_finite() {
        j.clamp(0.0, (ny - 1) as i64 as f64)
    } else {
        0.0
    };
    // through i64: one truncating conversion instruction (f64 → u64 needs several on
    // x86-64), the same value for these clamped, non-negative numbers
    (ci as i64 as usize, cj as i64 as usize)
}
