//! 2-D weakly compressible SPH solver for open-channel flow over a rough bed
//! (docs/sph.md). Entry point: [`run`].
//!
//! Modules (salva / DualSPHysics-like stages):
//! * [`particles`]: structure-of-arrays storage, one `permute`, the initial lattice;
//! * [`neighbours`]: cell-linked list (cells 2h, periodic x, counting sort each step);
//! * [`kernel`]: cubic spline and Wendland C2 behind the [`kernel::Kernel`] trait;
//! * [`forces`]: [`forces::Params`] (the case as the passes read it), the
//!   wall pass (Adami / DBC), pass A (continuity, δ-SPH, gradients, closure
//!   stress), pass B (momentum) and the shared [`forces::pair_force`], one
//!   file each in `forces/` with the block loop and lane macros in `block.rs`;
//! * [`solver`]: the state and the one-evaluation step, Monaghan's
//!   predictor–corrector and shifting in files of their own (`solver/`);
//! * [`timestep`]: CFL / force / viscous limits;
//! * [`turbulence`]: per-particle k-ε transport (the k-ε closure);
//! * [`averaging`]: bin averages, time windows, plane-flux accumulators;
//! * [`driver`]: the run — time loop, sampling, output cadence, checkpoints,
//!   stop flag — and its options and output ([`run`], [`RunOptions`], [`RunOutput`]);
//! * [`checkpoint`], [`vtk`]: output.
//!
//! Every gather loop sums each particle's own neighbours in a fixed order,
//! so results are bit-identical for any number of threads.

pub mod averaging;
pub mod checkpoint;
pub mod driver;
pub mod forces;
pub mod kernel;
pub mod lanes;
pub mod neighbours;
pub mod particles;
pub mod solver;
pub mod timestep;
pub mod turbulence;
pub mod vtk;

use serde::{Deserialize, Serialize};

pub use averaging::{BinProfile, PlaneFlux, WindowProfile};
pub use driver::{
    check_blow_up, run, trend, Progress, RunOptions, RunOutput, RunStats, DEFAULT_DENSITY_LIMIT,
};
pub use solver::Solver;
pub use timestep::DtLimit;

/// SPH solver error.
#[derive(Debug, thiserror::Error)]
pub enum SphError {
    /// The simulation became unphysical.
    #[error(
        "SPH blow-up at step {step}, t = {time:.6} s, particle {particle}: {what}. Hint: {hint}"
    )]
    BlowUp {
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// Permanent particle id.
        particle: u32,
        /// What went wrong.
        what: String,
        /// What to try.
        hint: String,
    },
    /// A checkpoint could not be used.
    #[error("checkpoint {path}: {why}")]
    Checkpoint {
        /// File.
        path: String,
        /// Reason.
        why: String,
    },
    /// File output failed.
    #[error("cannot write {path}: {message}")]
    Io {
        /// File.
        path: String,
        /// OS message.
        message: String,
    },
    /// Invalid run options.
    #[error("invalid SPH run options: {0}")]
    Options(String),
}

/// One row of the time history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    /// t (s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub t: f64,
    /// q = Σ m u/ρ / L (m²/s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub q: f64,
    /// Σ ½ m |u|² / L (J/m²).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub kinetic_energy: f64,
    /// max |u| (m/s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub u_max: f64,
    /// max |ρ − ρ_H(z)|/ρ0 (-).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub density_spread: f64,
    /// Time step (s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub dt: f64,
    /// Mean height of the fluid particles (m): (z_b + H)/2 for the initial
    /// column; a rise shows the column swelling (particle disorder, shifting).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub z_mean: f64,
}

/// One row of [`history_csv`] ([`physics::table`]).
#[derive(Debug, Default, Serialize)]
struct HistoryCsvRow {
    /// t (s)
    #[serde(rename = "t_in_s", serialize_with = "physics::table::e9")]
    t: f64,
    /// q (m²/s)
    #[serde(rename = "q_in_m2_per_s", serialize_with = "physics::table::e9")]
    q: f64,
    /// kinetic energy per unit width (J/m²)
    #[serde(
        rename = "kinetic_energy_in_j_per_m2",
        serialize_with = "physics::table::e9"
    )]
    kinetic_energy: f64,
    /// max |u| (m/s)
    #[serde(rename = "u_max_in_m_per_s", serialize_with = "physics::table::e9")]
    u_max: f64,
    /// density spread (-)
    #[serde(serialize_with = "physics::table::e9")]
    density_spread: f64,
    /// time step (s)
    #[serde(rename = "dt_in_s", serialize_with = "physics::table::e9")]
    dt: f64,
    /// mean fluid-particle height (m)
    #[serde(rename = "z_mean_in_m", serialize_with = "physics::table::e9")]
    z_mean: f64,
}

/// History as CSV with a header naming the units: `t_in_s,q_in_m2_per_s,
/// kinetic_energy_in_j_per_m2,u_max_in_m_per_s,density_spread,dt_in_s,
/// z_mean_in_m` ([`physics::table`]).
pub fn history_csv(h: &[HistoryRow]) -> String {
    let rows: Vec<HistoryCsvRow> = h
        .iter()
        .map(|r| HistoryCsvRow {
            t: r.t,
            q: r.q,
            kinetic_energy: r.kinetic_energy,
            u_max: r.u_max,
            density_spread: r.density_spread,
            dt: r.dt,
            z_mean: r.z_mean,
        })
        .collect();
    physics::table::to_csv(&rows)
}

/// One row of [`windows_csv`] ([`physics::table`]).
#[derive(Debug, Default, Serialize)]
struct WindowCsvRow {
    /// window start (s)
    #[serde(rename = "t0_in_s", serialize_with = "physics::table::shortest")]
    t0: f64,
    /// window end (s)
    #[serde(rename = "t1_in_s", serialize_with = "physics::table::shortest")]
    t1: f64,
    /// bin index (-)
    bin: usize,
    /// bin centre (m)
    #[serde(rename = "z_in_m", serialize_with = "physics::table::e6")]
    z: f64,
    /// ⟨u⟩ in the window (m/s)
    #[serde(rename = "u_in_m_per_s", serialize_with = "physics::table::e9")]
    u: f64,
}

/// The drift windows as CSV, one row per window and bin:
/// `t0_in_s,t1_in_s,bin,z_in_m,u_in_m_per_s` ([`physics::table`]). `z` are
/// the bin centres; a window that the run ended inside is listed up to the
/// run's end `t_run`, never past it.
pub fn windows_csv(windows: &[WindowProfile], z: &[f64], t_run: f64) -> String {
    let mut rows = Vec::new();
    for win in windows {
        let t1 = win.t1.min(t_run);
        for (k, &u) in win.u.iter().enumerate() {
            rows.push(WindowCsvRow {
                t0: win.t0,
                t1,
                bin: k,
                z: z.get(k).copied().unwrap_or(f64::NAN),
                u,
            });
        }
    }
    physics::table::to_csv(&rows)
}
