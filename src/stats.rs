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

#[cfg(test)]
mod tests {
    use super::*;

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
