//! Summary statistics shared by every report: one definition of a percentile.
//!
//! Percentiles interpolate linearly between order statistics (Hyndman & Fan's type 7, the
//! default of R, NumPy and Julia): for `n` sorted values, quantile `q` lies at position
//! `q · (n − 1)`. The median is the 0.5 quantile, the mean of the two middle values for an
//! even count.

/// Linear-interpolation quantile `q` ∈ [0, 1] of **sorted** values (0 when empty).
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    match sorted.len() {
        0 => 0.0,
        1 => sorted[0],
        n => {
            let x = q.clamp(0.0, 1.0) * (n - 1) as f64;
            let i = (x.floor() as usize).min(n - 1);
            let j = (i + 1).min(n - 1);
            sorted[i] + (sorted[j] - sorted[i]) * (x - i as f64)
        }
    }
}

/// Median of a list, sorting it in place (0 when empty).
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    percentile(v, 0.5)
}

/// Resamples of [`bootstrap_mean_ci95`].
pub const BOOTSTRAP_RESAMPLES: usize = 2000;
/// Seed of [`bootstrap_mean_ci95`]: the interval of one list is the same on every machine.
pub const BOOTSTRAP_SEED: u64 = 0x5EED_C195;

/// 95 % confidence interval of the mean of `v` by the percentile bootstrap
/// ([`BOOTSTRAP_RESAMPLES`] resamples with replacement, the 2.5 % and 97.5 % quantiles of
/// their means), from a fixed seed so that the same values always give the same interval.
/// `None` for an empty list.
pub fn bootstrap_mean_ci95(v: &[f64]) -> Option<[f64; 2]> {
    use rand::{RngExt, SeedableRng};
    if v.is_empty() {
        return None;
    }
    let n = v.len();
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(BOOTSTRAP_SEED);
    let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| (0..n).map(|_| v[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    Some([percentile(&means, 0.025), percentile(&means, 0.975)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bootstrap_interval_covers_the_mean_and_shrinks_with_n() {
        assert_eq!(bootstrap_mean_ci95(&[]), None);
        assert_eq!(bootstrap_mean_ci95(&[4.0, 4.0]), Some([4.0, 4.0]));
        let small: Vec<f64> = (0..20).map(|i| (i % 7) as f64).collect();
        let big: Vec<f64> = (0..2000).map(|i| (i % 7) as f64).collect();
        let m = big.iter().sum::<f64>() / big.len() as f64;
        let [lo, hi] = bootstrap_mean_ci95(&small).unwrap();
        let mean_small = small.iter().sum::<f64>() / 20.0;
        assert!(lo < mean_small && mean_small < hi, "{lo} {mean_small} {hi}");
        let [lo2, hi2] = bootstrap_mean_ci95(&big).unwrap();
        assert!(lo2 < m && m < hi2, "{lo2} {hi2}");
        // a normal-theory interval for comparison: ±1.96·σ/√n, σ = 2 for 0..=6 uniform
        let half = 1.96 * 2.0 / (2000f64).sqrt();
        assert!(
            ((hi2 - lo2) / 2.0 - half).abs() < 0.3 * half,
            "{lo2} {hi2} vs ±{half}"
        );
        assert!(hi2 - lo2 < 0.5 * (hi - lo));
        // deterministic
        assert_eq!(bootstrap_mean_ci95(&small), bootstrap_mean_ci95(&small));
    }

    #[test]
    fn type_7_quantiles() {
        assert_eq!(percentile(&[], 0.5), 0.0);
        assert_eq!(percentile(&[3.0], 0.95), 3.0);
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 1.0), 4.0);
        assert_eq!(percentile(&v, 0.5), 2.5);
        // numpy.percentile([1, 2, 3, 4], 95) = 3.85
        assert!((percentile(&v, 0.95) - 3.85).abs() < 1e-12);
        assert_eq!(median(&mut [5.0, 1.0, 3.0]), 3.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        // out-of-range q is clamped, NaN-free
        assert_eq!(percentile(&v, 2.0), 4.0);
    }
}
