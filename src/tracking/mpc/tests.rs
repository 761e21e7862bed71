//! Tests of the parent module.

use super::*;
use crate::geometry::P;

const TOL: f64 = 1e-6;

fn mpc() -> (Mpc, VehicleParams) {
    let veh = VehicleParams::default();
    (Mpc::new(&TrackerConfig::default(), &veh, 0.1).unwrap(), veh)
}

fn straight(len: f64) -> ReferencePath {
    let n = (len / 0.5) as usize;
    let pts: Vec<P> = (0..=n).map(|i| P::new(i as f64 * 0.5, 0.0)).collect();
    ReferencePath::from_points(&pts).unwrap()
}

/// 30 m straight, then a left arc of radius `r` over 180°, then 30 m straight.
fn straight_arc(r: f64) -> ReferencePath {
    let mut pts: Vec<P> = (0..=60).map(|i| P::new(i as f64 * 0.5, 0.0)).collect();
    let steps = (std::f64::consts::PI * r / 0.2).ceil() as usize;
    for i in 1..=steps {
        let a = std::f64::consts::PI * i as f64 / steps as f64;
        pts.push(P::new(30.0 + r * a.sin(), r - r * a.cos()));
    }
    for i in 1..=60 {
        pts.push(P::new(30.0 - i as f64 * 0.5, 2.0 * r));
    }
    ReferencePath::from_points(&pts).unwrap()
}

fn check_horizon(out: &MpcOutput, v_now: f64, veh: &VehicleParams, dt: f64) {
    let mut prev = v_now.clamp(0.0, veh.max_speed);
    for &v in &out.speeds {
        assert!((0.0..=veh.max_speed).contains(&v), "speed {v}");
        let dv = v - prev;
        assert!(dv <= veh.max_accel * dt + TOL, "accel step {dv}");
        assert!(dv >= -veh.max_decel * dt - TOL, "decel step {dv}");
        prev = v;
    }
}

#[test]
fn accelerates_within_limits_to_vmax_and_reports_median_time() {
    let (mut mpc, veh) = mpc();
    let path = straight(300.0);
    let (mut s, mut v) = (0.0, 0.0);
    let mut times = Vec::new();
    let mut iters = Vec::new();
    for _ in 0..200 {
        let out = mpc.solve(&path, s, v, f64::INFINITY);
        assert_eq!(out.status, MpcStatus::Solved);
        assert_eq!(out.speeds.len(), 20);
        check_horizon(&out, v, &veh, 0.1);
        assert!(out.speed_cmd - v <= veh.max_accel * 0.1 + TOL);
        times.push(out.solve_time_s);
        iters.push(out.iterations);
        s += out.speed_cmd * 0.1;
        v = out.speed_cmd;
    }
    assert!((v - veh.max_speed).abs() < 0.05, "final speed {v}");
    times.sort_by(f64::total_cmp);
    println!(
        "MPC median solve time over {} solves: {:.1} µs (max {:.1} µs), iterations {}..={}",
        times.len(),
        times[times.len() / 2] * 1e6,
        times[times.len() - 1] * 1e6,
        iters.iter().min().unwrap_or(&0),
        iters.iter().max().unwrap_or(&0)
    );
    assert_eq!(mpc.failures(), 0);
    assert_eq!(mpc.solves(), 200);
}

#[test]
fn slower_in_tight_curve_than_on_straight() {
    let (mut mpc, veh) = mpc();
    let path = straight_arc(5.0);
    // cruising on the straight, far from the curve
    let straight_v = mpc.solve(&path, 5.0, veh.max_speed, f64::INFINITY);
    assert!(straight_v.speed_cmd > veh.max_speed - 0.05);
    // inside the arc
    let arc_s = 30.0 + std::f64::consts::FRAC_PI_2 * 5.0;
    let curve_v = mpc.solve(&path, arc_s, veh.max_speed, f64::INFINITY);
    check_horizon(&curve_v, veh.max_speed, &veh, 0.1);
    let mean_curve: f64 = curve_v.speeds.iter().sum::<f64>() / 20.0;
    assert!(mean_curve < straight_v.speed_cmd - 0.5, "{mean_curve}");
    // approaching: the plan slows before the arc
    let before = mpc.solve(&path, 27.0, veh.max_speed, f64::INFINITY);
    assert!(
        before.speeds[19] < veh.max_speed - 0.5,
        "{:?}",
        before.speeds
    );
    // and a closed-loop run spends the arc slower than the straight
    let (mut s, mut v) = (0.0, 0.0);
    let mut arc_max: f64 = 0.0;
    for _ in 0..400 {
        let out = mpc.solve(&path, s, v, f64::INFINITY);
        assert!(out.status.is_solved());
        s += out.speed_cmd * 0.1;
        v = out.speed_cmd;
        if s > 31.0 && s < 30.0 + std::f64::consts::PI * 5.0 - 1.0 {
            arc_max = arc_max.max(v);
        }
    }
    println!(
        "R = 5 m arc: planned mean {mean_curve:.2} m/s, closed-loop max {arc_max:.2} m/s (v_max {:.2})",
        veh.max_speed
    );
    assert!(
        arc_max > 0.0 && arc_max < veh.max_speed - 1.0,
        "arc max {arc_max}"
    );
    // the speed profile's lateral limit: √(a_lat·R) = √(2·5) m/s on the arc, not a crawl
    let lateral = (2.0f64 * 5.0).sqrt();
    assert!(
        arc_max <= lateral + 0.05 && arc_max > lateral - 0.3,
        "arc max {arc_max} vs {lateral}"
    );
}

#[test]
fn stops_at_stop_point() {
    let (mut mpc, veh) = mpc();
    let path = straight(100.0);
    let s_stop = 25.0;
    let (mut s, mut v) = (0.0, 0.0);
    for _ in 0..300 {
        let out = mpc.solve(&path, s, v, s_stop);
        assert!(out.status.is_solved(), "{:?}", out.status);
        check_horizon(&out, v, &veh, 0.1);
        assert!(out.stop_slack < 1e-4, "slack {}", out.stop_slack);
        s += out.speed_cmd * 0.1;
        v = out.speed_cmd;
        assert!(s <= s_stop + 1e-3, "passed the stop point: {s}");
    }
    assert!(v < 1e-3, "final speed {v}");
    assert!(s > s_stop - 0.05, "stopped short at {s}");
}

#[test]
fn too_close_to_stop_stays_feasible_and_brakes_hard() {
    let (mut mpc, veh) = mpc();
    let path = straight(100.0);
    // at v_max, 0.5 m before the stop: cannot stop in time, must brake at max decel
    let out = mpc.solve(&path, 10.0, veh.max_speed, 10.5);
    assert!(out.status.is_solved(), "{:?}", out.status);
    check_horizon(&out, veh.max_speed, &veh, 0.1);
    assert!((out.speed_cmd - (veh.max_speed - veh.max_decel * 0.1)).abs() < 1e-3);
    assert!(out.stop_slack > 0.0);
    // already past the stop, and over-speed input: still feasible
    let out = mpc.solve(&path, 12.0, 2.0 * veh.max_speed, 10.5);
    assert!(out.status.is_solved(), "{:?}", out.status);
    assert!(out.speed_cmd < veh.max_speed);
}

#[test]
fn degenerate_input_falls_back_to_braking() {
    let (mut mpc, veh) = mpc();
    let path = straight(50.0);
    let out = mpc.solve(&path, 0.0, f64::NAN, f64::INFINITY);
    assert_eq!(
        out.status,
        MpcStatus::Fallback(FallbackReason::NonFiniteInput)
    );
    assert_eq!(out.speed_cmd, 0.0);
    let out = mpc.solve(&path, f64::NAN, 3.0, 10.0);
    assert!(matches!(out.status, MpcStatus::Fallback(_)));
    assert!((out.speed_cmd - (3.0 - veh.max_decel * 0.1)).abs() < 1e-12);
    let out = mpc.solve(&path, 0.0, 1.0, f64::NAN);
    assert!(matches!(out.status, MpcStatus::Fallback(_)));
    assert!(out.speeds.iter().all(|v| (0.0..=1.0).contains(v)));
    assert_eq!(mpc.failures(), 3);
    // and it recovers on the next good input
    let out = mpc.solve(&path, 0.0, 1.0, 40.0);
    assert!(out.status.is_solved());
}

#[test]
fn bad_config_is_an_error() {
    let veh = VehicleParams::default();
    let cfg = TrackerConfig {
        control_horizon: 30,
        ..TrackerConfig::default()
    };
    assert!(Mpc::new(&cfg, &veh, 0.1).is_err());
    assert!(Mpc::new(&TrackerConfig::default(), &veh, 0.0).is_err());
    let cfg = TrackerConfig {
        w_speed: f64::NAN,
        ..TrackerConfig::default()
    };
    assert!(Mpc::new(&cfg, &veh, 0.1).is_err());
}
