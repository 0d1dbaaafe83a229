//! Time averaging in horizontal bins (docs/sph.md §5) and the
//! plane-flux accumulators (docs/sph.md §6).
//!
//! ```text
//! bins k = 0..n_b of width d_p from z_b (the last one ends at H); every
//! sample adds each fluid particle to the bin of its z:
//!   ⟨φ⟩_k = Σ φ_a / N_k                                     (V.1)
//!   τ_Re,k = −⟨ρ⟩_k (⟨uw⟩_k − ⟨u⟩_k ⟨w⟩_k)                   (V.2)
//!   τ_visc,k = ⟨ρ ν0 ∂u/∂z⟩_k,  τ_model,k = ⟨ρ τ_xz/ρ⟩_k     (V.3)
//!   τ_total = τ_model + τ_visc + τ_Re                        (V.4)
//! ```

use serde::{Deserialize, Serialize};

/// Fields of one particle sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sample {
    /// u (m/s).
    pub u: f64,
    /// w (m/s).
    pub w: f64,
    /// ρ (kg/m³).
    pub rho: f64,
    /// P (Pa).
    pub p: f64,
    /// Modelled τ_xz (Pa).
    pub tau_model: f64,
    /// ρ ν0 ∂u/∂z (Pa).
    pub tau_visc: f64,
    /// Drag acceleration (m/s²).
    pub drag: f64,
    /// k (m²/s²) of the k-ε closure, NaN for the others.
    pub k: f64,
    /// ε (m²/s³) of the k-ε closure, NaN for the others.
    pub eps: f64,
    /// The closure's eddy viscosity ν_t (m²/s).
    pub nut: f64,
}

const NF: usize = 15; // n, u, w, uu, ww, uw, rho, p, model, visc, drag, z, k, ε, ν_t

/// Running sums per bin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BinAccumulator {
    /// z_b (m).
    pub z0: f64,
    /// Bin width (m).
    pub width: f64,
    /// H (m).
    pub top: f64,
    /// Per bin: [n, Σu, Σw, Σuu, Σww, Σuw, Σρ, ΣP, Στ_model, Στ_visc, Σdrag,
    /// Σz, Σk, Σε, Σν_t].
    pub sums: Vec<[f64; NF]>,
    /// Time samples taken.
    pub time_samples: u64,
}

impl BinAccumulator {
    /// Bins of `width` from `z0` to `top` (the last one may be narrower).
    pub fn new(z0: f64, top: f64, width: f64) -> BinAccumulator {
        let n = (((top - z0) / width) - 1e-9).ceil().max(1.0) as usize;
        BinAccumulator {
            z0,
            width,
            top,
            sums: vec![[0.0; NF]; n],
            time_samples: 0,
        }
    }

    /// Number of bins.
    pub fn len(&self) -> usize {
        self.sums.len()
    }

    /// No bins?
    pub fn is_empty(&self) -> bool {
        self.sums.is_empty()
    }

    /// Bin index of height z (clamped).
    pub fn bin(&self, z: f64) -> usize {
        (((z - self.z0) / self.width).floor().max(0.0) as usize).min(self.sums.len() - 1)
    }

    /// Bin centre (m).
    pub fn centre(&self, k: usize) -> f64 {
        let lo = self.z0 + k as f64 * self.width;
        let hi = (lo + self.width).min(self.top);
        0.5 * (lo + hi)
    }

    /// Add one particle sample at height z.
    pub fn add(&mut self, z: f64, s: &Sample) {
        let k = self.bin(z);
        let b = &mut self.sums[k];
        b[0] += 1.0;
        b[1] += s.u;
        b[2] += s.w;
        b[3] += s.u * s.u;
        b[4] += s.w * s.w;
        b[5] += s.u * s.w;
        b[6] += s.rho;
        b[7] += s.p;
        b[8] += s.tau_model;
        b[9] += s.tau_visc;
        b[10] += s.drag;
        b[11] += z;
        b[12] += s.k;
        b[13] += s.eps;
        b[14] += s.nut;
    }

    /// The averaged profile (V.1–V.4). Empty bins give NaN.
    pub fn profile(&self) -> BinProfile {
        let n = self.sums.len();
        let mut p = BinProfile {
            z: (0..n).map(|k| self.centre(k)).collect(),
            ..BinProfile::default()
        };
        for b in &self.sums {
            let c = b[0];
            let m = |i: usize| if c > 0.0 { b[i] / c } else { f64::NAN };
            let (u, w, rho) = (m(1), m(2), m(6));
            let re = -rho * (m(5) - u * w);
            p.u.push(u);
            p.w.push(w);
            p.rho.push(rho);
            p.p.push(m(7));
            p.tau_model.push(m(8));
            p.tau_visc.push(m(9));
            p.tau_reynolds.push(re);
            p.tau_total.push(m(8) + m(9) + re);
            p.drag.push(m(10));
            p.u_rms.push((m(3) - u * u).max(0.0).sqrt());
            p.w_rms.push((m(4) - w * w).max(0.0).sqrt());
            p.z_mean.push(m(11));
            p.k.push(m(12));
            p.epsilon.push(m(13));
            p.nut.push(m(14));
            p.samples.push(c as u64);
        }
        p.time_samples = self.time_samples;
        p
    }
}

/// Time-averaged profile in horizontal bins.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BinProfile {
    /// Bin centre z (m).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub z: Vec<f64>,
    /// Mean height of the samples in the bin (m): where the bin averages
    /// sit (rows of the initial lattice need not be centred in the bins).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub z_mean: Vec<f64>,
    /// ⟨u⟩ (m/s).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub u: Vec<f64>,
    /// ⟨w⟩ (m/s).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub w: Vec<f64>,
    /// ⟨ρ⟩ (kg/m³).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub rho: Vec<f64>,
    /// ⟨P⟩ (Pa).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub p: Vec<f64>,
    /// Modelled turbulent stress ⟨τ_xz⟩ (Pa).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub tau_model: Vec<f64>,
    /// Viscous stress ⟨ρ ν0 ∂u/∂z⟩ (Pa).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub tau_visc: Vec<f64>,
    /// Resolved Reynolds stress −ρ⟨u′w′⟩ (Pa).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub tau_reynolds: Vec<f64>,
    /// τ_model + τ_visc + τ_Re (Pa).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub tau_total: Vec<f64>,
    /// Drag acceleration ⟨τ_d/ρ⟩ (m/s²).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub drag: Vec<f64>,
    /// rms of u′ (m/s).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub u_rms: Vec<f64>,
    /// rms of w′ (m/s).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub w_rms: Vec<f64>,
    /// Particle samples per bin (-).
    pub samples: Vec<u64>,
    /// ⟨k⟩ (m²/s²) of the k-ε closure; NaN for the other closures.
    #[serde(default, deserialize_with = "physics::json::nan_vec")]
    pub k: Vec<f64>,
    /// ⟨ε⟩ (m²/s³) of the k-ε closure; NaN for the other closures.
    #[serde(default, deserialize_with = "physics::json::nan_vec")]
    pub epsilon: Vec<f64>,
    /// ⟨ν_t⟩ (m²/s): the closure's eddy viscosity per particle
    /// (l² |∂u/∂z| mixing length, (C_s Δ)² |S| SPS, 0 laminar, C_μ k²/ε).
    #[serde(default, deserialize_with = "physics::json::nan_vec")]
    pub nut: Vec<f64>,
    /// Time samples (-).
    pub time_samples: u64,
}

/// One row of [`BinProfile::to_csv`] ([`physics::table`]).
#[derive(Debug, Default, Serialize)]
struct BinCsvRow {
    /// bin centre (m)
    #[serde(rename = "z_in_m", serialize_with = "physics::table::e9")]
    z: f64,
    /// mean sample height (m)
    #[serde(rename = "z_mean_in_m", serialize_with = "physics::table::e9")]
    z_mean: f64,
    /// ⟨u⟩ (m/s)
    #[serde(rename = "u_in_m_per_s", serialize_with = "physics::table::e9")]
    u: f64,
    /// ⟨w⟩ (m/s)
    #[serde(rename = "w_in_m_per_s", serialize_with = "physics::table::e9")]
    w: f64,
    /// ⟨ρ⟩ (kg/m³)
    #[serde(rename = "rho_in_kg_per_m3", serialize_with = "physics::table::e9")]
    rho: f64,
    /// ⟨p⟩ (Pa)
    #[serde(rename = "p_in_pa", serialize_with = "physics::table::e9")]
    p: f64,
    /// modelled stress (Pa)
    #[serde(rename = "tau_model_in_pa", serialize_with = "physics::table::e9")]
    tau_model: f64,
    /// viscous stress (Pa)
    #[serde(rename = "tau_visc_in_pa", serialize_with = "physics::table::e9")]
    tau_visc: f64,
    /// resolved −ρ⟨u′w′⟩ (Pa)
    #[serde(rename = "tau_reynolds_in_pa", serialize_with = "physics::table::e9")]
    tau_reynolds: f64,
    /// total (Pa)
    #[serde(rename = "tau_total_in_pa", serialize_with = "physics::table::e9")]
    tau_total: f64,
    /// drag acceleration (m/s²)
    #[serde(rename = "drag_in_m_per_s2", serialize_with = "physics::table::e9")]
    drag: f64,
    /// u rms (m/s)
    #[serde(rename = "u_rms_in_m_per_s", serialize_with = "physics::table::e9")]
    u_rms: f64,
    /// w rms (m/s)
    #[serde(rename = "w_rms_in_m_per_s", serialize_with = "physics::table::e9")]
    w_rms: f64,
    /// particle samples (-)
    samples: u64,
    /// ⟨ν_t⟩ (m²/s)
    #[serde(rename = "nut_in_m2_per_s", serialize_with = "physics::table::e9")]
    nut: f64,
    /// ⟨k⟩ (m²/s²), a column only under k-ε
    #[serde(
        rename = "k_in_m2_per_s2",
        skip_serializing_if = "Option::is_none",
        serialize_with = "physics::table::e9_some"
    )]
    k: Option<f64>,
    /// ⟨ε⟩ (m²/s³), a column only under k-ε
    #[serde(
        rename = "epsilon_in_m2_per_s3",
        skip_serializing_if = "Option::is_none",
        serialize_with = "physics::table::e9_some"
    )]
    epsilon: Option<f64>,
}

impl BinProfile {
    /// CSV with a header row naming each column and its unit
    /// ([`physics::table`]: `z_in_m,z_mean_in_m,u_in_m_per_s,…,samples,
    /// nut_in_m2_per_s`), and the k and ε columns where the closure
    /// transports them (k-ε: a bin with samples has a finite ⟨k⟩; the
    /// other closures average NaN, and a table without samples has no
    /// k-ε columns either).
    pub fn to_csv(&self) -> String {
        let transported = (0..self.z.len())
            .any(|k| self.samples[k] > 0 && self.k.get(k).is_some_and(|x| x.is_finite()));
        let field =
            |v: &[f64], k: usize| transported.then(|| v.get(k).copied().unwrap_or(f64::NAN));
        let rows: Vec<BinCsvRow> = (0..self.z.len())
            .map(|k| BinCsvRow {
                z: self.z[k],
                z_mean: self.z_mean[k],
                u: self.u[k],
                w: self.w[k],
                rho: self.rho[k],
                p: self.p[k],
                tau_model: self.tau_model[k],
                tau_visc: self.tau_visc[k],
                tau_reynolds: self.tau_reynolds[k],
                tau_total: self.tau_total[k],
                drag: self.drag[k],
                u_rms: self.u_rms[k],
                w_rms: self.w_rms[k],
                samples: self.samples[k],
                nut: self.nut.get(k).copied().unwrap_or(f64::NAN),
                k: field(&self.k, k),
                epsilon: field(&self.epsilon, k),
            })
            .collect();
        physics::table::to_csv(&rows)
    }
}

/// Piecewise-linear interpolation in a sorted table (clamped).
pub fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if xs.is_empty() {
        return 0.0;
    }
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[xs.len() - 1] {
        return ys[ys.len() - 1];
    }
    let i = xs.partition_point(|&v| v <= x).max(1) - 1;
    let t = (x - xs[i]) / (xs[i + 1] - xs[i]);
    ys[i] + t * (ys[i + 1] - ys[i])
}

/// Running mean of u per bin in consecutive time windows (drift check).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WindowAccumulator {
    /// Window length (s).
    pub length: f64,
    /// Start of the first window (s).
    pub start: f64,
    /// Per window: (Σu per bin, n per bin).
    pub windows: Vec<(Vec<f64>, Vec<f64>)>,
}

/// Mean velocity per bin over one time window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WindowProfile {
    /// Window start (s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub t0: f64,
    /// Window end (s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub t1: f64,
    /// ⟨u⟩ per bin (m/s).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub u: Vec<f64>,
    /// Depth-mean of ⟨u⟩ over bins (m/s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub u_mean: f64,
}

impl WindowAccumulator {
    /// Windows of `length` (s) starting at `start` (s).
    pub fn new(start: f64, length: f64) -> WindowAccumulator {
        WindowAccumulator {
            length,
            start,
            windows: Vec::new(),
        }
    }

    /// Add a particle sample taken at time t in bin k of n.
    pub fn add(&mut self, t: f64, k: usize, n: usize, u: f64) {
        let iw = ((t - self.start) / self.length).floor().max(0.0) as usize;
        while self.windows.len() <= iw {
            self.windows.push((vec![0.0; n], vec![0.0; n]));
        }
        self.windows[iw].0[k] += u;
        self.windows[iw].1[k] += 1.0;
    }

    /// The window profiles.
    pub fn profiles(&self) -> Vec<WindowProfile> {
        self.windows
            .iter()
            .enumerate()
            .map(|(i, (s, n))| {
                let u: Vec<f64> = s
                    .iter()
                    .zip(n)
                    .map(|(s, n)| if *n > 0.0 { s / n } else { f64::NAN })
                    .collect();
                let fin: Vec<f64> = u.iter().copied().filter(|v| v.is_finite()).collect();
                WindowProfile {
                    t0: self.start + i as f64 * self.length,
                    t1: self.start + (i + 1) as f64 * self.length,
                    u_mean: fin.iter().sum::<f64>() / fin.len().max(1) as f64,
                    u,
                }
            })
            .collect()
    }
}

/// Running sums of the plane-flux stress by kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaneAccumulator {
    /// Plane heights (m): bin edges from z_b below H.
    pub z: Vec<f64>,
    /// Per plane: Σ over samples of [pressure, laminar, turbulent] stress (Pa).
    pub sums: Vec<[f64; 3]>,
    /// Samples taken.
    pub samples: u64,
}

impl PlaneAccumulator {
    /// Planes at the bin edges of `bins`, z_b ≤ z < H.
    pub fn new(bins: &BinAccumulator) -> PlaneAccumulator {
        let z: Vec<f64> = (0..bins.len())
            .map(|k| bins.z0 + k as f64 * bins.width)
            .collect();
        PlaneAccumulator {
            sums: vec![[0.0; 3]; z.len()],
            z,
            samples: 0,
        }
    }

    /// The averaged plane flux, with the resolved Reynolds stress and the
    /// mean shear from the bin profile.
    pub fn result(&self, prof: &BinProfile, rho0: f64) -> PlaneFlux {
        let n = self.z.len();
        let s = self.samples.max(1) as f64;
        let mut out = PlaneFlux {
            z: self.z.clone(),
            ..PlaneFlux::default()
        };
        for k in 0..n {
            let [p, l, t] = self.sums[k].map(|v| v / s);
            // plane k is the lower edge of bin k: between bins k-1 and k
            let nb = prof.z.len();
            let (re, dudz) = if k == 0 {
                // the bed plane: no slip, u(z_b) = 0, one-sided difference
                let zb = prof.z[0] - 0.5 * (prof.z[1] - prof.z[0]);
                (0.0, prof.u[0] / (prof.z[0] - zb))
            } else if k >= nb {
                // the top plane: gradient of the two top bins
                (
                    0.0,
                    (prof.u[nb - 1] - prof.u[nb - 2]) / (prof.z[nb - 1] - prof.z[nb - 2]),
                )
            } else {
                let a = prof.tau_reynolds[k - 1];
                let b = prof.tau_reynolds[k];
                (
                    0.5 * (a + b),
                    (prof.u[k] - prof.u[k - 1]) / (prof.z[k] - prof.z[k - 1]),
                )
            };
            let re = if re.is_finite() { re } else { 0.0 };
            out.pressure.push(p);
            out.laminar.push(l);
            out.turbulent.push(t);
            out.reynolds.push(re);
            out.total.push(p + l + t + re);
            // undefined where the mean shear vanishes (or no samples yet): 0
            let nu = p / (rho0 * dudz);
            let dudz = if dudz.is_finite() { dudz } else { 0.0 };
            out.dudz.push(dudz);
            out.nu_numerical.push(if nu.is_finite() { nu } else { 0.0 });
        }
        out
    }
}

/// Time-averaged x-momentum flux through horizontal planes, by kind:
/// stress exerted on the fluid above a plane by the fluid (and wall) below,
/// sign such that steady flow gives +ρ g S0 (H − z).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlaneFlux {
    /// Plane height (m).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub z: Vec<f64>,
    /// Pressure pair forces (Pa) — numerical, not physical.
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub pressure: Vec<f64>,
    /// Lo–Shao laminar viscosity pairs (Pa).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub laminar: Vec<f64>,
    /// Modelled turbulent stress pairs (Pa).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub turbulent: Vec<f64>,
    /// Resolved −ρ⟨u′w′⟩ (Pa), interpolated from the bins.
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub reynolds: Vec<f64>,
    /// Sum (Pa).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub total: Vec<f64>,
    /// ∂⟨u⟩/∂z from the bin means (1/s).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub dudz: Vec<f64>,
    /// Effective numerical viscosity pressure / (ρ0 ∂⟨u⟩/∂z) (m²/s).
    #[serde(deserialize_with = "physics::json::nan_vec")]
    pub nu_numerical: Vec<f64>,
}

/// One row of [`PlaneFlux::to_csv`] ([`physics::table`]).
#[derive(Debug, Default, Serialize)]
struct PlaneCsvRow {
    /// plane height (m)
    #[serde(rename = "z_in_m", serialize_with = "physics::table::e9")]
    z: f64,
    /// pressure pairs (Pa)
    #[serde(rename = "pressure_in_pa", serialize_with = "physics::table::e9")]
    pressure: f64,
    /// laminar pairs (Pa)
    #[serde(rename = "laminar_in_pa", serialize_with = "physics::table::e9")]
    laminar: f64,
    /// turbulent-model pairs (Pa)
    #[serde(rename = "turbulent_in_pa", serialize_with = "physics::table::e9")]
    turbulent: f64,
    /// resolved −ρ⟨u′w′⟩ (Pa)
    #[serde(rename = "reynolds_in_pa", serialize_with = "physics::table::e9")]
    reynolds: f64,
    /// total (Pa)
    #[serde(rename = "total_in_pa", serialize_with = "physics::table::e9")]
    total: f64,
    /// ∂⟨u⟩/∂z (1/s)
    #[serde(rename = "dudz_in_per_s", serialize_with = "physics::table::e9")]
    dudz: f64,
    /// implied numerical viscosity (m²/s)
    #[serde(
        rename = "nu_numerical_in_m2_per_s",
        serialize_with = "physics::table::e9"
    )]
    nu_numerical: f64,
}

impl PlaneFlux {
    /// CSV with a header row naming each column and its unit
    /// ([`physics::table`]: `z_in_m,pressure_in_pa,…,nu_numerical_in_m2_per_s`).
    pub fn to_csv(&self) -> String {
        let rows: Vec<PlaneCsvRow> = (0..self.z.len())
            .map(|k| PlaneCsvRow {
                z: self.z[k],
                pressure: self.pressure[k],
                laminar: self.laminar[k],
                turbulent: self.turbulent[k],
                reynolds: self.reynolds[k],
                total: self.total[k],
                dudz: self.dudz[k],
                nu_numerical: self.nu_numerical[k],
            })
            .collect();
        physics::table::to_csv(&rows)
    }
}

#[cfg(test)]
mod tests;
