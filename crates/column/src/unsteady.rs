//! Unsteady spin-up: the implicit θ-scheme (2.4) with the same Newton
//! machinery as the steady solve.
//!
//! Entry point: [`spinup`]. The run starts from rest or from s × the steady
//! profile, and stops at the first time t ≥ `t_min` at which the discharge
//! is within `tolerance` of the steady discharge (relative). The default
//! time step and time limit are set from the acceleration time scale
//! T = U_column / (g S0) of the steady solution: Δt = T/400, t_max = 40 T.
//! The loop is written once over [`ColumnModel`]: the model of the case's
//! closure ([`crate::model_on`]) gives the start, the θ-step, the discharge
//! and the profiles of its state (the cell velocities for the algebraic
//! closures, u, ln k, ln ε per cell for k-ε).

use physics::Case;
use serde::Serialize;

use crate::error::ColumnError;
use crate::grid::Grid;
pub use crate::model::Start;
use crate::model::{velocity_start_refused, ColumnModel};
use crate::profile::Profile;
use crate::select::{model_on, profile_of_state, takes_velocity_start};
use crate::solution::Steady;
use crate::steady::solve_steady;

/// Settings of a spin-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinupOptions {
    /// Δt (s); None = T/400 with T = U_column/(g S0).
    pub dt: Option<f64>,
    /// θ (-) of the θ-scheme, 0.5..=1 (1 = backward Euler, 0.5 = Crank–Nicolson).
    pub theta: f64,
    /// Relative discharge tolerance that defines "steady" (-).
    pub tolerance: f64,
    /// Time limit (s); None = 40 T. Not reaching steady by then is an error.
    pub t_max: Option<f64>,
    /// Run at least this long (s), e.g. to compare with an SPH run of that length.
    pub t_min: f64,
}

impl Default for SpinupOptions {
    fn default() -> Self {
        SpinupOptions {
            dt: None,
            theta: 1.0,
            tolerance: 0.01,
            t_max: None,
            t_min: 0.0,
        }
    }
}

/// One recorded time level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HistoryPoint {
    /// t (s).
    pub t: f64,
    /// q(t) (m²/s).
    pub q: f64,
    /// u(H, t) (m/s).
    pub u_surface: f64,
}

/// Result of a spin-up.
#[derive(Debug, Clone)]
pub struct Spinup {
    /// q(t), u_surface(t) at every time step (t = 0 first).
    pub history: Vec<HistoryPoint>,
    /// Time (s) after which q stays within the tolerance of the steady q.
    pub t_steady: f64,
    /// The steady solution the run approaches.
    pub steady: Steady,
    /// Δt used (s).
    pub dt: f64,
    /// θ used (-).
    pub theta: f64,
    /// Relative tolerance used (-).
    pub tolerance: f64,
    /// Time steps taken.
    pub steps: usize,
    /// Newton iterations summed over all steps.
    pub newton_iterations: usize,
    case: Case,
    grid: Grid,
    /// (t, model state) at recorded times (every step, thinned by 2
    /// whenever the store exceeds [`SNAPSHOT_BUDGET`] values; the last step
    /// is always kept): the cell velocities, for k-ε u, ln k, ln ε of every
    /// cell.
    snapshots: Vec<(f64, Vec<f64>)>,
}

/// Maximum number of stored cell values of the snapshots (8 Mi values = 64 MiB).
pub const SNAPSHOT_BUDGET: usize = 1 << 23;

impl Spinup {
    /// The profile at time t (s), linear in time between stored snapshots
    /// (clamped to the run).
    pub fn profile_at(&self, t: f64) -> Profile {
        profile_of_state(&self.case, &self.grid, &self.cells_at(t))
    }

    /// u(z, t) (m/s).
    pub fn velocity_at(&self, t: f64, z: f64) -> f64 {
        self.profile_at(t).velocity_at(z)
    }

    fn cells_at(&self, t: f64) -> Vec<f64> {
        let s = &self.snapshots;
        let k = s.partition_point(|x| x.0 <= t);
        if k == 0 {
            return s[0].1.clone();
        }
        if k >= s.len() {
            return s[s.len() - 1].1.clone();
        }
        let (t0, u0) = (&s[k - 1].0, &s[k - 1].1);
        let (t1, u1) = (&s[k].0, &s[k].1);
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        u0.iter().zip(u1).map(|(a, b)| a + w * (b - a)).collect()
    }

    /// CSV of the history: `t_in_s,q_in_m2_per_s,u_surface_in_m_per_s,q_rel`
    /// ([`physics::table`]), with q_rel = q / q_steady.
    pub fn history_csv(&self) -> String {
        let qs = self.steady.summary.q;
        let rows: Vec<HistoryCsvRow> = self
            .history
            .iter()
            .map(|h| HistoryCsvRow {
                t: h.t,
                q: h.q,
                u_surface: h.u_surface,
                q_rel: h.q / qs,
            })
            .collect();
        physics::table::to_csv(&rows)
    }

    /// CSV of the velocity profile at `n` evenly spaced times from 0 to the
    /// end of the run, one column per time: `z_in_m,u_in_m_per_s_at_0.0000_s,
    /// u_in_m_per_s_at_1.3825_s,…` ([`physics::table`]; the time in s, 4
    /// decimals).
    pub fn profiles_csv(&self, n: usize) -> String {
        let t_end = self.history.last().map_or(0.0, |h| h.t);
        let last = n.saturating_sub(1).max(1) as f64;
        let times: Vec<f64> = (0..n).map(|k| t_end * k as f64 / last).collect();
        let profiles: Vec<Profile> = times.iter().map(|&t| self.profile_at(t)).collect();
        let mut header = vec!["z_in_m".to_string()];
        header.extend(times.iter().map(|t| format!("u_in_m_per_s_at_{t:.4}_s")));
        let z = profiles.first().map_or(&[][..], |p| &p.z[..]);
        let rows: Vec<Vec<f64>> = (0..z.len())
            .map(|k| {
                std::iter::once(z[k])
                    .chain(profiles.iter().map(|p| p.u[k]))
                    .collect()
            })
            .collect();
        physics::table::to_csv_columns(&header, &rows)
    }
}

/// One row of [`Spinup::history_csv`].
#[derive(Debug, Default, Serialize)]
struct HistoryCsvRow {
    /// t (s)
    #[serde(rename = "t_in_s", serialize_with = "physics::table::e6")]
    t: f64,
    /// q (m²/s)
    #[serde(rename = "q_in_m2_per_s", serialize_with = "physics::table::e9")]
    q: f64,
    /// u(H) (m/s)
    #[serde(rename = "u_surface_in_m_per_s", serialize_with = "physics::table::e9")]
    u_surface: f64,
    /// q / q_steady (-)
    #[serde(serialize_with = "physics::table::e9")]
    q_rel: f64,
}

/// Spin-up of the case from `start` to the steady state (docs/column.md).
pub fn spinup(case: &Case, start: Start, opts: SpinupOptions) -> Result<Spinup, ColumnError> {
    spinup_with(case, start, None, opts)
}

/// Spin-up of the case from an arbitrary initial profile u0(z) (m/s),
/// taken at the cell centres: e.g. another closure's steady profile, so
/// that two closures can be followed from the same start (docs/column.md).
/// Not for k-ε (its start needs k and ε too).
pub fn spinup_from(
    case: &Case,
    u0: &dyn Fn(f64) -> f64,
    opts: SpinupOptions,
) -> Result<Spinup, ColumnError> {
    if !takes_velocity_start(case) {
        return Err(velocity_start_refused());
    }
    spinup_with(case, Start::Rest, Some(u0), opts)
}

fn spinup_with(
    case: &Case,
    start: Start,
    u0: Option<&dyn Fn(f64) -> f64>,
    opts: SpinupOptions,
) -> Result<Spinup, ColumnError> {
    check(
        "theta",
        opts.theta,
        opts.theta >= 0.5 && opts.theta <= 1.0,
        "allowed 0.5 <= theta <= 1",
    )?;
    check(
        "tolerance",
        opts.tolerance,
        opts.tolerance > 0.0 && opts.tolerance < 1.0,
        "allowed 0 < tolerance < 1",
    )?;
    check(
        "t_min",
        opts.t_min,
        opts.t_min >= 0.0 && opts.t_min.is_finite(),
        "allowed t_min >= 0 (s)",
    )?;
    if let Start::Scaled(s) = start {
        check(
            "scale",
            s,
            s >= 0.0 && s.is_finite() && s <= 100.0,
            "allowed 0 <= scale <= 100",
        )?;
    }
    let steady = solve_steady(case)?;
    let gs = case.flow.gravity * case.flow.slope;
    let time_scale = steady.summary.u_mean_column.abs() / gs;
    let dt = opts.dt.unwrap_or(time_scale / 400.0);
    check("dt", dt, dt > 0.0 && dt.is_finite(), "allowed dt > 0 (s)")?;
    let t_max = opts.t_max.unwrap_or(40.0 * time_scale).max(opts.t_min);
    check(
        "t_max",
        t_max,
        t_max > 0.0 && t_max.is_finite() && t_max / dt <= 1e8,
        "allowed 0 < t_max <= 1e8 dt (s)",
    )?;
    let mut m = model_on(case, steady.grid.clone())?;
    let x = match u0 {
        Some(f) => m.start_from_velocities(m.grid().centres.iter().map(|&z| f(z)).collect())?,
        None => m.start(start, &steady)?,
    };
    run(case, &mut *m, x, steady, opts, dt, t_max)
}

/// The time loop from state `x` at t = 0: a θ-step of Δt = `dt` at a time
/// from the linear extrapolation of the last two levels, until the first
/// t >= `t_min` with q within the tolerance of the steady q, or an error
/// past `t_max`.
fn run(
    case: &Case,
    m: &mut dyn ColumnModel,
    mut x: Vec<f64>,
    steady: Steady,
    opts: SpinupOptions,
    dt: f64,
    t_max: f64,
) -> Result<Spinup, ColumnError> {
    let qs = steady.summary.q;
    let mut history = vec![HistoryPoint {
        t: 0.0,
        q: m.discharge(&x),
        u_surface: m.surface_velocity(&x),
    }];
    let within = |q: f64| ((q - qs) / qs).abs() <= opts.tolerance;
    let mut rec = Recorder::new(x.clone());
    let mut x_old = x.clone();
    let mut x_older = x.clone();
    let mut step = 0usize;
    let mut newton_iterations = 0usize;
    let mut t = 0.0;
    let mut done = within(history[0].q) && opts.t_min <= 0.0;
    while !done {
        if t >= t_max * (1.0 - 1e-12) {
            return Err(ColumnError::NotSteady {
                t,
                q: history.last().map_or(0.0, |h| h.q),
                q_steady: qs,
                tolerance: opts.tolerance,
            });
        }
        step += 1;
        t = step as f64 * dt;
        // linear extrapolation in time as the Newton start
        for j in 0..x.len() {
            x[j] = if step > 1 {
                2.0 * x_old[j] - x_older[j]
            } else {
                x_old[j]
            };
        }
        newton_iterations += m.advance(&mut x, &x_old, dt, opts.theta)?;
        let q = m.discharge(&x);
        m.check_step(&x, q, step)?;
        history.push(HistoryPoint {
            t,
            q,
            u_surface: m.surface_velocity(&x),
        });
        done = within(q) && t >= opts.t_min - 1e-12 * dt;
        rec.record(t, &x, done);
        std::mem::swap(&mut x_older, &mut x_old);
        x_old.copy_from_slice(&x);
    }
    let grid = steady.grid.clone();
    Ok(assemble(
        case,
        grid,
        steady,
        history,
        rec,
        opts,
        dt,
        step,
        newton_iterations,
    ))
}

/// Snapshots of the state at recorded times: every step, thinned by 2
/// whenever the store exceeds [`SNAPSHOT_BUDGET`] values (the last step is
/// always kept).
struct Recorder {
    snapshots: Vec<(f64, Vec<f64>)>,
    stride: usize,
    since: usize,
}

impl Recorder {
    fn new(start: Vec<f64>) -> Recorder {
        Recorder {
            snapshots: vec![(0.0, start)],
            stride: 1,
            since: 0,
        }
    }

    fn record(&mut self, t: f64, state: &[f64], last: bool) {
        self.since += 1;
        if self.since >= self.stride || last {
            self.since = 0;
            self.snapshots.push((t, state.to_vec()));
            if self.snapshots.len() * state.len() > SNAPSHOT_BUDGET {
                let last = self.snapshots.len() - 1;
                let mut k = 0;
                self.snapshots.retain(|_| {
                    let keep = k % 2 == 0 || k == last;
                    k += 1;
                    keep
                });
                self.stride *= 2;
            }
        }
    }
}

/// The [`Spinup`] of a finished run; t_steady is the last entry into the
/// tolerance band.
#[allow(clippy::too_many_arguments)] // the parts of one run
fn assemble(
    case: &Case,
    grid: Grid,
    steady: Steady,
    history: Vec<HistoryPoint>,
    rec: Recorder,
    opts: SpinupOptions,
    dt: f64,
    steps: usize,
    newton_iterations: usize,
) -> Spinup {
    let qs = steady.summary.q;
    let within = |q: f64| ((q - qs) / qs).abs() <= opts.tolerance;
    let mut t_steady = history.last().map_or(0.0, |h| h.t);
    for h in history.iter().rev() {
        if !within(h.q) {
            break;
        }
        t_steady = h.t;
    }
    Spinup {
        history,
        t_steady,
        steady,
        dt,
        theta: opts.theta,
        tolerance: opts.tolerance,
        steps,
        newton_iterations,
        case: case.clone(),
        grid,
        snapshots: rec.snapshots,
    }
}

fn check(name: &'static str, value: f64, ok: bool, allowed: &str) -> Result<(), ColumnError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(ColumnError::InvalidArgument {
            name,
            value,
            allowed: allowed.into(),
        })
    }
}
