//! Steady uniform flow: the Newton solve, the per-node profile and the
//! design summary (docs/column.md).
//!
//! Entry point: [`solve_steady`]. The design summary and the log-law fit are
//! in `summary.rs`.

use physics::Case;
use serde::Serialize;

use crate::error::ColumnError;
use crate::grid::Grid;
use crate::newton::{self, NewtonReport};
use crate::system::System;

mod summary;

pub use summary::fit_log_law;
pub(crate) use summary::summarise;

/// Per-node profile. Nodes are the cell faces: the bed z_b (u = 0), every
/// interior face and the free surface H, so the stresses are exactly the
/// finite-volume fluxes of the solve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Profile {
    /// z (m), increasing from z_b to H.
    pub z: Vec<f64>,
    /// u (m/s): 0 at the bed, linear between cell centres, zero-slope
    /// quadratic extrapolation at the surface.
    pub u: Vec<f64>,
    /// ∂u/∂z (1/s): the face gradient of the flux (0 at the surface).
    pub dudz: Vec<f64>,
    /// l (m): mixing length (l_m, C_s Δ for SPS, 0 laminar).
    pub lm: Vec<f64>,
    /// ν_t = l² |∂u/∂z| (m²/s).
    pub nut: Vec<f64>,
    /// τ_turb = ρ l² |∂u/∂z| ∂u/∂z (Pa).
    pub tau_turb: Vec<f64>,
    /// τ_visc = ρ ν0 ∂u/∂z (Pa).
    pub tau_visc: Vec<f64>,
    /// τ_turb + τ_visc (Pa).
    pub tau_total: Vec<f64>,
    /// Drag acceleration −f_d |u| u in the drag zone (m/s²).
    pub drag: Vec<f64>,
}

impl Profile {
    /// Build the nodal profile from cell-centre velocities.
    pub fn from_cells(case: &Case, grid: &Grid, u_cells: &[f64]) -> Profile {
        let n = grid.cells();
        let closure = case.closure();
        let drag_law = case.drag();
        let rho = case.flow.density;
        let nu = case.flow.viscosity;
        let mut p = Profile {
            z: grid.faces.clone(),
            u: Vec::with_capacity(n + 1),
            dudz: Vec::with_capacity(n + 1),
            lm: Vec::with_capacity(n + 1),
            nut: Vec::with_capacity(n + 1),
            tau_turb: Vec::with_capacity(n + 1),
            tau_visc: Vec::with_capacity(n + 1),
            tau_total: Vec::with_capacity(n + 1),
            drag: Vec::with_capacity(n + 1),
        };
        for (k, &z) in grid.faces.iter().enumerate() {
            let (u, g) = if k == 0 {
                (0.0, u_cells[0] / (grid.centres[0] - z))
            } else if k < n {
                let (za, zb) = (grid.centres[k - 1], grid.centres[k]);
                let g = (u_cells[k] - u_cells[k - 1]) / (zb - za);
                (u_cells[k - 1] + g * (z - za), g)
            } else {
                (surface_velocity(case, grid, u_cells), 0.0)
            };
            let l = closure.length(z);
            let nut = l * l * g.abs();
            p.u.push(u);
            p.dudz.push(g);
            p.lm.push(l);
            p.nut.push(nut);
            p.tau_turb.push(rho * nut * g);
            p.tau_visc.push(rho * nu * g);
            p.tau_total.push(rho * (nut + nu) * g);
            p.drag.push(drag_law.acceleration(z, u));
        }
        p
    }

    /// u(z) (m/s) by linear interpolation between nodes; 0 below the bed,
    /// the surface velocity above H.
    pub fn velocity_at(&self, z: f64) -> f64 {
        let n = self.z.len();
        if n == 0 || !z.is_finite() {
            return 0.0;
        }
        if z <= self.z[0] {
            return 0.0;
        }
        if z >= self.z[n - 1] {
            return self.u[n - 1];
        }
        let k = self.z.partition_point(|&zk| zk <= z).clamp(1, n - 1);
        let (z0, z1) = (self.z[k - 1], self.z[k]);
        let t = (z - z0) / (z1 - z0);
        self.u[k - 1] + t * (self.u[k] - self.u[k - 1])
    }

    /// CSV with the header `z_in_m,u_in_m_per_s,dudz_in_per_s,lm_in_m,
    /// nut_in_m2_per_s,tau_turb_in_pa,tau_visc_in_pa,tau_total_in_pa,
    /// drag_in_m_per_s2` ([`physics::table`]), one row per cell face.
    pub fn to_csv(&self) -> String {
        let rows: Vec<ProfileRow> = (0..self.z.len())
            .map(|k| ProfileRow {
                z: self.z[k],
                u: self.u[k],
                dudz: self.dudz[k],
                lm: self.lm[k],
                nut: self.nut[k],
                tau_turb: self.tau_turb[k],
                tau_visc: self.tau_visc[k],
                tau_total: self.tau_total[k],
                drag: self.drag[k],
            })
            .collect();
        physics::table::to_csv(&rows)
    }
}

/// One row of [`Profile::to_csv`] (docs/usage.md §4.1).
#[derive(Debug, Default, Serialize)]
struct ProfileRow {
    /// z (m)
    #[serde(rename = "z_in_m", serialize_with = "physics::table::e9")]
    z: f64,
    /// u (m/s)
    #[serde(rename = "u_in_m_per_s", serialize_with = "physics::table::e9")]
    u: f64,
    /// du/dz (1/s)
    #[serde(rename = "dudz_in_per_s", serialize_with = "physics::table::e9")]
    dudz: f64,
    /// l_m (m)
    #[serde(rename = "lm_in_m", serialize_with = "physics::table::e9")]
    lm: f64,
    /// ν_t (m²/s)
    #[serde(rename = "nut_in_m2_per_s", serialize_with = "physics::table::e9")]
    nut: f64,
    /// τ_turb (Pa)
    #[serde(rename = "tau_turb_in_pa", serialize_with = "physics::table::e9")]
    tau_turb: f64,
    /// τ_visc (Pa)
    #[serde(rename = "tau_visc_in_pa", serialize_with = "physics::table::e9")]
    tau_visc: f64,
    /// τ_total (Pa)
    #[serde(rename = "tau_total_in_pa", serialize_with = "physics::table::e9")]
    tau_total: f64,
    /// drag acceleration (m/s²)
    #[serde(rename = "drag_in_m_per_s2", serialize_with = "physics::table::e9")]
    drag: f64,
}

/// Surface velocity u(H) (m/s): the top cell value plus the integral of the
/// gradient over the upper half of the top cell,
///
/// ```text
/// u(H) = u_{N−1} + ∫_{z_c}^{H} g dz,  (ν0 + l(z)² |g|) g = τ(z),
/// τ(z) = τ_{N−1} (H − z) / (H − z_{N−1})                                      (2.6)
/// ```
///
/// with τ_{N−1} the flux through the lower face of the top cell (the linear
/// stress of steady flow, exact there when the top cell is above the drag
/// zone) and 8-point Gauss–Legendre quadrature. For the laminar closure
/// this is exact for the parabola; for the mixing length it resolves the
/// thin viscous surface layer that the grid does not.
pub(crate) fn surface_velocity(case: &Case, grid: &Grid, u: &[f64]) -> f64 {
    let n = grid.cells();
    let h = grid.top();
    let closure = case.closure();
    let nu = case.flow.viscosity;
    let zf = grid.faces[n - 1];
    let below = if n >= 2 { u[n - 2] } else { 0.0 };
    let zb = if n >= 2 {
        grid.centres[n - 2]
    } else {
        grid.bottom()
    };
    let g0 = (u[n - 1] - below) / (grid.centres[n - 1] - zb);
    let l0 = closure.length(zf);
    let tau0 = (nu + l0 * l0 * g0.abs()) * g0;
    let (a, b) = (grid.centres[n - 1], h);
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    let mut s = 0.0;
    for (x, w) in GAUSS8 {
        let z = mid + half * x;
        let tau = tau0 * (h - z) / (h - zf);
        let l = closure.length(z);
        let l2 = l * l;
        // (ν + l²|g|) g = τ  →  g = 2τ / (ν + sqrt(ν² + 4 l² |τ|))
        let g = 2.0 * tau / (nu + (nu * nu + 4.0 * l2 * tau.abs()).sqrt());
        s += w * g;
    }
    u[n - 1] + half * s
}

/// 8-point Gauss–Legendre nodes and weights on [−1, 1].
pub(crate) const GAUSS8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// Fitted log law u = (u*/κ) ln((z − d)/z0) with u* = u*_datum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LogLaw {
    /// κ (-).
    pub kappa: f64,
    /// d (m): displacement (zero-plane) height.
    pub displacement: f64,
    /// z0 (m): roughness length.
    pub z0: f64,
    /// Lower end of the fitted range (m).
    pub z_from: f64,
    /// Upper end of the fitted range (m).
    pub z_to: f64,
    /// RMS misfit relative to the mean velocity of the range (-).
    pub rms: f64,
}

/// Bulk (design) outputs. JSON keys: docs/usage.md §1.2.
///
/// "Hydraulic depth" h = H − max(z_b, 0): the flow depth above the datum
/// z = 0 (or above the bed if the bed is above the datum). `U` is the mean
/// over that depth; `U_column` is the mean over the whole column z_b..H.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// q = ∫_{z_b}^{H} u dz (m²/s): discharge per unit width, whole column.
    pub q: f64,
    /// q over the hydraulic depth, max(z_b,0)..H (m²/s).
    pub q_datum: f64,
    /// U = q_datum / h (m/s): depth-mean velocity over max(z_b,0)..H.
    #[serde(rename = "U")]
    pub u_mean: f64,
    /// q / (H − z_b) (m/s): mean over the whole column z_b..H.
    #[serde(rename = "U_column")]
    pub u_mean_column: f64,
    /// u* = sqrt(g S0 (H − z_b)) (m/s): shear velocity at the bed.
    pub u_star: f64,
    /// u*_datum = sqrt(g S0 h) (m/s): shear velocity at the datum.
    pub u_star_datum: f64,
    /// τ_b = ρ g S0 (H − z_b) (Pa): total bed shear (grain drag + wall friction).
    pub tau_b: f64,
    /// ρ ν0 ∂u/∂z at z_b (Pa): the viscous (skin) part of τ_b on the wall.
    pub tau_wall: f64,
    /// Darcy f = 8 (u*_datum / U)² (-).
    pub f: f64,
    /// Chézy C = U / sqrt(h S0) (m^½/s).
    pub chezy: f64,
    /// Manning n = h^{2/3} S0^{1/2} / U (s/m^⅓).
    pub manning: f64,
    /// Froude U / sqrt(g h) (-).
    pub froude: f64,
    /// Reynolds U h / ν0 (-).
    pub reynolds: f64,
    /// u(H) (m/s).
    pub u_surface: f64,
    /// max u (m/s).
    pub u_max: f64,
    /// Newton iterations on the final grid.
    pub iterations: usize,
    /// Newton iterations on the coarser grids of the nested start.
    pub iterations_coarse: usize,
    /// Final scaled residual (-).
    pub residual: f64,
    /// Cells of the grid.
    pub cells: usize,
    /// H (m): free-surface level above the datum.
    pub depth: f64,
    /// h (m): hydraulic depth used by U, f, C, n, Fr, Re.
    pub hydraulic_depth: f64,
    /// S0 (-).
    pub slope: f64,
    /// Fitted log law over the region above the drag zone (None for too few
    /// points or a non-increasing profile).
    pub log_law: Option<LogLaw>,
}

/// A converged steady solution.
#[derive(Debug, Clone)]
pub struct Steady {
    /// Nodal profile (faces).
    pub profile: Profile,
    /// Bulk outputs.
    pub summary: Summary,
    /// The grid.
    pub grid: Grid,
    /// Cell-centre velocities (m/s), the unknowns of the solve.
    pub u_cells: Vec<f64>,
    /// Newton convergence record.
    pub newton: NewtonReport,
    /// k, ε and the wall function of a k-ε solution (None for the
    /// algebraic closures).
    pub turbulence: Option<crate::keps::KepsFields>,
    /// The k-ε unknowns (u, ln k, ln ε per cell; empty otherwise), the
    /// start of a k-ε spin-up.
    pub(crate) state: Vec<f64>,
}

impl Steady {
    /// u(z) (m/s), see [`Profile::velocity_at`].
    pub fn velocity_at(&self, z: f64) -> f64 {
        self.profile.velocity_at(z)
    }
}

/// Relaxation time of the steady flow (s): the e-folding time of a small
/// discharge perturbation, U_column / (2 g S0) for a bed friction quadratic
/// in U (the turbulent closures) and U_column / (g S0) for a linear one
/// (laminar). The spin-up of the paper case from 0.7 × its profile to 1 %
/// takes ln(30) times this (docs/usage.md §1.6).
pub fn relaxation_time(case: &Case, s: &Summary) -> f64 {
    let t = s.u_mean_column / (case.flow.gravity * case.flow.slope);
    if case.turbulence.model == physics::TurbulenceModel::Laminar {
        t
    } else {
        0.5 * t
    }
}

/// Shortest averaging window (s) over which a discharge trend can judge
/// steadiness: half the relaxation time. A flow a relative δ from steady
/// drifts by about δ W / T_r over a window W, so over W = T_r / 2 a flow
/// within twice the steadiness tolerance can pass the trend test, and over
/// a shorter one a flow far from steady would (docs/usage.md §2.1).
pub fn min_steadiness_window(case: &Case, s: &Summary) -> f64 {
    0.5 * relaxation_time(case, s)
}

/// Solve the steady column (docs/column.md) on the case's own grid.
pub fn solve_steady(case: &Case) -> Result<Steady, ColumnError> {
    solve_steady_on(case, Grid::for_case(case))
}

/// Is this a k-ε case (solved by [`crate::keps`])?
pub(crate) fn is_keps(case: &Case) -> bool {
    case.turbulence.model == physics::TurbulenceModel::KEpsilon
}

/// Solve the steady column on a given grid.
///
/// The Newton start is nested: on grids finer than [`NESTED_MIN_CELLS`] the
/// problem is first solved on a grid with a quarter of the cells (same
/// stretching, recursively, starting from [`initial_guess`]), and that
/// solution is interpolated to the fine grid. `Summary::iterations` counts
/// the fine-grid iterations, `Summary::iterations_coarse` the others.
///
/// A k-ε case is solved by [`crate::keps::solve_steady_keps`] on `grid`
/// with its near-bed cells merged into one wall cell (docs/column.md §7).
pub fn solve_steady_on(case: &Case, grid: Grid) -> Result<Steady, ColumnError> {
    if is_keps(case) {
        return crate::keps::solve_steady_keps(case, grid);
    }
    let (mut u, coarse) = nested_guess(case, &grid);
    let mut sys = System::new(case, grid)?;
    let mut report = newton::solve(&mut sys, &mut u, None, case.column.tolerance)?;
    report.coarse_iterations = coarse;
    Ok(finish(case, sys.grid().clone(), u, report))
}

/// Grids with more cells than this get a nested (coarse-grid) start.
pub const NESTED_MIN_CELLS: usize = 64;

/// Newton start on `grid` and the coarse-grid iterations spent on it. A
/// coarse solve that fails falls back to [`initial_guess`].
fn nested_guess(case: &Case, grid: &Grid) -> (Vec<f64>, usize) {
    let n = grid.cells();
    if n <= NESTED_MIN_CELLS {
        return (initial_guess(case, grid), 0);
    }
    let coarse = Grid::stretched(
        grid.bottom(),
        Grid::drag_edge(case),
        grid.top(),
        n / 4,
        case.column.stretching,
    );
    let (mut u, it0) = nested_guess(case, &coarse);
    let Ok(mut sys) = System::new(case, coarse) else {
        return (initial_guess(case, grid), 0);
    };
    // the coarse solution only seeds the fine one: 1e-6 is far below its
    // discretisation error
    let tol = case.column.tolerance.max(1e-6);
    match newton::solve(&mut sys, &mut u, None, tol) {
        Ok(rep) => {
            let c = sys.grid();
            let us = surface_velocity(case, c, &u);
            let out = interpolate_cells(c, &u, us, &grid.centres);
            (out, it0 + rep.iterations)
        }
        Err(_) => (initial_guess(case, grid), 0),
    }
}

/// u at the increasing heights `zs` from cell values: linear between
/// centres, 0 at the bed, `u_top` at H (one merged sweep).
fn interpolate_cells(grid: &Grid, u: &[f64], u_top: f64, zs: &[f64]) -> Vec<f64> {
    let n = grid.cells();
    // nodes: bed, centres, surface
    let node = |k: usize| -> (f64, f64) {
        if k == 0 {
            (grid.bottom(), 0.0)
        } else if k <= n {
            (grid.centres[k - 1], u[k - 1])
        } else {
            (grid.top(), u_top)
        }
    };
    let mut k = 1;
    zs.iter()
        .map(|&z| {
            while k < n + 1 && node(k).0 < z {
                k += 1;
            }
            let (z0, u0) = node(k - 1);
            let (z1, u1) = node(k);
            let t = ((z - z0) / (z1 - z0)).clamp(0.0, 1.0);
            u0 + t * (u1 - u0)
        })
        .collect()
}

pub(crate) fn finish(case: &Case, grid: Grid, u: Vec<f64>, report: NewtonReport) -> Steady {
    let profile = Profile::from_cells(case, &grid, &u);
    let summary = summarise(case, &grid, &u, &profile, &report);
    Steady {
        profile,
        summary,
        grid,
        u_cells: u,
        newton: report,
        turbulence: None,
        state: Vec::new(),
    }
}

/// Local-equilibrium (log-law) initial guess: integrate the gradient that
/// balances the linear shear law g S0 (H − z) = (ν0 + l² |g|) g up from the
/// bed, capped in the drag zone by the velocity at which the drag alone
/// carries the whole driving force, f_d R_k u_d² = g S0 (H − z_b). Above the
/// drag zone this is the log law of the closure.
#[allow(clippy::needless_range_loop)] // faces and centres by cell index
pub fn initial_guess(case: &Case, grid: &Grid) -> Vec<f64> {
    let gs = case.flow.gravity * case.flow.slope;
    let nu = case.flow.viscosity;
    let closure = case.closure();
    let drag = case.drag();
    let h = grid.top();
    let zone = drag.top - drag.bottom;
    let u_cap = if drag.coefficient > 0.0 && zone > 0.0 {
        (gs * (h - grid.bottom()) / (drag.coefficient * zone)).sqrt()
    } else {
        f64::INFINITY
    };
    let n = grid.cells();
    let mut u = vec![0.0; n];
    let mut prev = 0.0;
    let mut z_prev = grid.bottom();
    for i in 0..n {
        let zf = grid.faces[i];
        let tau = gs * (h - zf);
        let l = closure.length(zf);
        let g = 2.0 * tau / (nu + (nu * nu + 4.0 * l * l * tau).sqrt());
        let mut ui = prev + g * (grid.centres[i] - z_prev);
        if drag.in_zone(grid.centres[i]) {
            ui = ui.min(u_cap);
        }
        u[i] = ui;
        prev = ui;
        z_prev = grid.centres[i];
    }
    u
}
