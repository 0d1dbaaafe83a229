//! Metrics over binned SPH profiles against a reference function: the
//! relative L2 error over a window (E_u, E_τ, eq 4.1, 4.2), the deviations
//! over the whole column, and the piecewise-linear reference profile.

use super::{check_finite, check_len, relative_l2, MetricError};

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
