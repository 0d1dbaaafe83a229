//! Error norms, observed orders and steadiness of the cross-check (docs/validation.md §1).
//!
//! Entry points:
//! * [`relative_l2`] — ‖a − b‖₂ / ‖b‖₂ of two equal-length slices;
//! * [`e_u`], [`e_tau`] — the harness metrics E_u and E_τ over binned SPH
//!   profiles, built on the general [`binned_relative_l2`];
//! * [`column_deviation`] — E_u over the whole column 0 < z < H, the largest
//!   pointwise deviation and the top bin's, built on [`relative_deviation`];
//! * [`observed_order`], [`decreasing`] — convergence under refinement;
//! * [`share`] — share of one stress component (e.g. the numerical
//!   pressure-pair flux) in the total;
//! * [`Interpolator`] — piecewise-linear 1-D profile as a reference function.
//!
//! ```text
//! E_u = ‖u_sph − u_1d‖₂ / ‖u_1d‖₂   over bins with 0 < z < H − 2h              (4.1)
//! E_u,column: the same over bins with 0 < z < H; max_dev = max |u_sph − u_1d| / u_1d
//! E_τ = ‖τ_sph − τ_lin‖₂ / ‖τ_lin‖₂ over bins with z_b + R_k < z < H − 2h      (4.2)
//! p   = d ln E / d ln d_p  (least squares);  p_i = ln(E_i/E_i+1) / ln(d_i/d_i+1) (4.3)
//! ```
//!
//! No function here returns NaN: empty inputs, zero reference norms and
//! non-finite values are reported as [`MetricError`]s. In the binned metrics a
//! bin whose z or SPH value is not finite (an empty bin) is skipped and counted
//! in [`BinnedError::skipped`].
//!
//! In parts: this file the error type, [`relative_l2`] and [`share`];
//! `profile` the metrics over binned profiles and the reference
//! [`Interpolator`]; `order` the convergence measures.

use thiserror::Error;

/// Why a metric could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MetricError {
    /// Two slices that must pair up element by element have different lengths.
    #[error("length mismatch: {what} has {left} values but {right} were expected")]
    LengthMismatch {
        /// Which input.
        what: &'static str,
        /// Length of the first slice.
        left: usize,
        /// Length of the second slice.
        right: usize,
    },
    /// Nothing to compute on.
    #[error("no data: {what}")]
    Empty {
        /// Which input.
        what: &'static str,
    },
    /// The reference has zero norm (or zero mean), so a relative error is undefined.
    #[error("the reference {what} is zero, so the relative error is undefined")]
    ZeroReference {
        /// Which reference.
        what: &'static str,
    },
    /// A value that must be finite is not.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Index of the offending value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A value that must be positive (for a logarithm) is not.
    #[error("{what}[{index}] = {value} must be positive")]
    NotPositive {
        /// Which input.
        what: &'static str,
        /// Index of the offending value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// No bin lies inside the comparison window.
    #[error("no usable bin in the window {lo} < z < {hi} m ({skipped} non-finite bins skipped)")]
    NoBins {
        /// Lower window bound (m), exclusive.
        lo: f64,
        /// Upper window bound (m), exclusive.
        hi: f64,
        /// Bins in the window skipped because their value was not finite.
        skipped: usize,
    },
    /// The abscissae of a fit are all equal.
    #[error("{what}: all abscissae are equal, the slope is undefined")]
    Degenerate {
        /// Which fit.
        what: &'static str,
    },
}

fn check_len(what: &'static str, left: usize, right: usize) -> Result<(), MetricError> {
    if left == right {
        Ok(())
    } else {
        Err(MetricError::LengthMismatch { what, left, right })
    }
}

fn check_finite(what: &'static str, v: &[f64]) -> Result<(), MetricError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(MetricError::NonFinite {
            what,
            index,
            value: v[index],
        }),
    }
}

/// Relative L2 error ‖a − b‖₂ / ‖b‖₂ of `a` against the reference `b`.
///
/// Errors when the lengths differ, the slices are empty, a value is not
/// finite, or ‖b‖₂ = 0.
///
/// ```
/// let e = verify::metrics::relative_l2(&[1.0, 2.0], &[1.0, 1.0]).unwrap();
/// assert!((e - (0.5f64).sqrt()).abs() < 1e-15);
/// ```
pub fn relative_l2(a: &[f64], b: &[f64]) -> Result<f64, MetricError> {
    check_len("a (vs reference b)", a.len(), b.len())?;
    if b.is_empty() {
        return Err(MetricError::Empty {
            what: "reference b",
        });
    }
    check_finite("a", a)?;
    check_finite("b", b)?;
    // Scale by the largest |b| so squares neither overflow nor underflow.
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if scale == 0.0 {
        return Err(MetricError::ZeroReference { what: "b" });
    }
    let (mut num, mut den) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let d = (x - y) / scale;
        let r = y / scale;
        num += d * d;
        den += r * r;
    }
    let e = (num / den).sqrt();
    if e.is_finite() {
        Ok(e)
    } else {
        // Only reachable when a is ~1e308 larger than b.
        Err(MetricError::NonFinite {
            what: "relative error",
            index: 0,
            value: e,
        })
    }
}

mod order;
mod profile;

pub use order::{decreasing, observed_order, ObservedOrder};
pub use profile::{
    binned_relative_l2, column_deviation, e_tau, e_u, relative_deviation, BinnedError,
    ColumnDeviation, Interpolator,
};

/// Share of one stress component in the total over a window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Share {
    /// Σ part / Σ total over the bins used (-).
    pub value: f64,
    /// Number of bins used.
    pub bins: usize,
}

/// Share of `part` (e.g. the pressure-pair plane flux, Pa) in `total` (Pa)
/// over the bins with `lo < z < hi`: Σ part / Σ total. Bins with a
/// non-finite z, part or total are skipped. Errors when no bin is usable or
/// the total sums to zero.
pub fn share(
    z: &[f64],
    part: &[f64],
    total: &[f64],
    lo: f64,
    hi: f64,
) -> Result<Share, MetricError> {
    check_len("part (vs z)", part.len(), z.len())?;
    check_len("total (vs z)", total.len(), z.len())?;
    let (mut sp, mut st, mut bins, mut skipped) = (0.0, 0.0, 0, 0);
    for ((&zi, &p), &t) in z.iter().zip(part).zip(total) {
        if zi.is_finite() && !(zi > lo && zi < hi) {
            continue;
        }
        if !(zi.is_finite() && p.is_finite() && t.is_finite()) {
            skipped += 1;
            continue;
        }
        sp += p;
        st += t;
        bins += 1;
    }
    if bins == 0 {
        return Err(MetricError::NoBins { lo, hi, skipped });
    }
    if st == 0.0 {
        return Err(MetricError::ZeroReference { what: "total" });
    }
    Ok(Share {
        value: sp / st,
        bins,
    })
}

#[cfg(test)]
mod tests;
