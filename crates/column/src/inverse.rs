//! Inverse design problems: normal depth for a discharge, slope for a
//! discharge and depth.
//!
//! Entry points: [`normal_depth`], [`slope_for`]. Both bracket the root of
//! ln(q(x)/q_target) (q increases monotonically with the depth and with the
//! slope) by expanding from the case value, then refine it with Brent's
//! method ([`brent`]) to a relative width of 1e−12. Each evaluation is a
//! full steady solve on the case's grid settings.

use physics::Case;

use crate::error::ColumnError;
use crate::steady::{solve_steady, Steady};

/// Brent's method for a root of `f` in [a, b] where f(a), f(b) differ in
/// sign. Stops when the bracket is narrower than `xtol` or f = 0.
pub fn brent<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    xtol: f64,
    max_iter: usize,
) -> Result<f64, E> {
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..max_iter {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b)?;
    }
    Ok(b)
}

pub(crate) fn positive(name: &'static str, v: f64, unit: &str) -> Result<(), ColumnError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ColumnError::InvalidArgument {
            name,
            value: v,
            allowed: format!("must be a finite number > 0 ({unit})"),
        })
    }
}

/// Highest free-surface level (m) the case format admits (`flow.depth`).
pub const MAX_DEPTH: f64 = 1e3;

/// Lowest admissible free-surface level (m): above the bed, the drag-zone
/// top and the mixing-length zero reference.
pub(crate) fn min_depth(case: &Case) -> f64 {
    let floor = case
        .drag_top()
        .max(case.turbulence.zero_reference)
        .max(case.bed.level);
    let scale = case.column_height().abs().max(1e-6);
    floor + 1e-6 * scale
}

/// Normal depth: the free-surface level H (m) at which the case carries
/// the discharge `q` (m²/s), with the steady solution there.
pub fn normal_depth(case: &Case, q: f64) -> Result<(f64, Steady), ColumnError> {
    positive("discharge", q, "m^2/s")?;
    let mut c = case.clone();
    let mut eval = |h: f64| -> Result<f64, ColumnError> {
        c.flow.depth = h;
        Ok((solve_steady(&c)?.summary.q / q).ln())
    };
    let h_min = min_depth(case);
    let h_max = MAX_DEPTH;
    let mut hi = case.flow.depth.max(h_min * 1.0001 + 1e-9);
    let mut f_hi = eval(hi)?;
    let (lo, f_lo);
    if f_hi < 0.0 {
        // deepen until the discharge is exceeded
        let mut prev;
        loop {
            if hi >= h_max {
                return Err(ColumnError::NoRoot {
                    what: "normal depth",
                    bracket: (h_min, h_max),
                    detail: format!(
                        "even flow.depth = {h_max} m (the allowed maximum) carries only q = {:.6e} \
                         m^2/s < {q:.6e} m^2/s",
                        q * f_hi.exp()
                    ),
                });
            }
            prev = (hi, f_hi);
            hi = (case.bed.level + 2.0 * (hi - case.bed.level)).min(h_max);
            f_hi = eval(hi)?;
            if f_hi >= 0.0 {
                break;
            }
        }
        lo = prev.0;
        f_lo = prev.1;
    } else {
        let f_min = eval(h_min)?;
        if f_min > 0.0 {
            return Err(ColumnError::NoRoot {
                what: "normal depth",
                bracket: (h_min, hi),
                detail: format!(
                    "the shallowest admissible depth H = {h_min:.6e} m (just above the drag zone \
                     and z_m) already carries q = {:.6e} m^2/s > {q:.6e} m^2/s",
                    q * f_min.exp()
                ),
            });
        }
        lo = h_min;
        f_lo = f_min;
    }
    let xtol = 1e-12 * (hi - case.bed.level);
    let h = brent(&mut eval, lo, hi, f_lo, f_hi, xtol, 200)?;
    c.flow.depth = h;
    let s = solve_steady(&c)?;
    Ok((h, s))
}

/// Slope S0 (-) at which the case with free-surface level `depth` (m)
/// carries the discharge `q` (m²/s), with the steady solution there.
pub fn slope_for(case: &Case, q: f64, depth: f64) -> Result<(f64, Steady), ColumnError> {
    positive("discharge", q, "m^2/s")?;
    positive("depth", depth, "m")?;
    let h_min = min_depth(case);
    if depth < h_min || depth > 1e3 {
        return Err(ColumnError::InvalidArgument {
            name: "depth",
            value: depth,
            allowed: format!(
                "allowed {h_min:.6e} <= depth <= 1000 m (above the drag zone top z_b + R_k and \
                 turbulence.zero_reference)"
            ),
        });
    }
    let mut c = case.clone();
    c.flow.depth = depth;
    // q grows monotonically with S0; search in x = ln S0
    let mut eval = |x: f64| -> Result<f64, ColumnError> {
        c.flow.slope = x.exp();
        Ok((solve_steady(&c)?.summary.q / q).ln())
    };
    let (x_min, x_max) = (1e-12f64.ln(), 0.1f64.ln());
    let x0 = case.flow.slope.clamp(1e-12, 0.1).ln();
    let f0 = eval(x0)?;
    let step = 4f64.ln();
    let (mut a, mut fa, mut b, mut fb) = (x0, f0, x0, f0);
    if f0 < 0.0 {
        while fb < 0.0 {
            if b >= x_max {
                return Err(ColumnError::NoRoot {
                    what: "slope",
                    bracket: (x_min.exp(), x_max.exp()),
                    detail: format!(
                        "even flow.slope = 0.1 (the allowed maximum) carries only q = {:.6e} \
                         m^2/s < {q:.6e} m^2/s at depth {depth} m",
                        q * fb.exp()
                    ),
                });
            }
            a = b;
            fa = fb;
            b = (b + step).min(x_max);
            fb = eval(b)?;
        }
    } else {
        while fa > 0.0 {
            if a <= x_min {
                return Err(ColumnError::NoRoot {
                    what: "slope",
                    bracket: (x_min.exp(), x_max.exp()),
                    detail: format!(
                        "even flow.slope = 1e-12 carries q = {:.6e} m^2/s > {q:.6e} m^2/s",
                        q * fa.exp()
                    ),
                });
            }
            b = a;
            fb = fa;
            a = (a - step).max(x_min);
            fa = eval(a)?;
        }
    }
    let x = brent(&mut eval, a, b, fa, fb, 1e-12, 200)?;
    c.flow.slope = x.exp();
    let s = solve_steady(&c)?;
    Ok((x.exp(), s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_cubic_root() {
        let f = |x: f64| -> Result<f64, ()> { Ok(x * x * x - 2.0 * x - 5.0) };
        let r = brent(f, 2.0, 3.0, -1.0, 16.0, 1e-14, 100).unwrap();
        assert!((r - 2.094_551_481_542_326_5).abs() < 1e-12, "{r}");
    }
}
