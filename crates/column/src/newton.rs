//! Damped Newton iteration shared by the steady solve and every implicit
//! time step.
//!
//! Each iteration solves (−J) δ = R (see [`crate::system`]) and takes the
//! largest step u + α δ, α = 1, ½, ¼, … that reduces the scaled residual by
//! the Armijo factor (1 − 10⁻⁴ α). It stops when the scaled residual
//! Σ|R_i| / (g S0 H') is at or below max(tolerance, floor), where the
//! floor is the round-off level of the residual at the current iterate
//! ([`System::norm_floor`]): on fine grids the fluxes are differences of
//! nearly equal velocities and the reachable residual grows like N².

use crate::error::ColumnError;
use crate::system::System;

/// Maximum Newton iterations per solve.
pub const MAX_ITERATIONS: usize = 100;

/// A backward-Euler / θ time step: the previous state and its residual.
pub(crate) struct Transient<'a> {
    pub u_old: &'a [f64],
    pub r_old: &'a [f64],
    /// Δt (s).
    pub dt: f64,
    /// θ (-), 1 = backward Euler.
    pub theta: f64,
}

/// Outcome of a converged Newton solve.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonReport {
    /// Newton iterations (factorisations) used.
    pub iterations: usize,
    /// Final scaled residual (-).
    pub residual: f64,
    /// Scaled residual before each iteration and at the end (-).
    pub history: Vec<f64>,
    /// Iterations spent on coarser grids to build the start (0 if none).
    pub coarse_iterations: usize,
}

fn eval(sys: &mut System, u: &[f64], tr: &Option<Transient<'_>>, r: &mut [f64]) {
    match tr {
        None => sys.residual(u, r),
        Some(t) => sys.residual_unsteady(u, t.u_old, t.r_old, t.dt, t.theta, r),
    }
}

/// Solve R(u) = 0 (or the θ-step residual) in place, starting from `u`.
pub(crate) fn solve(
    sys: &mut System,
    u: &mut [f64],
    tr: Option<Transient<'_>>,
    tolerance: f64,
) -> Result<NewtonReport, ColumnError> {
    let n = u.len();
    let mut r = vec![0.0; n];
    let mut d = vec![0.0; n];
    let mut trial = vec![0.0; n];
    let mut rt = vec![0.0; n];
    eval(sys, u, &tr, &mut r);
    let mut res = sys.norm(&r);
    if !res.is_finite() {
        return Err(ColumnError::NonFinite {
            what: "initial residual",
            iteration: 0,
        });
    }
    let (theta, dt) = match &tr {
        None => (1.0, None),
        Some(t) => (t.theta, Some(t.dt)),
    };
    let mut history = vec![res];
    for it in 0..MAX_ITERATIONS {
        // the round-off floor is only worth computing close to convergence
        if res <= tolerance || (res < 1e-6 && res <= sys.norm_floor(u)) {
            return Ok(NewtonReport {
                iterations: it,
                residual: res,
                history,
                coarse_iterations: 0,
            });
        }
        d.copy_from_slice(&r);
        sys.newton_step(u, theta, dt, &mut d, it)?;
        if d.iter().any(|x| !x.is_finite()) {
            return Err(ColumnError::NonFinite {
                what: "Newton step",
                iteration: it,
            });
        }
        let mut alpha = 1.0;
        loop {
            for i in 0..n {
                trial[i] = u[i] + alpha * d[i];
            }
            eval(sys, &trial, &tr, &mut rt);
            let res_t = sys.norm(&rt);
            if res_t.is_finite() && res_t <= (1.0 - 1e-4 * alpha) * res {
                u.copy_from_slice(&trial);
                std::mem::swap(&mut r, &mut rt);
                res = res_t;
                break;
            }
            alpha *= 0.5;
            if alpha < 1e-12 {
                return Err(ColumnError::NotConverged {
                    iterations: it + 1,
                    residual: res,
                    hint: format!(
                        "line search stalled; the tolerance column.tolerance = {tolerance:e} may \
                         be below the round-off level of this grid, try a larger value"
                    ),
                });
            }
        }
        history.push(res);
    }
    if res <= tolerance.max(sys.norm_floor(u)) {
        return Ok(NewtonReport {
            iterations: MAX_ITERATIONS,
            residual: res,
            history,
            coarse_iterations: 0,
        });
    }
    Err(ColumnError::NotConverged {
        iterations: MAX_ITERATIONS,
        residual: res,
        hint: format!(
            "raise column.tolerance = {tolerance:e} or change column.cells / column.stretching"
        ),
    })
}
