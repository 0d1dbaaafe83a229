//! The standard k-ε closure in the column (docs/column.md §7, physics in
//! docs/physics.md §2.1): a coupled Newton solve of u, ln k, ln ε per cell.
//!
//! Entry point: [`KepsModel`], the [`crate::model::ColumnModel`] of a k-ε
//! case (picked by [`crate::model()`] when `turbulence.model =
//! "k-epsilon"`, and so used by [`crate::solve_steady`] and
//! [`crate::spinup`]); [`wall_grid`], [`regime_warnings`].
//!
//! Finite volumes on the grid of the case with the cells next to the bed
//! merged into one wall cell whose centre z_P lies in the log layer
//! (z_P u*/ν0 >= 30, [`wall_grid`]). Per cell i, per unit density:
//!
//! ```text
//! R^u_i = F^u_{i+1} − F^u_i + g S0 Δz_i − D_i |u_i| u_i                          (7.1)
//! R^k_i = F^k_{i+1} − F^k_i + Δz_i (P_i + S_k,i − ε_i)                           (7.2)
//! R^ε_i = F^ε_{i+1} − F^ε_i + Δz_i (ε_i/k_i)(C_1ε P_i + C_fε S_k,i − C_2ε ε_i)    (7.3)
//! faces f = 1..N−1: g_f = (u_f − u_{f−1})/δ_f, ν_t,f linear in z between centres
//!   F^u_f = (ν0 + ν_t,f) g_f,  F^k_f = (ν0 + ν_t,f/σ_k) Δk/δ_f,  F^ε_f = (ν0 + ν_t,f/σ_ε) Δε/δ_f
//! production: Δz_i P_i = (Δz_i/2)(ν_t,i g_i² + ν_t,i+1 g_{i+1}²)  (face values;
//!   summed over the column it equals the mean-flow energy the turbulent
//!   stress removes)
//! bed face (wall function K2):  F^u_0 = τ_w(u_0, k_0),  F^k_0 = 0;
//!   wall cell: P_0 = τ_w²/(κ u_k z_P), and (7.3) replaced by ε_0 = u_k³/(κ z_P)
//! surface face: F^u_N = 0, F^k_N = 0, F^ε_N = (ν0 + ν_t,s/σ_ε)(ε_s − ε_{N−1})/(H − z_c,N−1),
//!   ε_s = C_μ^{3/4} k_{N−1}^{3/2}/(κ 0.07 H')   (K4)
//! ```
//!
//! The unknowns are u, ln k and ln ε, so k and ε stay positive by
//! construction (no clipping). The Jacobian is block tridiagonal (3×3
//! blocks) and not symmetric; it is formed by central differences with
//! three colours per variable (9 perturbation pairs per Jacobian, each a
//! residual evaluation) and factorised with faer's sparse LU (partial
//! pivoting, symbolic analysis once per grid; [`crate::sparse`]).
//!
//! Steady state: pseudo-transient continuation (implicit Euler in a pseudo
//! time with the step grown by the residual ratio, "switched evolution
//! relaxation"), which turns into Newton's method as the step grows.
//! Spin-up: the θ-scheme in physical time, a Newton solve per step (a step
//! that does not converge is split in two, recursively); the time loop
//! itself is the shared one of [`crate::unsteady`].
//!
//! Files: this one the wall grid, the system's state and its outputs;
//! `system.rs` the residual (7.1–7.3) and its Jacobian; `solve.rs` the
//! Newton solve with pseudo-transient continuation and the θ-step;
//! `model.rs` the [`KepsModel`] (the spin-up start and the
//! [`crate::model::ColumnModel`] implementation); `tests.rs` the unit
//! tests.

mod model;
mod solve;
mod system;
#[cfg(test)]
mod tests;

pub use model::KepsModel;
use physics::{Case, KEpsilon};
pub(crate) use solve::profile_of_state;

use crate::error::ColumnError;
use crate::grid::Grid;
use crate::newton::NewtonReport;
use crate::profile::{NodeLaw, Profile, GAUSS8};
pub use crate::solution::KepsFields;
use crate::solution::Steady;
use crate::sparse::SparseSolver;

pub use physics::closures::WALL_CELL_YPLUS;

/// Largest wall-cell height as a fraction of the column H' (-): the wall
/// cell must stay inside the log layer (z < 0.2 H').
pub const WALL_CELL_MAX_FRACTION: f64 = 0.2;

/// Turbulence of a rest start, as a fraction s of the steady velocity scale:
/// k = s² k_steady, ε = s³ ε_steady (docs/column.md §7).
pub const REST_SEED: f64 = 0.01;

/// Pseudo-time steps of the steady solve.
const MAX_PSEUDO_STEPS: usize = 400;
/// Newton iterations of one time step of the spin-up.
const MAX_STEP_ITERATIONS: usize = 40;
/// Largest change of ln k or ln ε in one Newton update (a factor e²).
const MAX_LOG_STEP: f64 = 2.0;

/// The grid of a k-ε solve: `grid` with its cells next to the bed merged
/// into one wall cell of height at least 2 · 30 ν0/u* (its centre at
/// z_P u*/ν0 >= 30, the log layer) but at most 0.2 H' and never past the
/// drag-zone top. Returns the grid and the number of cells merged.
pub fn wall_grid(case: &Case, grid: &Grid) -> (Grid, usize) {
    let zb = grid.bottom();
    let height = grid.top() - zb;
    let u_star = case.shear_velocity();
    let want = 2.0 * WALL_CELL_YPLUS * case.flow.viscosity / u_star;
    let mut cap = WALL_CELL_MAX_FRACTION * height;
    if let Some(zt) = Grid::drag_edge(case) {
        cap = cap.min(zt - zb);
    }
    let n = grid.cells();
    let faces = &grid.faces;
    // smallest face at or above `want`, else the highest face within the cap
    let mut m = (1..n).find(|&k| faces[k] - zb >= want).unwrap_or(n);
    if faces[m] - zb > cap * (1.0 + 1e-12) {
        m = (1..n)
            .rev()
            .find(|&k| faces[k] - zb <= cap * (1.0 + 1e-12))
            .unwrap_or(1);
    }
    // keep at least 4 cells
    m = m.min(n.saturating_sub(4)).max(1);
    let mut out = Vec::with_capacity(n + 2 - m);
    out.push(zb);
    out.extend_from_slice(&faces[m..]);
    (Grid::from_faces(out), m)
}

/// Warnings for a k-ε result outside the regime of the model with wall
/// functions (docs/physics.md §2.1): a wall cell that could not be placed
/// in the log layer (z_P u*/ν0 < 30: too shallow or too slow a flow, or too
/// thin a drag zone), and a wall cell below the log layer in its own wall
/// units (y* < 30) while the wall function carries more than 20 % of the
/// bed stress. Empty for the other closures.
pub fn regime_warnings(case: &Case, s: &Steady) -> Vec<String> {
    let Some(t) = &s.turbulence else {
        return Vec::new();
    };
    let mut w = Vec::new();
    let u_star = case.shear_velocity();
    if t.wall_yplus_bed < WALL_CELL_YPLUS * (1.0 - 1e-9) {
        w.push(format!(
            "turbulence.model = \"k-epsilon\": the near-bed (wall-function) cell could not be \
             placed in the log layer: its centre is at z_P u*/nu = {:.3} < {WALL_CELL_YPLUS} \
             (z_P = {:.4e} m, u* = {:.4e} m/s; the cell is limited to 0.2 (H - z_b) and to the \
             drag zone). The high-Reynolds-number k-epsilon model with wall functions does not \
             apply to this flow (Reynolds number U h / nu = {:.3e}); use turbulence.model = \
             \"mixing-length\" (or \"laminar\" below Re = 2000)",
            t.wall_yplus_bed, t.wall_distance, u_star, s.summary.reynolds
        ));
    } else {
        let share = t.wall_shear.abs() / (u_star * u_star);
        if t.wall_ystar < WALL_CELL_YPLUS && share > 0.2 {
            w.push(format!(
                "turbulence.model = \"k-epsilon\": the wall function carries {:.0} % of the bed \
                 stress but the near-bed cell is below the log layer in its own wall units \
                 (y* = {:.1} < {WALL_CELL_YPLUS}); the wall friction, and with it q, depends on \
                 the wall treatment: compare with column.cells / column.stretching changed",
                100.0 * share,
                t.wall_ystar
            ));
        }
    }
    w
}

/// A time level of the θ-scheme.
struct Transient<'a> {
    x_old: &'a [f64],
    r_old: &'a [f64],
    dt: f64,
    theta: f64,
}

/// Norm scales of one residual evaluation.
#[derive(Clone, Copy)]
struct Scales {
    /// Σ Δz_i (P_i + S_k,i + ε_i) (m³/s³).
    k: f64,
    /// Σ Δz_i (ε_i/k_i)(C_1ε P_i + C_fε S_k,i + C_2ε ε_i) (m³/s⁴).
    e: f64,
}

/// The discrete k-ε column of one case on one (wall-merged) grid.
pub(crate) struct KepsSystem {
    grid: Grid,
    ke: KEpsilon,
    nu: f64,
    /// D_i = f_d Δz_i φ_i (-).
    drag: Vec<f64>,
    /// g S0 Δz_i (m²/s²).
    force: Vec<f64>,
    /// 1/δ_f (1/m) for faces 1..N−1 (entry 0 unused).
    inv_dist: Vec<f64>,
    /// Linear-interpolation weight of cell f at face f (-), faces 1..N−1.
    weight: Vec<f64>,
    /// z_P = z_c,0 − z_b (m).
    z_p: f64,
    /// H − z_c,N−1 (m).
    top_dist: f64,
    /// H' (m).
    height: f64,
    /// g S0 H' (m²/s²): the scale of the momentum rows.
    scale_u: f64,
    /// u* (m/s).
    u_star: f64,
    merged: usize,
    /// Jacobian values ∂R/∂x in the solver's CSC pattern.
    values: Vec<f64>,
    /// Sparse LU of the block-tridiagonal pattern.
    lu: SparseSolver,
}

/// Index of u, ln k, ln ε of cell i in the state vector.
#[inline]
fn iu(i: usize) -> usize {
    3 * i
}
#[inline]
fn ik(i: usize) -> usize {
    3 * i + 1
}
#[inline]
fn ie(i: usize) -> usize {
    3 * i + 2
}

impl KepsSystem {
    /// Surface velocity u(H) (m/s): the top cell value plus the integral of
    /// τ/(ν0 + ν_t) over the upper half of the top cell, with τ falling
    /// linearly from the flux through the top cell's lower face to 0 at H
    /// and ν_t linear from the top-cell value to the surface value.
    fn surface_velocity(&self, x: &[f64]) -> f64 {
        let n = self.cells();
        let h = self.grid.top();
        let zf = self.grid.faces[n - 1];
        let tau0 = if n >= 2 {
            self.face(x, n - 1)[0]
        } else {
            self.wall_shear(x)
        };
        let (_, _, nut_s) = self.surface(x);
        let nut_c = self.nut_cell(x, n - 1);
        let (a, b) = (self.grid.centres[n - 1], h);
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let mut s = 0.0;
        for (xi, w) in GAUSS8 {
            let z = mid + half * xi;
            let tau = tau0 * (h - z) / (h - zf);
            let t = (z - a) / (b - a);
            let nut = nut_c + t * (nut_s - nut_c);
            s += w * tau / (self.nu + nut);
        }
        x[iu(n - 1)] + half * s
    }

    /// Nodal profile (faces) of state x: u, ∂u/∂z and the fluxes of (7.1);
    /// `lm` is the equivalent mixing length sqrt(ν_t/|∂u/∂z|) (0 where
    /// ∂u/∂z = 0), so ν_t = lm² |∂u/∂z| as for the algebraic closures. At
    /// the bed the wall-function stress is reported as the viscous wall
    /// stress (ν_t = 0 at the wall).
    fn profile(&self, case: &Case, x: &[f64]) -> Profile {
        let n = self.cells();
        let nu = self.nu;
        let law = NodeLaw::of(case, nu);
        let mut p = Profile::on_faces(&self.grid);
        for (f, &z) in self.grid.faces.iter().enumerate() {
            let (u, g, nut) = if f == 0 {
                (0.0, self.wall_shear(x) / nu, 0.0)
            } else if f < n {
                let q = self.face(x, f);
                let za = self.grid.centres[f - 1];
                (x[iu(f - 1)] + q[5] * (z - za), q[5], q[4])
            } else {
                (self.surface_velocity(x), 0.0, self.surface(x).2)
            };
            let lm = if g != 0.0 && f > 0 {
                (nut / g.abs()).sqrt()
            } else {
                0.0
            };
            p.push_node(&law, z, u, g, lm, nut);
        }
        p
    }

    fn fields(&self, x: &[f64]) -> KepsFields {
        let n = self.cells();
        let k: Vec<f64> = (0..n).map(|i| x[ik(i)].exp()).collect();
        let epsilon: Vec<f64> = (0..n).map(|i| x[ie(i)].exp()).collect();
        let nut = (0..n).map(|i| self.nut_cell(x, i)).collect();
        let (_, es, nut_s) = self.surface(x);
        KepsFields {
            z: self.grid.centres.clone(),
            wall_distance: self.z_p,
            wall_cells_merged: self.merged,
            wall_ystar: self.z_p * self.ke.wall_velocity_scale(k[0]) / self.nu,
            wall_yplus_bed: self.z_p * self.u_star / self.nu,
            wall_shear: self.wall_shear(x),
            surface_epsilon: es,
            surface_nut: nut_s,
            k,
            epsilon,
            nut,
        }
    }

    /// Velocities of the cells of state x.
    fn velocities(x: &[f64]) -> Vec<f64> {
        x.chunks(3).map(|c| c[0]).collect()
    }

    /// Discharge Σ u_i Δz_i (m²/s).
    fn discharge(&self, x: &[f64]) -> f64 {
        x.chunks(3)
            .zip(&self.grid.widths)
            .map(|(c, w)| c[0] * w)
            .sum()
    }
}
