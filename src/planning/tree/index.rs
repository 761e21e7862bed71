//! The kd-tree indices of a tree's nodes.

use kiddo::MutableKdTree;

use crate::vehicle::State;

/// Weight of the heading in the state metric of exploring extensions [m]: two states at the
/// same position whose headings differ by θ are 2·w·sin(θ/2) apart.
pub const HEADING_WEIGHT: f64 = 2.0;

/// The key of a state in the exploring index: (x, y, w·cos ψ, w·sin ψ).
pub(super) fn state_key(s: &State) -> [f64; 4] {
    let (sn, cs) = s.heading.sin_cos();
    [s.x, s.y, HEADING_WEIGHT * cs, HEADING_WEIGHT * sn]
}

/// Adds `p` to `kd` as item `id`. kiddo refuses more than a bucket of points sharing a
/// coordinate on a split axis, so such points are nudged by a negligible amount (the node
/// keeps its exact state). Returns the key used and whether it was added.
pub(super) fn kd_add<const K: usize>(
    kd: &mut MutableKdTree<f64, K>,
    at: [f64; K],
    id: usize,
) -> ([f64; K], bool) {
    let scale = 1.0 + at.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // every key gets its own negligible offset (a fraction of 1e-9 of the coordinates' size,
    // from the id), so that nodes at exactly one coordinate — a route followed along x = 2.5
    // from many nodes, every heading π/2 — do not fill one of kiddo's buckets on a split
    // axis, where each further add would fail and retry
    let mut p = at;
    let mut h = (id as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    for q in p.iter_mut() {
        h ^= h >> 29;
        h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        let u = (h >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        *q += 1e-10 * scale * u;
    }
    let at = p;
    for k in 0..64 {
        if kd.add(&p, id as u32).is_ok() {
            return (p, true);
        }
        let eps = 1e-9 * scale * (k + 1) as f64;
        for (j, (q, a)) in p.iter_mut().zip(at).enumerate() {
            *q = if j % 2 == 0 { a + eps } else { a - eps };
        }
    }
    (p, false)
}
