//! Spin-up of the k-ε column in physical time (docs/column.md §7).

use super::*;

/// Spin-up of a k-ε column (docs/column.md §7): like [`crate::spinup`]; the
/// start is u = s u_steady, k = s² k_steady, ε = s³ ε_steady for
/// `Start::Scaled(s)` with s > 0, and u = 0 with the seed turbulence
/// s = [`REST_SEED`] for `Start::Rest` (and s = 0).
pub fn spinup_keps(
    case: &Case,
    start: Start,
    opts: SpinupOptions,
    steady: Steady,
    dt: f64,
    t_max: f64,
) -> Result<Spinup, ColumnError> {
    let grid = steady.grid.clone();
    let mut sys = KepsSystem::new(case, &grid)?;
    let n = sys.cells();
    let xs = &steady.state;
    if xs.len() != 3 * n {
        return Err(ColumnError::NonFinite {
            what: "k-epsilon steady state for the spin-up",
            iteration: 0,
        });
    }
    let (su, st) = match start {
        Start::Scaled(s) if s > 0.0 => (s, s),
        _ => (0.0, REST_SEED),
    };
    let mut x = xs.to_vec();
    for i in 0..n {
        x[iu(i)] *= su;
        x[ik(i)] += 2.0 * st.ln();
        x[ie(i)] += 3.0 * st.ln();
    }
    // the wall relation holds at every time level
    x[ie(0)] = sys.ke.wall_dissipation(x[ik(0)].exp(), sys.z_p).ln();
    let qs = steady.summary.q;
    let mut history = vec![HistoryPoint {
        t: 0.0,
        q: sys.discharge(&x),
        u_surface: surface_of_state(&sys, &x),
    }];
    let within = |q: f64| ((q - qs) / qs).abs() <= opts.tolerance;
    let mut rec = unsteady::Recorder::new(x.clone());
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
        for j in 0..x.len() {
            x[j] = if step > 1 {
                2.0 * x_old[j] - x_older[j]
            } else {
                x_old[j]
            };
        }
        newton_iterations += sys.advance(
            &mut x,
            &x_old,
            dt,
            opts.theta,
            case.column.tolerance.max(1e-10),
            0,
        )?;
        let q = sys.discharge(&x);
        if !q.is_finite() || x.iter().any(|v| !v.is_finite()) {
            return Err(ColumnError::NonFinite {
                what: "k-epsilon spin-up",
                iteration: step,
            });
        }
        history.push(HistoryPoint {
            t,
            q,
            u_surface: surface_of_state(&sys, &x),
        });
        done = within(q) && t >= opts.t_min - 1e-12 * dt;
        rec.record(t, &x, done);
        std::mem::swap(&mut x_older, &mut x_old);
        x_old.copy_from_slice(&x);
    }
    Ok(unsteady::assemble(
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
