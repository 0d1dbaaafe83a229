//! Measure: the metrics of one SPH run against the 1-D reference and the
//! linear shear law (docs/validation.md §1), each defined once here —
//! [`measure`] computes them all, [`pressure_share_mid`] and
//! [`nu_numerical_mid`] are also what `roughbed sph` reports.

use std::borrow::Cow;
use std::sync::{Arc, Mutex};

use physics::Case;
use serde::Serialize;

use crate::error::{metric, HarnessError};
use crate::metrics::{self, BinnedError, Interpolator, MetricError};

/// Metrics of one SPH run against the 1-D reference and the linear law.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct RunMetrics {
    /// E_u = ‖u_sph − u_1d‖/‖u_1d‖ over bins with 0 < z < H − 2h.
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub e_u: f64,
    /// E_u over the whole water column: bins with 0 < z < H at their mean
    /// particle height; bins whose mean height is at or above H, and empty
    /// bins, are left out (docs/validation.md §1, "Whole-column metrics").
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub e_u_column: f64,
    /// Largest |u_sph − u_1d| / u_1d over the bins of `e_u_column` (-).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub max_deviation: f64,
    /// Height of the bin of `max_deviation` (m).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub max_deviation_z: f64,
    /// (u_sph − u_1d)/u_1d of the topmost bin of `e_u_column`, the one
    /// nearest the surface (signed, -).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub surface_deviation: f64,
    /// Height of that topmost bin (m).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub surface_deviation_z: f64,
    /// Bins used by `e_u_column`.
    pub bins_column: usize,
    /// E_u against the 1-D *transient* from the same start at the same
    /// time-averaging window (separates "not yet steady" from "wrong").
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub e_u_transient: f64,
    /// E_u against the 1-D transient of the run's *own* closure from the
    /// same start (the start rule of [`crate::run::start_tables`]: s × the
    /// reference's steady profile, for k-ε s × its own steady state) over
    /// the same window:
    /// the verification of the closure's SPH implementation; equal to
    /// `e_u_transient` when the run has the reference's closure
    /// (docs/validation.md §5a).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub e_u_closure: f64,
    /// E_τ of the plane-flux total vs ρgS0(H − z), drag top < z < H − 2h.
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub e_tau_total: f64,
    /// E_τ of the bin-averaged total stress (model + viscous + resolved).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub e_tau_bins: f64,
    /// E_τ of the modelled turbulent stress alone.
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub e_tau_model: f64,
    /// Share of the plane-flux total carried by pressure pairs at mid-depth (-).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub pressure_share_mid: f64,
    /// Mean pressure-pair stress at mid-depth (Pa).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub pressure_stress_mid: f64,
    /// Mean implied numerical viscosity at mid-depth (m²/s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub nu_numerical_mid: f64,
    /// Mean 1-D eddy viscosity at mid-depth (m²/s), for scale.
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub nu_t_mid: f64,
    /// Mean modelled stress at mid-depth (Pa).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub model_stress_mid: f64,
    /// ⟨q⟩ over the averaging window / q_1d (-).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub q_ratio: f64,
    /// Relative discharge trend over the averaging window (-).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub trend: f64,
    /// |trend| below `verify.steadiness`.
    pub steady: bool,
    /// The averaging window was long enough to judge steadiness: at least
    /// `column::min_steadiness_window` and 10 samples (docs/usage.md §2.1).
    pub steadiness_judged: bool,
    /// Bins used by E_u.
    pub bins: usize,
}

/// One finished SPH run with its metrics (also the body of a plan's
/// result file, [`crate::plan::run_index`]).
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct RunResult {
    /// Label.
    pub label: String,
    /// Case used.
    pub case: Case,
    /// Start scale.
    pub start_scale: f64,
    /// Averaging start (s).
    pub average_from: f64,
    /// SPH output.
    pub output: sph::RunOutput,
    /// Metrics.
    pub metrics: RunMetrics,
}

/// The 1-D reference of a case: steady solution and spin-up from the start.
#[derive(Debug, Clone)]
pub struct Reference {
    /// Steady 1-D solution.
    pub steady: column::Steady,
    /// Spin-up from `start_scale` × steady.
    pub spinup: column::Spinup,
    /// Start scale.
    pub start_scale: f64,
    /// Time for the 1-D model to relax to within 1 % in discharge (s).
    pub relaxation_time: f64,
    /// The closure of the reference case.
    pub turbulence: physics::case::Turbulence,
    /// The reference case (to follow its spin-up further, [`Reference::spinup_through`]).
    pub case: Case,
    /// The spin-ups followed further by [`Reference::spinup_through`], by
    /// end time: solved once for every run measured against the reference
    /// that ends at that time.
    followed: Arc<Followed>,
}

/// The spin-ups of [`Reference::spinup_through`] by end time (s).
type Followed = Mutex<Vec<(f64, Arc<column::Spinup>)>>;

impl Reference {
    /// Solve the steady column and the spin-up from `start_scale` × steady,
    /// run for at least `t_min` seconds.
    pub fn new(case: &Case, start_scale: f64, t_min: f64) -> Result<Reference, HarnessError> {
        let spinup = column::spinup(
            case,
            column::Start::Scaled(start_scale),
            column::SpinupOptions {
                tolerance: 0.01,
                t_min,
                ..Default::default()
            },
        )?;
        let relaxation_time = spinup.t_steady;
        // the spin-up's own steady solution: the case's steady state
        let steady = spinup.steady.clone();
        Ok(Reference {
            steady,
            spinup,
            start_scale,
            relaxation_time,
            turbulence: case.turbulence.clone(),
            case: case.clone(),
            followed: Arc::default(),
        })
    }

    /// The reference's spin-up through `t_end` (s): the stored one when it
    /// reaches `t_end`, else the same spin-up (same case, start and
    /// tolerance) run at least to `t_end`. The studies solve the reference
    /// with `t_min` = the case's `sph.t_end` before [`crate::run::Window::after_relaxation`]
    /// moves the window to end at the relaxation time + the window (16.44 s
    /// for a `--quick` case ending at 14 s); past its last snapshot
    /// [`column::Spinup::profile_at`] holds the last profile, so the window
    /// mean would be of a transient frozen for the last 2.44 s
    /// (docs/validation.md §5a).
    pub fn spinup_through(&self, t_end: f64) -> Result<Cow<'_, column::Spinup>, HarnessError> {
        let last = self.spinup.history.last().map_or(0.0, |h| h.t);
        if last >= t_end * (1.0 - 1e-12) {
            return Ok(Cow::Borrowed(&self.spinup));
        }
        let lock = || self.followed.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, s)) = lock().iter().find(|(t, _)| *t == t_end) {
            return Ok(Cow::Owned(column::Spinup::clone(s)));
        }
        let followed = Arc::new(column::spinup(
            &self.case,
            column::Start::Scaled(self.start_scale),
            column::SpinupOptions {
                tolerance: self.spinup.tolerance,
                t_min: t_end,
                ..Default::default()
            },
        )?);
        lock().push((t_end, followed.clone()));
        Ok(Cow::Owned(column::Spinup::clone(&followed)))
    }

    pub(crate) fn interpolator(&self) -> Result<Interpolator, HarnessError> {
        metric(
            "1-D profile",
            Interpolator::new(&self.steady.profile.z, &self.steady.profile.u),
        )
    }
}

/// Mid-depth band used for stress shares: the middle half of the region
/// between the drag-zone top and H − 2h (m).
pub fn mid_band(case: &Case) -> (f64, f64) {
    let lo = case.drag_top();
    let hi = case.surface_band();
    let w = hi - lo;
    (lo + 0.25 * w, lo + 0.75 * w)
}

/// Whether a field carries any finite value.
fn carried(v: &[f64]) -> bool {
    v.iter().any(|x| x.is_finite())
}

fn band_mean(z: &[f64], v: &[f64], lo: f64, hi: f64) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (&zi, &vi) in z.iter().zip(v) {
        if zi > lo && zi < hi && vi.is_finite() {
            s += vi;
            n += 1;
        }
    }
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// Pressure share (mid), docs/validation.md §1: Σ pressure-pair plane
/// stress / Σ plane-flux total over the planes of the [`mid_band`] (-). An
/// error when no plane lies in the band or the total there sums to zero.
pub fn pressure_share_mid(case: &Case, pf: &sph::PlaneFlux) -> Result<f64, MetricError> {
    let (lo, hi) = mid_band(case);
    metrics::share(&pf.z, &pf.pressure, &pf.total, lo, hi).map(|s| s.value)
}

/// ν_num (mid), docs/validation.md §1: mean over the planes of the
/// [`mid_band`] of the numerical viscosity the pressure pairs imply (m²/s);
/// NaN when no plane there has a finite value.
pub fn nu_numerical_mid(case: &Case, pf: &sph::PlaneFlux) -> f64 {
    let (lo, hi) = mid_band(case);
    band_mean(&pf.z, &pf.nu_numerical, lo, hi)
}

/// Mean particle height of each bin (m), the bin centre where a bin is empty.
pub fn sample_heights(p: &sph::BinProfile) -> Vec<f64> {
    p.z.iter()
        .zip(&p.z_mean)
        .map(|(&c, &m)| if m.is_finite() { m } else { c })
        .collect()
}

/// Time samples of [`window_mean`] in the averaging window.
const WINDOW_SAMPLES: usize = 8;

/// The 1-D transient u(z) at heights `zs` (m) averaged over the window
/// [from, to] (s): the mean of [`WINDOW_SAMPLES`] profiles at the midpoints
/// of equal parts of the window (exact for a transient linear in t).
pub fn window_mean(spinup: &column::Spinup, zs: &[f64], from: f64, to: f64) -> Vec<f64> {
    let n = WINDOW_SAMPLES;
    let profiles: Vec<column::Profile> = (0..n)
        .map(|k| spinup.profile_at(from + (k as f64 + 0.5) / n as f64 * (to - from)))
        .collect();
    zs.iter()
        .map(|&z| profiles.iter().map(|p| p.velocity_at(z)).sum::<f64>() / n as f64)
        .collect()
}

/// Metrics of an SPH output (docs/validation.md §1).
pub fn measure(
    case: &Case,
    reference: &Reference,
    out: &sph::RunOutput,
    average_from: f64,
) -> Result<RunMetrics, HarnessError> {
    let surface_band = case.surface_band();
    let drag_top = case.drag_top();
    let u1 = reference.interpolator()?;
    let pr = &out.profile;
    // Compare each bin at the mean height of its particle samples, not at
    // the bin centre: particle rows need not sit at bin centres (3.87 mm
    // rows in 4 mm bins), and in the near-bed shear the offset alone would
    // bias E_u by several per cent.
    let zs = sample_heights(pr);
    let e_u: BinnedError = metric(
        "E_u",
        metrics::e_u(&zs, &pr.u, &|z| u1.eval(z), surface_band),
    )?;
    // The same over the whole column 0 < z < H: the 1-D profile covers
    // z_b..H, so every bin below H has a reference value.
    let column = metric(
        "E_u (whole column)",
        metrics::column_deviation(&zs, &pr.u, &|z| u1.eval(z), case.flow.depth),
    )?;
    // The 1-D transient from the same start, averaged over the same window.
    let t_end = out.stats.t;
    let vs_transient = |spinup: &column::Spinup, what: &'static str| {
        let transient = window_mean(spinup, &zs, average_from, t_end);
        metric(
            what,
            metrics::binned_relative_l2(
                &zs,
                &pr.u,
                &|z| {
                    let i = zs.partition_point(|&x| x < z).min(zs.len() - 1);
                    transient[i]
                },
                0.0,
                surface_band,
            ),
        )
        .map(|e| e.value)
    };
    let through = reference.spinup_through(t_end)?;
    let e_u_transient = vs_transient(&through, "E_u (transient)")?;
    // The run's own closure from the same start profile (the reference's
    // start), when it differs from the reference's: the closure verified
    // against itself; run at least to the end of the SPH run.
    let e_u_closure = if case.turbulence == reference.turbulence {
        e_u_transient
    } else {
        let s = reference.start_scale;
        let opts = column::SpinupOptions {
            tolerance: 0.01,
            t_min: t_end,
            ..Default::default()
        };
        let own = if crate::run::starts_from_own_steady(case, &reference.turbulence) {
            // the start rule: s × its own steady state (`run::start_tables`)
            column::spinup(case, column::Start::Scaled(s), opts)?
        } else {
            let steady = &reference.steady.profile;
            column::spinup_from(case, &|z| s * steady.velocity_at(z), opts)?
        };
        vs_transient(&own, "E_u (own closure, transient)")?
    };
    let lin = |z: f64| case.linear_shear_stress(z);
    let pf = &out.plane_flux;
    // An output without plane flux (another code's snapshots carry no pair
    // forces) or without a stress field (no modelled τ_xz) has those
    // metrics undefined: NaN, never an error (docs/usage.md §3.3).
    let planes = !pf.z.is_empty();
    let e_tau_total = if planes {
        metric(
            "E_tau (plane flux)",
            metrics::e_tau(&pf.z, &pf.total, &lin, drag_top, surface_band),
        )?
        .value
    } else {
        f64::NAN
    };
    let e_tau_bins = if carried(&pr.tau_total) {
        metric(
            "E_tau (bins)",
            metrics::e_tau(&zs, &pr.tau_total, &lin, drag_top, surface_band),
        )?
        .value
    } else {
        f64::NAN
    };
    let e_tau_model = if carried(&pr.tau_model) {
        metric(
            "E_tau (model)",
            metrics::e_tau(&zs, &pr.tau_model, &lin, drag_top, surface_band),
        )?
        .value
    } else {
        f64::NAN
    };
    let (lo, hi) = mid_band(case);
    let pressure_share_mid = if planes {
        metric("pressure share", pressure_share_mid(case, pf))?
    } else {
        f64::NAN
    };
    let sp = &reference.steady.profile;
    Ok(RunMetrics {
        e_u: e_u.value,
        e_u_column: column.e_u.value,
        max_deviation: column.max,
        max_deviation_z: column.max_z,
        surface_deviation: column.surface,
        surface_deviation_z: column.surface_z,
        bins_column: column.e_u.bins,
        e_u_transient,
        e_u_closure,
        e_tau_total,
        e_tau_bins,
        e_tau_model,
        pressure_share_mid,
        pressure_stress_mid: band_mean(&pf.z, &pf.pressure, lo, hi),
        nu_numerical_mid: nu_numerical_mid(case, pf),
        nu_t_mid: band_mean(&sp.z, &sp.nut, lo, hi),
        model_stress_mid: band_mean(&zs, &pr.tau_model, lo, hi),
        q_ratio: out.q_mean / reference.steady.summary.q,
        trend: out.trend,
        steady: out.steady,
        steadiness_judged: {
            let (window, samples) = crate::run::files::averaged_window(case, &out.history);
            samples >= crate::run::files::MIN_WINDOW_SAMPLES
                && window >= column::min_steadiness_window(case, &reference.steady.summary)
        },
        bins: e_u.bins,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference transient over a window that ends after the reference
    /// spin-up stopped (a `--quick` case: spin-up to t_min = sph.t_end =
    /// 14 s, window moved to 12.44–16.44 s) is the spin-up followed to the
    /// window's end, not the last profile held (which is 0.1 % off in the
    /// window mean, docs/validation.md §5a).
    #[test]
    fn the_reference_transient_covers_the_whole_window() {
        let case = Case::paper();
        let quick = case
            .with_overrides(&["sph.particle_spacing=0.004", "sph.t_end=14"])
            .unwrap();
        let reference = Reference::new(&quick, 0.85, quick.sph.t_end).unwrap();
        let w = crate::run::Window::after_relaxation(&quick, &reference);
        let (from, to) = (w.average_from, w.t_end);
        let stored_end = reference.spinup.history.last().unwrap().t;
        assert!(
            stored_end < to - 1.0,
            "stored {stored_end}, window end {to}"
        );
        let full = column::spinup(
            &quick,
            column::Start::Scaled(0.85),
            column::SpinupOptions {
                tolerance: 0.01,
                t_min: to,
                ..Default::default()
            },
        )
        .unwrap();
        let zs: Vec<f64> = (1..12).map(|k| 0.004 * k as f64 - 0.002).collect();
        let want = window_mean(&full, &zs, from, to);
        let got = window_mean(&reference.spinup_through(to).unwrap(), &zs, from, to);
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-12 * w.abs(), "{g} vs {w}");
        }
        // the held profile differs measurably: what the fix removes
        let held = window_mean(&reference.spinup, &zs, from, to);
        let e = metrics::relative_l2(&held, &want).unwrap();
        assert!(e > 3e-4, "held vs followed {e}");
        // a spin-up that already reaches the end is used as it is
        assert!(matches!(
            reference.spinup_through(stored_end).unwrap(),
            Cow::Borrowed(_)
        ));
    }
}
