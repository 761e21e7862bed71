//! The speed profile the MPC tracks (the lanes issue, item 5): how fast the path ahead may
//! be driven. An extension of the paper, whose MPC only penalises curvature-weighted speed.
//!
//! At arc length s the local limit is
//!
//! ```text
//! v_lim(s) = min( v_max,  √(a_lat / |κ(s)|),  δ̇_max / |dδ/ds| ),   δ(s) = atan(L·κ(s))
//! ```
//!
//! — the lateral-acceleration limit `a_lat` (a world parameter, `tracker.max_lateral_accel`)
//! and the steering-rate limit δ̇_max (a car at speed v turns its wheels at v·|dδ/ds|). dδ/ds
//! is a central difference over ±[`RATE_HALF_WINDOW`], the spacing of the smoothed path, so
//! the curvature steps where two smoothing pieces meet do not read as infinite rates.
//! Where the planned footprint passes within `tracker.slow_clearance` c₀ of an obstacle (the
//! clearance the planning pipeline attaches to the path), also v ≤ v_slow + (v_max −
//! v_slow)·c/c₀ with v_slow = `tracker.slow_speed`: a driver slows down to pass a parked car
//! closely, where a tracking error costs most. A backward pass then makes the profile brakeable at `decel` (half the car's `max_decel`, a
//! comfortable deceleration that leaves the QP room): v(s) ≤ √(v(s + Δ)² + 2·decel·Δ).

use crate::path::ReferencePath;

/// Half-width of the central difference of the steering angle along the path [m].
pub const RATE_HALF_WINDOW: f64 = 0.5;
/// Grid spacing of the profile [m].
pub const GRID: f64 = 0.25;

/// The limits that shape the profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileLimits {
    /// Top speed [m/s].
    pub v_max: f64,
    /// Lateral-acceleration limit [m/s²]; ≤ 0 or non-finite: none.
    pub a_lat: f64,
    /// Steering-rate limit [rad/s]; ≤ 0 or non-finite: none.
    pub steer_rate: f64,
    /// Wheelbase [m].
    pub wheelbase: f64,
    /// Deceleration the profile plans with [m/s²].
    pub decel: f64,
    /// Clearance below which the profile slows [m] (≤ 0: never).
    pub slow_clearance: f64,
    /// Speed at zero clearance [m/s].
    pub slow_speed: f64,
}

impl ProfileLimits {
    /// The local limit at `s` (before the braking pass) [m/s].
    pub fn local(&self, path: &ReferencePath, s: f64) -> f64 {
        let mut v = self.v_max;
        let k = path.abs_curvature(s);
        if self.a_lat.is_finite() && self.a_lat > 0.0 && k > 1e-9 {
            v = v.min((self.a_lat / k).sqrt());
        }
        if self.steer_rate.is_finite() && self.steer_rate > 0.0 {
            let h = RATE_HALF_WINDOW;
            let delta = |s: f64| (self.wheelbase * path.sample(s).2).atan();
            let (a, b) = ((s - h).max(0.0), (s + h).min(path.length()));
            if b > a {
                let rate = (delta(b) - delta(a)).abs() / (b - a);
                if rate > 1e-9 {
                    v = v.min(self.steer_rate / rate);
                }
            }
        }
        let c = path.clearance_at(s);
        if self.slow_clearance > 0.0 && c < self.slow_clearance {
            let f = (c.max(0.0) / self.slow_clearance).min(1.0);
            let slow = self.slow_speed.clamp(0.0, self.v_max);
            v = v.min(slow + (self.v_max - slow) * f);
        }
        v.max(0.0)
    }

    /// The profile from `s0` over `length` [m] ahead, on a grid of [`GRID`], brakeable at
    /// `decel`; read it with [`Profile::at`].
    pub fn profile(&self, path: &ReferencePath, s0: f64, length: f64) -> Profile {
        let n = ((length.max(0.0) / GRID).ceil() as usize).clamp(1, 100_000);
        let mut v: Vec<f64> = (0..=n)
            .map(|j| self.local(path, s0 + j as f64 * GRID))
            .collect();
        let d = if self.decel.is_finite() && self.decel > 0.0 {
            self.decel
        } else {
            f64::INFINITY
        };
        for j in (0..n).rev() {
            let reach = (v[j + 1] * v[j + 1] + 2.0 * d * GRID).sqrt();
            v[j] = v[j].min(reach);
        }
        Profile { s0, v }
    }
}

/// A speed profile over a stretch of path.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    s0: f64,
    v: Vec<f64>,
}

impl Profile {
    /// The profile speed at arc length `s` [m/s], linearly interpolated (held beyond the
    /// grid).
    pub fn at(&self, s: f64) -> f64 {
        let x = ((s - self.s0) / GRID).max(0.0);
        let j = x.floor() as usize;
        if j + 1 >= self.v.len() {
            return *self.v.last().unwrap_or(&0.0);
        }
        let t = x - j as f64;
        self.v[j] + t * (self.v[j + 1] - self.v[j])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::P;

    fn limits() -> ProfileLimits {
        ProfileLimits {
            v_max: 5.0,
            a_lat: 2.0,
            steer_rate: 1.2,
            wheelbase: 2.7,
            decel: 2.0,
            slow_clearance: 1.0,
            slow_speed: 1.5,
        }
    }

    #[test]
    fn straight_road_is_driven_at_top_speed() {
        let pts: Vec<P> = (0..=100).map(|i| P::new(i as f64 * 0.5, 0.0)).collect();
        let path = ReferencePath::from_points(&pts).unwrap();
        let p = limits().profile(&path, 0.0, 40.0);
        for s in [0.0, 10.0, 39.0] {
            assert!((p.at(s) - 5.0).abs() < 1e-9);
        }
    }

    #[test]
    fn a_circle_is_driven_at_the_lateral_limit_and_braked_for_ahead() {
        // 30 m straight, then a circle of radius 5 m: √(2·5) = 3.16 m/s on it
        let mut pts: Vec<P> = (0..=60)
            .map(|i| P::new(i as f64 * 0.5 - 30.0, -5.0))
            .collect();
        for i in 1..=60 {
            let a = -std::f64::consts::FRAC_PI_2 + i as f64 * 0.05;
            pts.push(P::new(5.0 * a.cos(), 5.0 * a.sin()));
        }
        let path = ReferencePath::from_points(&pts).unwrap();
        let lim = ProfileLimits {
            steer_rate: 0.0,
            ..limits()
        };
        let p = lim.profile(&path, 0.0, path.length());
        let on_circle = p.at(40.0);
        assert!((on_circle - 10f64.sqrt()).abs() < 0.1, "{on_circle}");
        // brakeable: 2 m before the full curvature (the first interior circle point, 30.5 m;
        // the curvature is interpolated from 30 m on) at most √(3.16² + 2·2·2) ≈ 4.24 m/s
        assert!((p.at(30.5) - 10f64.sqrt()).abs() < 0.05, "{}", p.at(30.5));
        assert!(
            p.at(28.5) <= (10.0f64 + 8.0).sqrt() + 1e-9,
            "{}",
            p.at(28.5)
        );
        assert!((p.at(5.0) - 5.0).abs() < 1e-9);
        // the steering-rate limit slows the car where the curvature starts (δ steps from 0
        // to ≈ atan(2.7/5) = 0.5 rad): v ≤ 1.2 rad/s / (Δδ / 1 m) there, below the
        // lateral limit
        let p = limits().profile(&path, 0.0, path.length());
        let delta = |s: f64| (2.7 * path.sample(s).2).atan();
        let bound = 1.2 / (delta(30.5) - delta(29.5)).abs();
        assert!(bound < 3.0, "{bound}");
        assert!(p.at(30.0) <= bound + 1e-9, "{} {bound}", p.at(30.0));
    }
}
