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
    let mut p = at;
    let scale = 1.0 + at.iter().fold(0.0f64, |m, v| m.max(v.abs()));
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
