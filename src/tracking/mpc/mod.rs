//! MPC longitudinal (speed) controller: a convex QP in the horizon speeds and progress
//! states, solved with clarabel every tick. See `docs/tracking.md` for the formulation.
//!
//! Model: along-path progress s_{k+1} = s_k + v_k·dt for k = 0..N−1, with the free speeds
//! u_0..u_{M−1} (control horizon M) and v_k = u_{min(k, M−1)} (held after the control
//! horizon). Reference progress s_ref,k = s_0 + min(v_max·dt·k, max(s_stop − s_0, 0)).
//! Curvature K_k = max |κ| at s_ref,k and s_ref,k+1 (the reference's step interval).
//!
//! Objective (J, minimised):
//! w1·Σ_{k=1..N}(s_k − s_ref,k)² + w2·Σ_{k<N}K_k·v_k² + w3·Σ_{k<N}(v_k − v_max)²
//! + w_smooth·Σ_{i<M}(u_i − u_{i−1})² + ρ1·σ + ρ2·σ², with u_{−1} the current speed.
//!
//! Constraints: 0 ≤ u_i ≤ v_max; −d_max·dt ≤ u_i − u_{i−1} ≤ a_max·dt; s_k ≤ s_stop + σ for
//! k = 1..N; σ ≥ 0. The slack σ has an exact (linear) penalty ρ1 chosen above the largest
//! possible multiplier, so it is zero whenever stopping in time is possible, and the QP is
//! feasible for every finite input.
//!
//! The QP is posed **sparse** (not condensed): the progress offsets d_k = s_k − s_0 are
//! variables, x = [u_0..u_{M−1}, d_1..d_N, σ], tied to the speeds by N equality rows
//! d_{k+1} − d_k − dt·u_{min(k, M−1)} = 0 (d_0 = 0). P is then diagonal except the smoothing
//! band (2M + N entries) and every row of A has at most three entries, so the KKT
//! factorisation does not fill in. Since u ≥ 0 makes d nondecreasing, the stop rows for
//! k < N are implied by the one for k = N and only that one is posed (same feasible set, same
//! optimum, 19 fewer rows at N = 20).

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus, SupportedConeT, ZeroConeT,
};

use crate::path::ReferencePath;
use crate::tracking::params::TrackerConfig;
use crate::vehicle::VehicleParams;

use super::error::TrackingError;

pub mod profile;
use profile::ProfileLimits;

/// Iteration limit of one QP solve.
pub const MAX_ITER: u32 = 100;
/// Wall-time limit of one QP solve [s]. Infinite on purpose: a wall-clock limit would make
/// the commands (and so the trajectory) depend on machine load; the iteration limit bounds
/// the solve instead.
pub const TIME_LIMIT_S: f64 = f64::INFINITY;
/// Quadratic penalty ρ2 on the stop-constraint slack [1/m²].
pub const SLACK_QUADRATIC: f64 = 100.0;

/// Why the MPC fell back to braking.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FallbackReason {
    /// A non-finite current progress, speed or stop point (NaN / ±∞ where not allowed).
    NonFiniteInput,
    /// No reference path was set (reported by the tracker).
    NoPath,
    /// The solver could not be set up (bad problem data or settings).
    Setup,
    /// The solver finished with a status other than `Solved`.
    Solver(SolverStatus),
    /// The solver reported `Solved` but the solution contained non-finite values.
    NonFiniteSolution,
}

impl std::fmt::Display for FallbackReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FallbackReason::NonFiniteInput => write!(f, "non-finite input"),
            FallbackReason::NoPath => write!(f, "no reference path"),
            FallbackReason::Setup => write!(f, "solver setup failed"),
            FallbackReason::Solver(s) => write!(f, "solver status {s:?}"),
            FallbackReason::NonFiniteSolution => write!(f, "non-finite solution"),
        }
    }
}

/// Outcome of one MPC tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MpcStatus {
    /// The QP was solved; the command is its first speed.
    Solved,
    /// The QP was not solved; the command is the brake fallback max(0, v − d_max·dt).
    Fallback(FallbackReason),
}

impl MpcStatus {
    /// Whether the QP was solved.
    pub fn is_solved(&self) -> bool {
        matches!(self, MpcStatus::Solved)
    }
}

/// One MPC solution.
#[derive(Debug, Clone, PartialEq)]
pub struct MpcOutput {
    /// Speed command for this tick, v_0 [m/s].
    pub speed_cmd: f64,
    /// Planned speeds v_0..v_{N−1} over the whole prediction horizon (held after the control
    /// horizon) [m/s]; the braking profile on fallback.
    pub speeds: Vec<f64>,
    /// Solved or why not.
    pub status: MpcStatus,
    /// Wall time of the tick including the QP update [s].
    pub solve_time_s: f64,
    /// Stop-constraint slack σ of the solution (0 when stopping in time is possible) [m].
    pub stop_slack: f64,
    /// Interior-point iterations of the solve (0 when no solve ran).
    pub iterations: u32,
}

/// The MPC speed controller. Holds the QP structure and a clarabel solver reused between
/// ticks (P values, q and b are updated in place; the constraint matrix A never changes).
pub struct Mpc {
    n: usize,
    m: usize,
    dt: f64,
    v_max: f64,
    a_max: f64,
    d_max: f64,
    w1: f64,
    w2: f64,
    w3: f64,
    w_smooth: f64,
    /// The limits of the speed profile.
    limits: ProfileLimits,
    /// Constant part of P's values (upper triangle, CSC order; layout in [`Mpc::p_matrix`]).
    p_base: Vec<f64>,
    /// Σ|entries| of the constant part of the *condensed* speed Hessian's upper triangle
    /// (for the exact-penalty weight ρ1, see [`Mpc::solve`]).
    p_condensed_abs: f64,
    a: CscMatrix<f64>,
    cones: Vec<SupportedConeT<f64>>,
    settings: DefaultSettings<f64>,
    solver: Option<DefaultSolver<f64>>,
    failures: u64,
    solves: u64,
}

impl std::fmt::Debug for Mpc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mpc")
            .field("horizon", &self.n)
            .field("control_horizon", &self.m)
            .field("dt", &self.dt)
            .field("v_max", &self.v_max)
            .field("failures", &self.failures)
            .field("solves", &self.solves)
            .finish_non_exhaustive()
    }
}

/// Position of P's diagonal entry of u_i in the values (CSC order, see [`Mpc::p_matrix`]).
fn p_u_diag(i: usize) -> usize {
    2 * i
}

/// C_{k,i}: how many of the steps j ≤ k use u_i, i.e. d_{k+1} = dt·Σ_i C_{k,i}·u_i.
fn steps_using(k: usize, i: usize, m: usize) -> f64 {
    if i + 1 < m {
        if k >= i { 1.0 } else { 0.0 }
    } else {
        (k + 2).saturating_sub(m) as f64
    }
}

fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), TrackingError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(TrackingError::InvalidMpc {
            name,
            value,
            expected,
        })
    }
}

impl Mpc {
    /// Builds the controller for tick length `dt` [s].
    ///
    /// Errors on a horizon of 0, a control horizon outside 1..=horizon, a non-positive dt,
    /// speed or acceleration limit, or a negative or non-finite weight.
    pub fn new(
        cfg: &TrackerConfig,
        vehicle: &VehicleParams,
        dt: f64,
    ) -> Result<Self, TrackingError> {
        let n = cfg.horizon;
        let m = cfg.control_horizon;
        check("horizon", n as f64, (1..=1000).contains(&n), "in 1..=1000")?;
        check(
            "control_horizon",
            m as f64,
            m >= 1 && m <= n,
            "in 1..=horizon",
        )?;
        check("dt", dt, dt > 0.0, "> 0 s")?;
        check(
            "max_speed",
            vehicle.max_speed,
            vehicle.max_speed > 0.0,
            "> 0 m/s",
        )?;
        check(
            "max_accel",
            vehicle.max_accel,
            vehicle.max_accel > 0.0,
            "> 0 m/s²",
        )?;
        check(
            "max_decel",
            vehicle.max_decel,
            vehicle.max_decel > 0.0,
            "> 0 m/s²",
        )?;
        check("w_position", cfg.w_position, cfg.w_position >= 0.0, ">= 0")?;
        check(
            "w_curvature",
            cfg.w_curvature,
            cfg.w_curvature >= 0.0,
            ">= 0",
        )?;
        check("w_speed", cfg.w_speed, cfg.w_speed >= 0.0, ">= 0")?;
        check("w_smooth", cfg.w_smooth, cfg.w_smooth >= 0.0, ">= 0")?;

        let mi = |k: usize| k.min(m - 1);
        let mut count = vec![0.0; m];
        for k in 0..n {
            count[mi(k)] += 1.0;
        }

        let (w1, w3, ws) = (cfg.w_position, cfg.w_speed, cfg.w_smooth);
        // smoothing DᵀD with u_{−1} fixed: 2 on the diagonal except 1 on the last, −1 off it
        let smooth_diag = |i: usize| 2.0 * ws * if i + 1 < m { 2.0 } else { 1.0 };
        // P values in CSC order: u_0: (0,0); u_i, i ≥ 1: (i−1,i), (i,i); d_k: diagonal; σ
        let mut p_base = Vec::with_capacity(2 * m + n);
        for (i, ni) in count.iter().enumerate() {
            if i > 0 {
                p_base.push(-2.0 * ws);
            }
            p_base.push(2.0 * w3 * ni + smooth_diag(i));
        }
        p_base.extend(std::iter::repeat_n(2.0 * w1, n));
        p_base.push(2.0 * SLACK_QUADRATIC);
        debug_assert_eq!(p_base.len(), 2 * m + n);

        // the condensed Hessian's constant part (2·(w1·dt²·CᵀC + w3·diag(n) + w_smooth·DᵀD))
        // only enters ρ1, which is kept exactly as for the condensed QP
        let mut p_condensed_abs = 0.0;
        for j in 0..m {
            for (i, ni) in count.iter().enumerate().take(j + 1) {
                let ctc: f64 = (0..n)
                    .map(|k| steps_using(k, i, m) * steps_using(k, j, m))
                    .sum();
                let mut v = 2.0 * w1 * dt * dt * ctc;
                if i == j {
                    v += 2.0 * w3 * ni + smooth_diag(i);
                } else if i + 1 == j {
                    v -= 2.0 * ws;
                }
                p_condensed_abs += v.abs();
            }
        }

        // A: N equality rows (ZeroConeT) first, then the inequalities (NonnegativeConeT),
        // rows as documented in docs/tracking.md
        let col_d = |k: usize| m + k - 1; // d_k, k = 1..N
        let col_sigma = m + n;
        let ineq = 4 * m + 2;
        let rows = n + ineq;
        let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
        let mut push = |r: usize, col: usize, v: f64| {
            ii.push(r);
            jj.push(col);
            vv.push(v);
        };
        for k in 0..n {
            // d_{k+1} − d_k − dt·u_{m(k)} = 0
            push(k, col_d(k + 1), 1.0);
            if k > 0 {
                push(k, col_d(k), -1.0);
            }
            push(k, mi(k), -dt);
        }
        for i in 0..m {
            push(n + i, i, 1.0);
            push(n + m + i, i, -1.0);
            push(n + 2 * m + i, i, 1.0);
            push(n + 3 * m + i, i, -1.0);
            if i > 0 {
                push(n + 2 * m + i, i - 1, -1.0);
                push(n + 3 * m + i, i - 1, 1.0);
            }
        }
        // d_N − σ ≤ s_stop − s_0: the stop rows of d_1..d_{N−1} are implied (u ≥ 0 makes d
        // nondecreasing), so they are left out
        push(n + 4 * m, col_d(n), 1.0);
        push(n + 4 * m, col_sigma, -1.0);
        push(n + 4 * m + 1, col_sigma, -1.0);
        let a = CscMatrix::new_from_triplets(rows, m + n + 1, ii, jj, vv);
        let cones = vec![ZeroConeT(n), NonnegativeConeT(ineq)];
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .max_iter(MAX_ITER)
            .time_limit(TIME_LIMIT_S)
            // speeds to 1e-6 m/s are plenty for a 0.1 s actuator tick; clarabel's 1e-8
            // defaults cost about 10 % more interior-point iterations (12.6 → 11.4 on the
            // loop benchmark's path)
            .tol_gap_abs(1e-6)
            .tol_gap_rel(1e-6)
            .tol_feas(1e-6)
            .tol_ktratio(1e-5)
            // the sparse KKT system is well conditioned enough that iterative refinement buys
            // nothing: without it the episode costs ~40 % fewer instructions and the
            // commands are as close to the tight-tolerance optimum (docs/tracking.md)
            .iterative_refinement_enable(false)
            .build()
            .map_err(|_| TrackingError::SolverSettings)?;
        Ok(Self {
            n,
            m,
            dt,
            v_max: vehicle.max_speed,
            a_max: vehicle.max_accel,
            d_max: vehicle.max_decel,
            w1,
            w2: cfg.w_curvature,
            w3,
            w_smooth: ws,
            limits: ProfileLimits {
                v_max: vehicle.max_speed,
                a_lat: cfg.max_lateral_accel,
                steer_rate: vehicle.max_steer_rate,
                wheelbase: vehicle.wheelbase,
                decel: 0.5 * vehicle.max_decel,
                slow_clearance: cfg.slow_clearance,
                slow_speed: cfg.slow_speed,
            },
            p_base,
            p_condensed_abs,
            a,
            cones,
            settings,
            solver: None,
            failures: 0,
            solves: 0,
        })
    }

    /// Prediction horizon N [ticks].
    pub fn horizon(&self) -> usize {
        self.n
    }

    /// Control horizon M [ticks].
    pub fn control_horizon(&self) -> usize {
        self.m
    }

    /// Tick length dt [s].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of ticks that fell back to braking since construction.
    pub fn failures(&self) -> u64 {
        self.failures
    }

    /// Number of ticks (solved or not) since construction.
    pub fn solves(&self) -> u64 {
        self.solves
    }

    fn fallback(
        &mut self,
        v_now: f64,
        reason: FallbackReason,
        t0: Instant,
        iterations: u32,
    ) -> MpcOutput {
        self.failures += 1;
        let v = if v_now.is_finite() {
            v_now.max(0.0)
        } else {
            0.0
        };
        let speeds: Vec<f64> = (0..self.n)
            .map(|k| (v - self.d_max * self.dt * (k + 1) as f64).max(0.0))
            .collect();
        MpcOutput {
            speed_cmd: speeds[0],
            speeds,
            status: MpcStatus::Fallback(reason),
            solve_time_s: t0.elapsed().as_secs_f64(),
            stop_slack: 0.0,
            iterations,
        }
    }

    /// One tick: plans speeds from progress `s_now` [m] and speed `v_now` [m/s] along `path`,
    /// not passing `s_stop` [m] (`f64::INFINITY` for no stop). Never panics: anything other
    /// than a `Solved` QP yields the brake fallback, counted in [`Self::failures`].
    ///
    /// A current speed outside [0, v_max] is clamped into it for the rate constraints (the
    /// QP stays feasible; the command is still rate-limited relative to the clamped speed).
    pub fn solve(
        &mut self,
        path: &ReferencePath,
        s_now: f64,
        v_now: f64,
        s_stop: f64,
    ) -> MpcOutput {
        let t0 = Instant::now();
        self.solves += 1;
        if !s_now.is_finite()
            || !v_now.is_finite()
            || s_stop.is_nan()
            || s_stop == f64::NEG_INFINITY
        {
            return self.fallback(v_now, FallbackReason::NonFiniteInput, t0, 0);
        }
        let (n, m, dt) = (self.n, self.m, self.dt);
        let vmax = self.v_max;
        let v_prev = v_now.clamp(0.0, vmax);
        let gap = s_stop - s_now; // may be +∞
        let cap = gap.max(0.0);
        // the speed profile ahead ([`profile`]): the reference speeds, and the caps of the
        // free speeds, never below what braking from v_prev reaches (the QP stays feasible)
        let ahead = vmax * dt * n as f64 + vmax * vmax / (2.0 * self.limits.decel.max(1e-3));
        let prof = self.limits.profile(path, s_now, ahead);
        // reference offsets e_k = s_ref,k − s_0, k = 0..N, driven at the profile speed
        let mut e = Vec::with_capacity(n + 1);
        let mut v_ref = Vec::with_capacity(n);
        e.push(0.0);
        // and brakeable to a stand at the stop point at the profile's deceleration
        let stop_lim = |x: f64| (2.0 * self.limits.decel * (gap - x).max(0.0)).sqrt();
        for k in 0..n {
            let v = prof.at(s_now + e[k]).min(stop_lim(e[k])).min(vmax);
            v_ref.push(v);
            e.push((e[k] + v * dt).min(cap));
        }
        let mut v_cap = vec![vmax; m];
        for (k, v) in v_ref.iter().enumerate() {
            let i = k.min(m - 1);
            v_cap[i] = v_cap[i].min(*v);
        }
        for (i, c) in v_cap.iter_mut().enumerate() {
            *c = c
                .max(v_prev - self.d_max * dt * (i + 1) as f64)
                .clamp(0.0, vmax);
        }
        // curvature weight per step, summed per free speed
        let mut kw = vec![0.0; m];
        for k in 0..n {
            let ka = path.abs_curvature(s_now + e[k]);
            let kb = path.abs_curvature(s_now + e[k + 1]);
            kw[k.min(m - 1)] += ka.max(kb);
        }
        let mut pv = self.p_base.clone();
        for (i, w) in kw.iter().enumerate() {
            pv[p_u_diag(i)] += 2.0 * self.w2 * w;
        }
        // q = [q_u; q_d; q_σ]
        let mut q = vec![0.0; m + n + 1];
        for (k, v) in v_ref.iter().enumerate() {
            q[k.min(m - 1)] -= 2.0 * self.w3 * v;
        }
        q[0] -= 2.0 * self.w_smooth * v_prev;
        for k in 1..=n {
            q[m + k - 1] = -2.0 * self.w1 * e[k];
        }
        // exact-penalty weight ρ1, above any multiplier of the stop rows: the same bound as
        // for the condensed QP in u alone, 10·(1 + (‖q_c‖₁ + 2·v_max·Σ|P_c|)/dt) with
        // q_c = q_u − 2·w1·dt·Cᵀe and P_c the condensed Hessian's upper triangle (whose
        // curvature part is the nonnegative diagonal 2·w2·kw)
        let mut q_c_abs = 0.0;
        for (i, qi) in q.iter().take(m).enumerate() {
            let ce: f64 = (0..n).map(|k| steps_using(k, i, m) * e[k + 1]).sum();
            q_c_abs += (qi - 2.0 * self.w1 * dt * ce).abs();
        }
        let p_c_abs = self.p_condensed_abs + 2.0 * self.w2 * kw.iter().sum::<f64>();
        let grad_bound = q_c_abs + vmax * p_c_abs * 2.0;
        q[m + n] = 10.0 * (1.0 + grad_bound / dt);

        // b: equality rows 0 (d_0 = 0), then the inequalities
        let mut b = vec![0.0; n + 4 * m + 2];
        {
            let bi = &mut b[n..];
            for i in 0..m {
                bi[i] = v_cap[i];
                bi[m + i] = 0.0;
                bi[2 * m + i] = self.a_max * dt;
                bi[3 * m + i] = self.d_max * dt;
            }
            bi[2 * m] += v_prev;
            bi[3 * m] -= v_prev;
            let reach = vmax * dt * n as f64 + 100.0; // never binding
            bi[4 * m] = gap.min(reach);
            bi[4 * m + 1] = 0.0;
        }

        if !(pv.iter().all(|x| x.is_finite())
            && q.iter().all(|x| x.is_finite())
            && b.iter().all(|x| x.is_finite()))
        {
            return self.fallback(v_now, FallbackReason::NonFiniteInput, t0, 0);
        }

        let updated = match self.solver.as_mut() {
            Some(s) => s.update_P(&pv).is_ok() && s.update_q(&q).is_ok() && s.update_b(&b).is_ok(),
            None => false,
        };
        if !updated {
            let pm = self.p_matrix(pv);
            match DefaultSolver::new(&pm, &q, &self.a, &b, &self.cones, self.settings.clone()) {
                Ok(s) => self.solver = Some(s),
                Err(_) => {
                    self.solver = None;
                    return self.fallback(v_now, FallbackReason::Setup, t0, 0);
                }
            }
        }
        let Some(solver) = self.solver.as_mut() else {
            return self.fallback(v_now, FallbackReason::Setup, t0, 0);
        };
        solver.solve();
        let status = solver.solution.status;
        let iters = solver.solution.iterations;
        if status != SolverStatus::Solved {
            return self.fallback(v_now, FallbackReason::Solver(status), t0, iters);
        }
        let x = &solver.solution.x;
        if x.len() != m + n + 1 || !x.iter().all(|v| v.is_finite()) {
            return self.fallback(v_now, FallbackReason::NonFiniteSolution, t0, iters);
        }
        // Project the solution exactly onto the speed bounds and the rate limits: the
        // interior-point solution meets them only to the solver tolerance (~1e-6 m/s), and
        // the commands must never exceed them.
        let (up, down) = (self.a_max * self.dt, self.d_max * self.dt);
        let mut prev = v_prev;
        let u: Vec<f64> = x[..m]
            .iter()
            .zip(&v_cap)
            .map(|(&v, &c)| {
                let w = v.clamp(prev - down, prev + up).clamp(0.0, c);
                prev = w;
                w
            })
            .collect();
        let stop_slack = x[m + n].max(0.0);
        let speeds: Vec<f64> = (0..n).map(|k| u[k.min(m - 1)]).collect();
        MpcOutput {
            speed_cmd: speeds[0],
            speeds,
            status: MpcStatus::Solved,
            solve_time_s: t0.elapsed().as_secs_f64(),
            stop_slack,
            iterations: iters,
        }
    }

    /// P (upper triangle, CSC) from its values in CSC order: column u_0 holds (0, 0), column
    /// u_i (i ≥ 1) holds (i−1, i) and (i, i) (the smoothing band), the columns of d_1..d_N
    /// and σ only their diagonal.
    fn p_matrix(&self, nzval: Vec<f64>) -> CscMatrix<f64> {
        let (m, n) = (self.m, self.n);
        let dim = m + n + 1;
        let mut colptr = Vec::with_capacity(dim + 1);
        let mut rowval = Vec::with_capacity(nzval.len());
        colptr.push(0);
        for j in 0..dim {
            if j > 0 && j < m {
                rowval.push(j - 1);
            }
            rowval.push(j);
            colptr.push(rowval.len());
        }
        CscMatrix::new(dim, dim, colptr, rowval, nzval)
    }
}

#[cfg(test)]
mod tests;
