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

/// A relative error over binned profiles, with what it was computed on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinnedError {
    /// The relative L2 error (-).
    pub value: f64,
    /// Number of bins used.
    pub bins: usize,
    /// Bins inside the window skipped because z or the value was not finite.
    pub skipped: usize,
    /// Lower window bound (m), exclusive.
    pub lo: f64,
    /// Upper window bound (m), exclusive.
    pub hi: f64,
}

/// Relative L2 error of binned `values` at bin centres `z` (m) against
/// `reference(z)`, over the bins with `lo < z < hi` (both exclusive).
///
/// Bins with a non-finite z or value are skipped (counted in
/// [`BinnedError::skipped`] when their z is in the window); a non-finite
/// reference value is an error. Errors when no bin is usable or the reference
/// is zero on all used bins.
pub fn binned_relative_l2(
    z: &[f64],
    values: &[f64],
    reference: &dyn Fn(f64) -> f64,
    lo: f64,
    hi: f64,
) -> Result<BinnedError, MetricError> {
    check_len("values (vs z)", values.len(), z.len())?;
    let mut a = Vec::new();
    let mut b = Vec::new();
    let mut skipped = 0;
    for (&zi, &vi) in z.iter().zip(values) {
        if !zi.is_finite() {
            skipped += 1;
            continue;
        }
        if !(zi > lo && zi < hi) {
            continue;
        }
        if !vi.is_finite() {
            skipped += 1;
            continue;
        }
        a.push(vi);
        b.push(reference(zi));
    }
    if a.is_empty() {
        return Err(MetricError::NoBins { lo, hi, skipped });
    }
    check_finite("reference", &b)?;
    let value = relative_l2(&a, &b)?;
    Ok(BinnedError {
        value,
        bins: a.len(),
        skipped,
        lo,
        hi,
    })
}

/// E_u, eq (4.1): SPH velocity `u_sph` (m/s) at bin centres `z` (m) against
/// the 1-D reference `u_ref(z)` (m/s), over bins with 0 < z < H − 2h.
///
/// * `surface_band` — H − 2h (m), [`physics::Case::surface_band`].
pub fn e_u(
    z: &[f64],
    u_sph: &[f64],
    u_ref: &dyn Fn(f64) -> f64,
    surface_band: f64,
) -> Result<BinnedError, MetricError> {
    binned_relative_l2(z, u_sph, u_ref, 0.0, surface_band)
}

/// Pointwise relative deviation (u_sph − u_ref)/u_ref (signed, -) of each
/// bin with `lo < z < hi` whose z and SPH value are finite, as (z, deviation)
/// pairs in input order; the one definition behind [`column_deviation`] and
/// the deviation figure. A non-finite or zero reference value is an error.
pub fn relative_deviation(
    z: &[f64],
    u_sph: &[f64],
    u_ref: &dyn Fn(f64) -> f64,
    lo: f64,
    hi: f64,
) -> Result<Vec<(f64, f64)>, MetricError> {
    check_len("values (vs z)", u_sph.len(), z.len())?;
    let mut out = Vec::new();
    for (index, (&zi, &ui)) in z.iter().zip(u_sph).enumerate() {
        if !(zi.is_finite() && zi > lo && zi < hi && ui.is_finite()) {
            continue;
        }
        let r = u_ref(zi);
        if !r.is_finite() {
            return Err(MetricError::NonFinite {
                what: "reference",
                index,
                value: r,
            });
        }
        if r == 0.0 {
            return Err(MetricError::ZeroReference {
                what: "velocity at a bin",
            });
        }
        out.push((zi, (ui - r) / r));
    }
    Ok(out)
}

/// The whole-column velocity metrics (docs/validation.md §1, "Whole-column
/// metrics"): the band metric [`e_u`] leaves out the surface layer
/// H − 2h < z < H, where the velocity is largest; these cover it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnDeviation {
    /// E_u over the whole water column 0 < z < H (relative L2, -), with its
    /// bins.
    pub e_u: BinnedError,
    /// Largest |u_sph − u_ref| / u_ref over those bins (-).
    pub max: f64,
    /// Height of the bin where it occurs (m).
    pub max_z: f64,
    /// (u_sph − u_ref)/u_ref of the topmost of those bins (signed, -).
    pub surface: f64,
    /// Height of that topmost bin (m).
    pub surface_z: f64,
}

/// Whole-column metrics of the SPH velocity `u_sph` (m/s) at bin heights
/// `z` (m) against `u_ref(z)` (m/s), over the bins with 0 < z < `depth` (H):
/// E_u over those bins, the largest pointwise relative deviation and where
/// it is, and the signed deviation of the topmost bin below H. Bins with a
/// non-finite z or value (empty bins) and bins at or above H are left out.
/// Errors as [`binned_relative_l2`] and [`relative_deviation`].
pub fn column_deviation(
    z: &[f64],
    u_sph: &[f64],
    u_ref: &dyn Fn(f64) -> f64,
    depth: f64,
) -> Result<ColumnDeviation, MetricError> {
    let e_u = binned_relative_l2(z, u_sph, u_ref, 0.0, depth)?;
    let dev = relative_deviation(z, u_sph, u_ref, 0.0, depth)?;
    // binned_relative_l2 found at least one bin, and the same bins pass here
    let (max_z, max) = dev
        .iter()
        .map(|&(z, d)| (z, d.abs()))
        .fold((f64::NAN, -1.0), |m, x| if x.1 > m.1 { x } else { m });
    let (surface_z, surface) =
        dev.iter().copied().fold(
            (f64::NEG_INFINITY, f64::NAN),
            |m, x| {
                if x.0 > m.0 {
                    x
                } else {
                    m
                }
            },
        );
    Ok(ColumnDeviation {
        e_u,
        max,
        max_z,
        surface,
        surface_z,
    })
}

/// E_τ, eq (4.2): SPH shear stress `tau_sph` (Pa) at bin centres `z` (m)
/// against the linear law `tau_lin(z)` (Pa), over bins above the drag zone and
/// below the surface layer, `drag_top < z < H − 2h`.
///
/// * `drag_top` — z_b + R_k (m), [`physics::Case::drag_top`];
/// * `surface_band` — H − 2h (m), [`physics::Case::surface_band`].
///
/// Use it for the total stress and for the modelled turbulent stress
/// separately (docs/validation.md §1).
pub fn e_tau(
    z: &[f64],
    tau_sph: &[f64],
    tau_lin: &dyn Fn(f64) -> f64,
    drag_top: f64,
    surface_band: f64,
) -> Result<BinnedError, MetricError> {
    binned_relative_l2(z, tau_sph, tau_lin, drag_top, surface_band)
}

/// Piecewise-linear interpolant of nodal values, e.g. the 1-D profile, for
/// use as the reference of [`e_u`] / [`binned_relative_l2`].
#[derive(Debug, Clone, PartialEq)]
pub struct Interpolator {
    z: Vec<f64>,
    v: Vec<f64>,
}

impl Interpolator {
    /// From nodes `z` (m, strictly increasing, finite) and values `v`
    /// (finite); at least two nodes.
    pub fn new(z: &[f64], v: &[f64]) -> Result<Interpolator, MetricError> {
        check_len("values (vs z)", v.len(), z.len())?;
        if z.len() < 2 {
            return Err(MetricError::Empty {
                what: "interpolation needs at least two nodes",
            });
        }
        check_finite("z", z)?;
        check_finite("values", v)?;
        if let Some(i) = z.windows(2).position(|w| w[1] <= w[0]) {
            return Err(MetricError::NotPositive {
                what: "z spacing (z must increase)",
                index: i,
                value: z[i + 1] - z[i],
            });
        }
        Ok(Interpolator {
            z: z.to_vec(),
            v: v.to_vec(),
        })
    }

    /// Value at `z`; `None` outside [z_first, z_last] or for a non-finite z.
    pub fn get(&self, z: f64) -> Option<f64> {
        let n = self.z.len();
        if !(z >= self.z[0] && z <= self.z[n - 1]) {
            return None;
        }
        let i = self.z.partition_point(|&zi| zi <= z).clamp(1, n - 1);
        let (z0, z1) = (self.z[i - 1], self.z[i]);
        let t = (z - z0) / (z1 - z0);
        Some(self.v[i - 1] + t * (self.v[i] - self.v[i - 1]))
    }

    /// Value at `z`, NaN outside the nodes (so a binned metric reports a
    /// non-finite reference instead of extrapolating silently).
    pub fn eval(&self, z: f64) -> f64 {
        self.get(z).unwrap_or(f64::NAN)
    }
}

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

/// Least-squares line y = intercept + slope·x.
fn fit_line(x: &[f64], y: &[f64], what: &'static str) -> Result<(f64, f64), MetricError> {
    physics::numeric::fit_line(x, y).ok_or(MetricError::Degenerate { what })
}

/// Observed order of convergence of errors under refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservedOrder {
    /// Least-squares slope p of ln E against ln d_p (-), eq (4.3).
    pub order: f64,
    /// Fitted constant C of E ≈ C d_p^p (units of E / m^p).
    pub constant: f64,
    /// Order between successive resolutions, in input order
    /// (`pairwise[i]` from points i and i + 1; entries whose two d_p are equal
    /// are omitted).
    pub pairwise: Vec<f64>,
}

/// Observed order, eq (4.3), of errors `err` at spacings `dp` (m).
///
/// Errors when fewer than two points, lengths differ, or a value is not
/// finite and positive. For `err = C dp²` it returns order 2.
pub fn observed_order(dp: &[f64], err: &[f64]) -> Result<ObservedOrder, MetricError> {
    check_len("err (vs dp)", err.len(), dp.len())?;
    if dp.len() < 2 {
        return Err(MetricError::Empty {
            what: "observed order needs at least two resolutions",
        });
    }
    check_finite("dp", dp)?;
    check_finite("err", err)?;
    for (what, v) in [("dp", dp), ("err", err)] {
        if let Some(index) = v.iter().position(|&x| x <= 0.0) {
            return Err(MetricError::NotPositive {
                what,
                index,
                value: v[index],
            });
        }
    }
    let lx: Vec<f64> = dp.iter().map(|x| x.ln()).collect();
    let ly: Vec<f64> = err.iter().map(|x| x.ln()).collect();
    let (order, intercept) = fit_line(&lx, &ly, "observed order (all dp equal)")?;
    let pairwise = lx
        .windows(2)
        .zip(ly.windows(2))
        .filter(|(x, _)| x[0] != x[1])
        .map(|(x, y)| (y[0] - y[1]) / (x[0] - x[1]))
        .collect();
    Ok(ObservedOrder {
        order,
        constant: intercept.exp(),
        pairwise,
    })
}

/// True when every error is finite and strictly smaller than the one before
/// it — errors listed in refinement order (coarsest first). A single finite
/// error is trivially decreasing; an empty slice is not.
pub fn decreasing(err: &[f64]) -> bool {
    !err.is_empty() && err.iter().all(|e| e.is_finite()) && err.windows(2).all(|w| w[1] < w[0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn relative_l2_hand_values() {
        // b = (3, 4): ‖b‖ = 5; a − b = (3, 4) → 1; a − b = (0, 0.5) → 0.1.
        let e = relative_l2(&[6.0, 8.0], &[3.0, 4.0]).unwrap();
        assert_abs_diff_eq!(e, 1.0, epsilon = 1e-15);
        let e = relative_l2(&[3.0, 4.5], &[3.0, 4.0]).unwrap();
        assert_abs_diff_eq!(e, 0.1, epsilon = 1e-15);
        assert_eq!(relative_l2(&[1.0, 2.0], &[1.0, 2.0]).unwrap(), 0.0);
        // tiny and huge magnitudes do not under/overflow
        let e = relative_l2(&[2e-200], &[1e-200]).unwrap();
        assert_abs_diff_eq!(e, 1.0, epsilon = 1e-12);
        let e = relative_l2(&[2e200], &[1e200]).unwrap();
        assert_abs_diff_eq!(e, 1.0, epsilon = 1e-12);
    }

    #[test]
    fn relative_l2_errors_never_nan() {
        assert!(matches!(
            relative_l2(&[], &[]),
            Err(MetricError::Empty { .. })
        ));
        assert!(matches!(
            relative_l2(&[1.0, 1.0], &[0.0, 0.0]),
            Err(MetricError::ZeroReference { .. })
        ));
        assert!(matches!(
            relative_l2(&[1.0], &[1.0, 2.0]),
            Err(MetricError::LengthMismatch { .. })
        ));
        assert!(matches!(
            relative_l2(&[1.0, f64::NAN], &[1.0, 2.0]),
            Err(MetricError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            relative_l2(&[1.0, 2.0], &[1.0, f64::INFINITY]),
            Err(MetricError::NonFinite { .. })
        ));
    }

    #[test]
    fn e_u_window_and_skips() {
        // H = 0.05, h = 0.005 → window 0 < z < 0.04.
        let z = [-0.004, 0.0, 0.01, 0.02, 0.03, 0.035, 0.04, 0.045];
        let u_ref = |z: f64| 10.0 * z;
        // in window: 0.01, 0.02, 0.03, 0.035 (0.035 is NaN: empty bin, skipped)
        let u = [99.0, 99.0, 0.11, 0.2, 0.3, f64::NAN, 99.0, 99.0];
        let e = e_u(&z, &u, &u_ref, 0.05 - 2.0 * 0.005).unwrap();
        assert_eq!(e.bins, 3);
        assert_eq!(e.skipped, 1);
        // ‖(0.01, 0, 0)‖ / ‖(0.1, 0.2, 0.3)‖ = 0.01 / sqrt(0.14)
        assert_abs_diff_eq!(e.value, 0.01 / 0.14f64.sqrt(), epsilon = 1e-14);
        assert_eq!((e.lo, e.hi), (0.0, 0.04));
    }

    #[test]
    fn e_tau_window() {
        // drag top 0.004, H = 0.05, h = 0.0026 → 0.004 < z < 0.0448
        let z = [0.001, 0.003, 0.005, 0.025, 0.044, 0.046];
        let lin = |z: f64| 2.0 * (0.05 - z);
        let tau: Vec<f64> = z.iter().map(|&z| lin(z) * 1.1).collect();
        let e = e_tau(&z, &tau, &lin, 0.004, 0.05 - 2.0 * 0.0026).unwrap();
        assert_eq!(e.bins, 3);
        assert_abs_diff_eq!(e.value, 0.1, epsilon = 1e-12);
    }

    #[test]
    fn binned_no_bins_is_error() {
        let r = e_u(&[0.045, 0.049], &[1.0, 1.0], &|_| 1.0, 0.05 - 2.0 * 0.005);
        assert!(matches!(r, Err(MetricError::NoBins { skipped: 0, .. })));
        let r = e_u(
            &[0.01, 0.02],
            &[f64::NAN, f64::NAN],
            &|_| 1.0,
            0.05 - 2.0 * 0.005,
        );
        assert!(matches!(r, Err(MetricError::NoBins { skipped: 2, .. })));
        let r = e_u(&[0.01], &[1.0], &|_| 0.0, 0.05 - 2.0 * 0.005);
        assert!(matches!(r, Err(MetricError::ZeroReference { .. })));
        let r = e_u(&[0.01], &[1.0], &|_| f64::NAN, 0.05 - 2.0 * 0.005);
        assert!(matches!(r, Err(MetricError::NonFinite { .. })));
    }

    #[test]
    fn interpolator_and_e_u_against_nodes() {
        let it = Interpolator::new(&[0.0, 1.0, 3.0], &[0.0, 2.0, 6.0]).unwrap();
        assert_eq!(it.get(0.5), Some(1.0));
        assert_eq!(it.get(2.0), Some(4.0));
        assert_eq!(it.get(3.0), Some(6.0));
        assert_eq!(it.get(0.0), Some(0.0));
        assert_eq!(it.get(3.5), None);
        assert_eq!(it.get(f64::NAN), None);
        assert!(it.eval(-1.0).is_nan());
        assert!(Interpolator::new(&[0.0, 0.0], &[1.0, 2.0]).is_err());
        assert!(Interpolator::new(&[0.0], &[1.0]).is_err());
        assert!(Interpolator::new(&[0.0, 1.0], &[1.0, f64::NAN]).is_err());
        // linear reference is reproduced exactly → E_u = 0
        let it = Interpolator::new(&[-0.01, 0.05], &[0.0, 0.6]).unwrap();
        let z = [0.005, 0.015, 0.025];
        let u: Vec<f64> = z.iter().map(|&z| 10.0 * (z + 0.01)).collect();
        let e = e_u(&z, &u, &|z| it.eval(z), 0.05 - 2.0 * 0.002).unwrap();
        assert_abs_diff_eq!(e.value, 0.0, epsilon = 1e-14);
        // reference outside its nodes is an error, not a silent extrapolation
        let r = e_u(
            &[0.045],
            &[1.0],
            &|z| {
                Interpolator::new(&[0.0, 0.04], &[0.0, 1.0])
                    .unwrap()
                    .eval(z)
            },
            0.05 - 2.0 * 0.001,
        );
        assert!(matches!(r, Err(MetricError::NonFinite { .. })));
    }

    #[test]
    fn column_deviation_hand_values() {
        // H = 0.05, reference u = 10 z. Bins: one below the datum and one
        // above H (both out, their 99 m/s would dominate), one empty (NaN),
        // and deviations +5 %, −8 %, 0, −3 % at 0.01, 0.02, 0.04, 0.048 m.
        let z = [-0.002, 0.01, 0.02, 0.03, 0.04, 0.048, 0.052];
        let u_ref = |z: f64| 10.0 * z;
        let u = [99.0, 0.105, 0.184, f64::NAN, 0.4, 0.4656, 99.0];
        let c = column_deviation(&z, &u, &u_ref, 0.05).unwrap();
        assert_eq!((c.e_u.bins, c.e_u.skipped), (4, 1));
        assert_eq!((c.e_u.lo, c.e_u.hi), (0.0, 0.05));
        // ‖(0.005, −0.016, 0, −0.0144)‖ / ‖(0.1, 0.2, 0.4, 0.48)‖
        let num: f64 = 0.005f64.powi(2) + 0.016f64.powi(2) + 0.0144f64.powi(2);
        let den: f64 = 0.01 + 0.04 + 0.16 + 0.2304;
        assert_abs_diff_eq!(c.e_u.value, (num / den).sqrt(), epsilon = 1e-14);
        assert_abs_diff_eq!(c.max, 0.08, epsilon = 1e-12);
        assert_eq!(c.max_z, 0.02);
        assert_abs_diff_eq!(c.surface, -0.03, epsilon = 1e-12);
        assert_eq!(c.surface_z, 0.048);
        // the band metric (H − 2h = 0.04) sees only the first two bins
        let band = e_u(&z, &u, &u_ref, 0.04).unwrap();
        assert_eq!(band.bins, 2);
        let band_num: f64 = 0.005f64.powi(2) + 0.016f64.powi(2);
        assert_abs_diff_eq!(band.value, (band_num / 0.05).sqrt(), epsilon = 1e-14);
        // an empty top bin: the surface deviation is the next bin down's
        let mut u2 = u;
        u2[5] = f64::NAN;
        let c2 = column_deviation(&z, &u2, &u_ref, 0.05).unwrap();
        assert_eq!((c2.surface_z, c2.surface), (0.04, 0.0));
        assert_eq!(c2.e_u.bins, 3);
        // the largest deviation is located where it is, also at the top
        let mut u3 = u;
        u3[5] = 0.48 * 1.12;
        let c3 = column_deviation(&z, &u3, &u_ref, 0.05).unwrap();
        assert_abs_diff_eq!(c3.max, 0.12, epsilon = 1e-12);
        assert_eq!(c3.max_z, 0.048);
        assert_abs_diff_eq!(c3.surface, 0.12, epsilon = 1e-12);
    }

    #[test]
    fn column_deviation_of_a_uniform_error_and_errors() {
        // u = 1.04 × an analytic (log-like) reference: E_u = max = surface = 4 %
        let u_ref = |z: f64| (1.0 + z / 0.001).ln();
        let z: Vec<f64> = (0..25).map(|k| 0.001 + 0.002 * k as f64).collect();
        let u: Vec<f64> = z.iter().map(|&z| 1.04 * u_ref(z)).collect();
        let c = column_deviation(&z, &u, &u_ref, 0.05).unwrap();
        assert_eq!(c.e_u.bins, 25);
        assert_abs_diff_eq!(c.e_u.value, 0.04, epsilon = 1e-12);
        assert_abs_diff_eq!(c.max, 0.04, epsilon = 1e-12);
        assert_abs_diff_eq!(c.surface, 0.04, epsilon = 1e-12);
        assert_eq!(c.surface_z, z[24]);
        // no bin below H, a zero or non-finite reference: errors, not NaN
        assert!(matches!(
            column_deviation(&[0.06], &[1.0], &u_ref, 0.05),
            Err(MetricError::NoBins { .. })
        ));
        assert!(matches!(
            relative_deviation(&[0.01, 0.02], &[1.0, 1.0], &|z| z - 0.02, 0.0, 0.05),
            Err(MetricError::ZeroReference { .. })
        ));
        assert!(matches!(
            column_deviation(&[0.01], &[1.0], &|_| f64::NAN, 0.05),
            Err(MetricError::NonFinite { .. })
        ));
        assert!(matches!(
            relative_deviation(&[0.01], &[1.0, 2.0], &u_ref, 0.0, 0.05),
            Err(MetricError::LengthMismatch { .. })
        ));
    }

    #[test]
    fn share_of_pressure_pairs() {
        let z = [0.001, 0.01, 0.02, 0.03, 0.049];
        let part = [9.0, 1.0, 1.0, f64::NAN, 9.0];
        let total = [9.0, 4.0, 2.0, 1.0, 9.0];
        let s = share(&z, &part, &total, 0.004, 0.045).unwrap();
        assert_eq!(s.bins, 2);
        assert_abs_diff_eq!(s.value, 2.0 / 6.0, epsilon = 1e-15);
        assert!(share(&z, &part, &[0.0; 5], 0.004, 0.025).is_err());
        assert!(share(&z, &part, &total, 0.1, 0.2).is_err());
    }

    #[test]
    fn observed_order_of_second_order_errors_is_two() {
        let dp = [0.004, 0.002, 0.001];
        let err: Vec<f64> = dp.iter().map(|d| 3.7 * d * d).collect();
        let o = observed_order(&dp, &err).unwrap();
        assert_abs_diff_eq!(o.order, 2.0, epsilon = 1e-12);
        assert_abs_diff_eq!(o.constant, 3.7, epsilon = 1e-9);
        assert_eq!(o.pairwise.len(), 2);
        for p in &o.pairwise {
            assert_abs_diff_eq!(*p, 2.0, epsilon = 1e-12);
        }
    }

    #[test]
    fn observed_order_mixed() {
        // halving with error ratio 2 then 4: pairwise 1 and 2, LSQ slope 1.5
        let o = observed_order(&[4.0, 2.0, 1.0], &[8.0, 4.0, 1.0]).unwrap();
        assert_abs_diff_eq!(o.pairwise[0], 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(o.pairwise[1], 2.0, epsilon = 1e-12);
        assert_abs_diff_eq!(o.order, 1.5, epsilon = 1e-12);
    }

    #[test]
    fn observed_order_errors() {
        assert!(observed_order(&[1.0], &[1.0]).is_err());
        assert!(observed_order(&[1.0, 2.0], &[1.0]).is_err());
        assert!(matches!(
            observed_order(&[1.0, 2.0], &[0.0, 1.0]),
            Err(MetricError::NotPositive { what: "err", .. })
        ));
        assert!(matches!(
            observed_order(&[1.0, 2.0], &[f64::NAN, 1.0]),
            Err(MetricError::NonFinite { .. })
        ));
        assert!(matches!(
            observed_order(&[1.0, 1.0], &[1.0, 2.0]),
            Err(MetricError::Degenerate { .. })
        ));
    }

    #[test]
    fn decreasing_cases() {
        assert!(decreasing(&[0.1, 0.05, 0.02]));
        assert!(!decreasing(&[0.1, 0.12, 0.02]));
        assert!(!decreasing(&[0.1, 0.1]));
        assert!(!decreasing(&[0.1, f64::NAN]));
        assert!(!decreasing(&[]));
        assert!(decreasing(&[0.3]));
    }
}
