//! The standard k-ε closure in the column (docs/column.md §7, physics in
//! docs/physics.md §2.1): a coupled Newton solve of u, ln k, ln ε per cell.
//!
//! Entry points (called through [`crate::solve_steady`] and
//! [`crate::spinup`] when `turbulence.model = "k-epsilon"`):
//! [`solve_steady_keps`], [`spinup_keps`].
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
//! pivoting, symbolic analysis once per grid).
//!
//! Steady state: pseudo-transient continuation (implicit Euler in a pseudo
//! time with the step grown by the residual ratio, "switched evolution
//! relaxation"), which turns into Newton's method as the step grows.
//! Spin-up: the θ-scheme in physical time, a Newton solve per step (a step
//! that does not converge is split in two, recursively).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par};
use physics::{Case, KEpsilon};
use serde::Serialize;

use crate::error::ColumnError;
use crate::grid::Grid;
use crate::newton::NewtonReport;
use crate::steady::{self, Profile, Steady, GAUSS8};
use crate::unsteady::{self, HistoryPoint, Spinup, SpinupOptions, Start};

/// Smallest wall distance of the wall-cell centre in wall units of the bed
/// shear velocity, z_P u*/ν0 (-): the bottom of the log layer.
pub const WALL_CELL_YPLUS: f64 = 30.0;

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

/// k-ε fields of a solution at the cell centres, and the wall function.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KepsFields {
    /// Cell-centre heights (m).
    pub z: Vec<f64>,
    /// k (m²/s²).
    pub k: Vec<f64>,
    /// ε (m²/s³).
    pub epsilon: Vec<f64>,
    /// ν_t = C_μ k²/ε (m²/s).
    pub nut: Vec<f64>,
    /// Wall-cell centre height above the bed z_P (m).
    pub wall_distance: f64,
    /// Cells of the case grid merged into the wall cell (-).
    pub wall_cells_merged: usize,
    /// y* = z_P C_μ^{1/4} k_P^{1/2} / ν0 of the wall cell (-): the log law
    /// holds for y* >= 30; below 11 the wall function is the linear law.
    pub wall_ystar: f64,
    /// z_P u*/ν0 with the bed shear velocity u* = sqrt(g S0 H') (-).
    pub wall_yplus_bed: f64,
    /// τ_w/ρ from the wall function (m²/s²).
    pub wall_shear: f64,
    /// Free-surface dissipation ε_s of (K4) (m²/s³).
    pub surface_epsilon: f64,
    /// Free-surface ν_t (m²/s).
    pub surface_nut: f64,
}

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
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    mem: MemBuffer,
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
    pub(crate) fn new(case: &Case, grid: &Grid) -> Result<KepsSystem, ColumnError> {
        let (grid, merged) = wall_grid(case, grid);
        let n = grid.cells();
        let ke = match case.closure() {
            physics::Closure::KEpsilon(ke) => ke,
            _ => KEpsilon::standard(case.turbulence.kappa),
        };
        let drag_law = case.drag();
        let gs = case.flow.gravity * case.flow.slope;
        let height = grid.top() - grid.bottom();
        let drag = (0..n)
            .map(|i| {
                drag_law.coefficient
                    * grid.widths[i]
                    * drag_law.overlap_fraction(grid.faces[i], grid.faces[i + 1])
            })
            .collect();
        let force = grid.widths.iter().map(|w| gs * w).collect();
        let mut inv_dist = vec![0.0; n];
        let mut weight = vec![0.0; n];
        for f in 1..n {
            let (a, b) = (grid.centres[f - 1], grid.centres[f]);
            inv_dist[f] = 1.0 / (b - a);
            weight[f] = (grid.faces[f] - a) / (b - a);
        }
        // block-tridiagonal pattern, column 3j+v holds the rows of cells j−1..j+1
        let dim = 3 * n;
        let mut col_ptr = Vec::with_capacity(dim + 1);
        let mut row_idx = Vec::with_capacity(9 * dim);
        col_ptr.push(0);
        for j in 0..n {
            for _v in 0..3 {
                for i in j.saturating_sub(1)..=(j + 1).min(n - 1) {
                    for w in 0..3 {
                        row_idx.push(3 * i + w);
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        let values = vec![0.0; row_idx.len()];
        let sym = SymbolicSparseColMatRef::new_checked(dim, dim, &col_ptr, None, &row_idx);
        let symbolic = factorize_symbolic_lu(
            sym,
            LuSymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
                ..Default::default()
            },
        )
        .map_err(|_| ColumnError::Singular {
            iteration: 0,
            pivot: 0,
        })?;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let z_p = grid.centres[0] - grid.bottom();
        let top_dist = grid.top() - grid.centres[n - 1];
        Ok(KepsSystem {
            ke,
            nu: case.flow.viscosity,
            drag,
            force,
            inv_dist,
            weight,
            z_p,
            top_dist,
            height,
            scale_u: gs * height,
            u_star: (gs * height).sqrt(),
            merged,
            col_ptr,
            row_idx,
            values,
            symbolic,
            numeric: NumericLu::new(),
            mem: MemBuffer::new(req),
            grid,
        })
    }

    pub(crate) fn grid(&self) -> &Grid {
        &self.grid
    }

    pub(crate) fn cells(&self) -> usize {
        self.grid.cells()
    }

    /// Drag coefficient per unit volume f_d φ_i (1/m) of cell i.
    #[inline]
    fn fd(&self, i: usize) -> f64 {
        self.drag[i] / self.grid.widths[i]
    }

    /// Cell ν_t (m²/s).
    #[inline]
    fn nut_cell(&self, x: &[f64], i: usize) -> f64 {
        self.ke.c_mu * (2.0 * x[ik(i)] - x[ie(i)]).exp()
    }

    /// Surface values (k_s, ε_s, ν_t,s) from the top cell.
    fn surface(&self, x: &[f64]) -> (f64, f64, f64) {
        let n = self.cells();
        let ks = x[ik(n - 1)].exp();
        let es = self.ke.surface_dissipation(ks, self.height);
        (ks, es, self.ke.eddy_viscosity(ks, es))
    }

    /// Wall shear τ_w/ρ (m²/s²) of the wall function at state x.
    fn wall_shear(&self, x: &[f64]) -> f64 {
        self.ke
            .wall_shear(x[iu(0)], x[ik(0)].exp(), self.z_p, self.nu)
    }

    /// Face quantities of face f in 1..N−1:
    /// (F^u, F^k, F^ε, ν_t,f g_f², ν_t,f, g_f).
    #[inline]
    fn face(&self, x: &[f64], f: usize) -> [f64; 6] {
        let (a, b) = (f - 1, f);
        let w = self.weight[f];
        let nut = (1.0 - w) * self.nut_cell(x, a) + w * self.nut_cell(x, b);
        let inv = self.inv_dist[f];
        let g = (x[iu(b)] - x[iu(a)]) * inv;
        let dk = (x[ik(b)].exp() - x[ik(a)].exp()) * inv;
        let de = (x[ie(b)].exp() - x[ie(a)].exp()) * inv;
        [
            (self.nu + nut) * g,
            (self.nu + nut / self.ke.sigma_k) * dk,
            (self.nu + nut / self.ke.sigma_e) * de,
            nut * g * g,
            nut,
            g,
        ]
    }

    /// Steady residual (7.1)–(7.3) into `r` (interleaved rows), with the
    /// norm scales.
    fn residual(&self, x: &[f64], r: &mut [f64]) -> Scales {
        let n = self.cells();
        let ke = &self.ke;
        let mut sc = Scales { k: 0.0, e: 0.0 };
        // lower face of cell 0: the wall
        let tau_w = self.wall_shear(x);
        let mut lower = [tau_w, 0.0, 0.0, 0.0, 0.0, 0.0];
        for i in 0..n {
            let upper = if i + 1 < n {
                self.face(x, i + 1)
            } else {
                let (_, es, nut_s) = self.surface(x);
                let fe = (self.nu + nut_s / ke.sigma_e) * (es - x[ie(n - 1)].exp()) / self.top_dist;
                [0.0, 0.0, fe, 0.0, nut_s, 0.0]
            };
            let dz = self.grid.widths[i];
            let u = x[iu(i)];
            let k = x[ik(i)].exp();
            let e = x[ie(i)].exp();
            let prod = if i == 0 {
                dz * ke.wall_production(tau_w, k, self.z_p)
            } else {
                0.5 * dz * (lower[3] + upper[3])
            };
            let (sk, _) = ke.drag_sources(self.fd(i), u, k, e);
            let sk = sk * dz;
            r[iu(i)] = upper[0] - lower[0] + self.force[i] - self.drag[i] * u.abs() * u;
            r[ik(i)] = upper[1] - lower[1] + prod + sk - e * dz;
            sc.k += prod + sk + e * dz;
            if i == 0 {
                let ew = ke.wall_dissipation(k, self.z_p);
                let c0 = ke.c2 * dz * ew * ew / k;
                r[ie(0)] = c0 * (ew.ln() - x[ie(0)]);
                sc.e += c0;
            } else {
                let t = e / k;
                r[ie(i)] = upper[2] - lower[2] + t * (ke.c1 * prod + ke.c_fe * sk - ke.c2 * e * dz);
                sc.e += t * (ke.c1 * prod + ke.c_fe * sk + ke.c2 * e * dz);
            }
            lower = upper;
        }
        sc
    }

    /// Residual of the steady problem or of a θ-step.
    fn eval(&self, x: &[f64], tr: Option<&Transient<'_>>, r: &mut [f64]) -> Scales {
        let sc = self.residual(x, r);
        if let Some(t) = tr {
            let n = self.cells();
            for i in 0..n {
                let dz = self.grid.widths[i];
                for (j, conservative) in [(iu(i), false), (ik(i), true), (ie(i), true)] {
                    if i == 0 && j == ie(0) {
                        continue; // algebraic wall relation, at the new time
                    }
                    let (a, b) = if conservative {
                        (x[j].exp(), t.x_old[j].exp())
                    } else {
                        (x[j], t.x_old[j])
                    };
                    r[j] = t.theta * r[j] + (1.0 - t.theta) * t.r_old[j] - dz * (a - b) / t.dt;
                }
            }
        }
        sc
    }

    /// Scaled residual norm (-): the sum of Σ|R^u|/(g S0 H'),
    /// Σ|R^k|/Σ(terms of k) and Σ|R^ε|/Σ(terms of ε), each the imbalance
    /// as a fraction of the magnitude of its equation.
    fn norm(&self, r: &[f64], sc: Scales) -> f64 {
        let n = self.cells();
        let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
        for i in 0..n {
            a += r[iu(i)].abs();
            b += r[ik(i)].abs();
            c += r[ie(i)].abs();
        }
        a / self.scale_u + b / sc.k + c / sc.e
    }

    /// Round-off floor of [`KepsSystem::norm`] at x (-): the rounding
    /// error of the fluxes, which are differences of nearly equal values,
    /// 4 ε_mach Σ_f D_f/δ_f (|a_f| + |a_{f−1}|) for a = u, k, ε with their
    /// diffusivities D_f, each scaled as in the norm, plus 8 ε_mach N (as
    /// `System::norm_floor` of the algebraic closures).
    fn norm_floor(&self, x: &[f64], sc: Scales) -> f64 {
        let n = self.cells();
        let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
        for f in 1..n {
            let w = self.weight[f];
            let nut = (1.0 - w) * self.nut_cell(x, f - 1) + w * self.nut_cell(x, f);
            let inv = self.inv_dist[f];
            a += (self.nu + nut) * inv * (x[iu(f)].abs() + x[iu(f - 1)].abs());
            b += (self.nu + nut / self.ke.sigma_k) * inv * (x[ik(f)].exp() + x[ik(f - 1)].exp());
            c += (self.nu + nut / self.ke.sigma_e) * inv * (x[ie(f)].exp() + x[ie(f - 1)].exp());
        }
        4.0 * f64::EPSILON * (a / self.scale_u + b / sc.k + c / sc.e)
            + 8.0 * f64::EPSILON * n as f64
    }

    /// Central-difference Jacobian of [`KepsSystem::eval`] into the CSC
    /// values (three colours per variable: a residual row of cell i sees
    /// only cells i−1, i, i+1).
    fn jacobian(&mut self, x: &[f64], tr: Option<&Transient<'_>>) {
        let n = self.cells();
        let dim = 3 * n;
        let mut xp = x.to_vec();
        let mut rp = vec![0.0; dim];
        let mut rm = vec![0.0; dim];
        let mut vals = std::mem::take(&mut self.values);
        for colour in 0..3 {
            for v in 0..3 {
                let step = |j: usize| -> f64 {
                    if v == 0 {
                        1e-5 * (x[iu(j)].abs() + self.u_star)
                    } else {
                        1e-5
                    }
                };
                for j in (colour..n).step_by(3) {
                    xp[3 * j + v] = x[3 * j + v] + step(j);
                }
                self.eval(&xp, tr, &mut rp);
                for j in (colour..n).step_by(3) {
                    xp[3 * j + v] = x[3 * j + v] - step(j);
                }
                self.eval(&xp, tr, &mut rm);
                for j in (colour..n).step_by(3) {
                    xp[3 * j + v] = x[3 * j + v];
                    let h2 = 2.0 * step(j);
                    let col = 3 * j + v;
                    let mut p = self.col_ptr[col];
                    for i in j.saturating_sub(1)..=(j + 1).min(n - 1) {
                        for w in 0..3 {
                            let row = 3 * i + w;
                            debug_assert_eq!(self.row_idx[p], row);
                            vals[p] = (rp[row] - rm[row]) / h2;
                            p += 1;
                        }
                    }
                }
            }
        }
        self.values = vals;
    }

    /// Solve (−J + diag(mass)/Δτ) δ = r in place (`r` becomes δ), with J
    /// from [`KepsSystem::jacobian`]; `mass_over_dt` = None for plain Newton.
    fn solve(
        &mut self,
        x: &[f64],
        mass_over_dt: Option<f64>,
        r: &mut [f64],
        iteration: usize,
    ) -> Result<(), ColumnError> {
        let n = self.cells();
        let dim = 3 * n;
        let mut a = self.values.clone();
        for v in a.iter_mut() {
            *v = -*v;
        }
        if let Some(m) = mass_over_dt {
            for i in 0..n {
                let dz = self.grid.widths[i];
                for (j, mass) in [
                    (iu(i), dz),
                    (ik(i), dz * x[ik(i)].exp()),
                    (ie(i), if i == 0 { 0.0 } else { dz * x[ie(i)].exp() }),
                ] {
                    // diagonal entry of column j: row j is at offset
                    // 3 (j/3 − lo) + j%3 within the column
                    let cell = j / 3;
                    let lo = cell.saturating_sub(1);
                    let p = self.col_ptr[j] + 3 * (cell - lo) + j % 3;
                    debug_assert_eq!(self.row_idx[p], j);
                    a[p] += mass * m;
                }
            }
        }
        let sym =
            SymbolicSparseColMatRef::new_checked(dim, dim, &self.col_ptr, None, &self.row_idx);
        let mat = SparseColMatRef::new(sym, &a);
        let KepsSystem {
            symbolic,
            numeric,
            mem,
            ..
        } = self;
        let lu = symbolic
            .factorize_numeric_lu(
                numeric,
                mat,
                Par::Seq,
                MemStack::new(mem),
                Default::default(),
            )
            .map_err(|e| match e {
                faer::sparse::linalg::LuError::SymbolicSingular { index } => {
                    ColumnError::Singular {
                        iteration,
                        pivot: index,
                    }
                }
                faer::sparse::linalg::LuError::Generic(_) => ColumnError::Singular {
                    iteration,
                    pivot: 0,
                },
            })?;
        lu.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(r, dim, 1),
            Par::Seq,
            MemStack::new(mem),
        );
        if r.iter().any(|v| !v.is_finite()) {
            return Err(ColumnError::NonFinite {
                what: "k-epsilon Newton step",
                iteration,
            });
        }
        Ok(())
    }

    /// Damping factor that limits the change of ln k and ln ε to
    /// [`MAX_LOG_STEP`].
    fn log_step_limit(d: &[f64]) -> f64 {
        let m = d
            .chunks(3)
            .map(|c| c[1].abs().max(c[2].abs()))
            .fold(0.0, f64::max);
        if m > MAX_LOG_STEP {
            MAX_LOG_STEP / m
        } else {
            1.0
        }
    }

    /// Local-equilibrium start: u of the mixing-length closure with
    /// l = κ (z − z_b) sqrt(1 − z/H) (zero reference at the bed) and the
    /// case's drag, solved on the same grid and shifted so that the wall
    /// function carries its bed stress; k = τ_t/sqrt(C_μ) with τ_t its
    /// turbulent stress (the equilibrium P = ε; the bed stress in the wall
    /// cell; at least 1 % of u*²/sqrt(C_μ)); ε = C_μ^{3/4} k^{3/2}/l with l
    /// at least the surface length κ 0.07 H' in the upper half; the wall
    /// relation in the wall cell.
    fn initial_state(&self, case: &Case) -> Vec<f64> {
        let n = self.cells();
        let ml = case
            .with_overrides(&[
                "turbulence.model=mixing-length",
                &format!("turbulence.zero_reference={}", case.bed.level),
            ])
            .ok();
        let u0 = match &ml {
            Some(c) => {
                let mut u = steady::initial_guess(c, &self.grid);
                if let Ok(mut sys) = crate::system::System::new(c, self.grid.clone()) {
                    let mut v = u.clone();
                    if crate::newton::solve(&mut sys, &mut v, None, 1e-6).is_ok() {
                        u = v;
                    }
                }
                u
            }
            None => vec![0.0; n],
        };
        let ke = &self.ke;
        let zb = self.grid.bottom();
        let h = self.grid.top();
        // shift the profile so that the wall cell carries the start's bed
        // stress through the wall function (the mixing-length start
        // resolves the viscous sublayer inside the wall cell instead)
        let mut u0 = u0;
        // (the mixing length vanishes at the bed face: the flux there is ν0 u_0/z_P)
        let tau0 = self.nu * u0[0] / self.z_p;
        if tau0.is_finite() && tau0 > 0.0 {
            let k_w = tau0 / ke.c_mu.sqrt();
            let u_w = tau0 / ke.wall_friction_factor(k_w, self.z_p, self.nu);
            let shift = u_w - u0[0];
            for u in u0.iter_mut() {
                *u = (*u + shift).max(0.0);
            }
        }
        let l_floor = ke.kappa * ke.surface_fraction * self.height;
        let k_floor = 0.01 * self.scale_u / ke.c_mu.sqrt();
        // turbulent stress of the mixing-length start at the faces: the
        // wall stress at the bed, l² g² inside, 0 at the surface
        let stress = |f: usize| -> f64 {
            if f == 0 {
                tau0.max(0.0)
            } else if f >= n {
                0.0
            } else {
                let zf = self.grid.faces[f];
                let l = physics::closures::mixing_length(zf, ke.kappa, zb, h);
                let g = (u0[f] - u0[f - 1]) * self.inv_dist[f];
                l * l * g * g
            }
        };
        let mut x = vec![0.0; 3 * n];
        for i in 0..n {
            let z = self.grid.centres[i];
            let lm = physics::closures::mixing_length(z, ke.kappa, zb, h);
            let t = if i == 0 {
                stress(0)
            } else {
                0.5 * (stress(i) + stress(i + 1))
            };
            let k = (t / ke.c_mu.sqrt()).max(k_floor);
            // the surface length bounds l only in the upper half (it is
            // the near-surface limit of l_m, not a near-wall one)
            let l = if z - zb > 0.5 * self.height {
                lm.max(l_floor)
            } else {
                lm
            };
            let e = ke.c_mu.powf(0.75) * k.powf(1.5) / l;
            x[iu(i)] = u0[i];
            x[ik(i)] = k.ln();
            x[ie(i)] = e.ln();
        }
        x[ie(0)] = ke.wall_dissipation(x[ik(0)].exp(), self.z_p).ln();
        x
    }

    /// Steady solve by pseudo-transient continuation from `x`.
    fn solve_steady(&mut self, x: &mut [f64], tolerance: f64) -> Result<NewtonReport, ColumnError> {
        let dim = x.len();
        let mut r = vec![0.0; dim];
        let mut d = vec![0.0; dim];
        let mut trial = vec![0.0; dim];
        let mut rt = vec![0.0; dim];
        let sc = self.eval(x, None, &mut r);
        let mut res = self.norm(&r, sc);
        if !res.is_finite() {
            return Err(ColumnError::NonFinite {
                what: "k-epsilon initial residual",
                iteration: 0,
            });
        }
        // pseudo-time step: start at 1 % of the turnover time H'/u*
        let t_turn = self.height / self.u_star;
        let mut dtau = 1e-2 * t_turn;
        let mut history = vec![res];
        let mut stalls = 0usize;
        let mut floor = self.norm_floor(x, sc);
        for it in 0..MAX_PSEUDO_STEPS {
            if res <= tolerance.max(floor) {
                return Ok(NewtonReport {
                    iterations: it,
                    residual: res,
                    history,
                    coarse_iterations: 0,
                });
            }
            self.jacobian(x, None);
            d.copy_from_slice(&r);
            let newton = dtau > 1e12 * t_turn;
            self.solve(x, if newton { None } else { Some(1.0 / dtau) }, &mut d, it)?;
            let alpha = Self::log_step_limit(&d);
            for j in 0..dim {
                trial[j] = x[j] + alpha * d[j];
            }
            let sct = self.eval(&trial, None, &mut rt);
            let res_t = self.norm(&rt, sct);
            if !res_t.is_finite() || res_t > 2.0 * res {
                dtau *= 0.25;
                stalls += 1;
                if stalls > 30 {
                    break;
                }
                history.push(res);
                continue;
            }
            // round-off level: a Newton step that no longer halves a
            // residual within 10 × the floor (or the tolerance)
            if newton && res < 10.0 * tolerance.max(floor) && res_t >= 0.5 * res {
                x.copy_from_slice(&trial);
                let res_final = res.min(res_t);
                history.push(res_t);
                return Ok(NewtonReport {
                    iterations: it + 1,
                    residual: res_final,
                    history,
                    coarse_iterations: 0,
                });
            }
            stalls = 0;
            x.copy_from_slice(&trial);
            floor = self.norm_floor(x, sct);
            std::mem::swap(&mut r, &mut rt);
            // pseudo-time step control: grow by the residual ratio (at
            // least 1.2) after a full step, so a slowly evolving transient
            // does not pin Δτ; halve it after a step cut by the ln k / ln ε
            // limit (the linearisation was poor); a step that more than
            // doubles the residual is rejected above
            let ratio = if alpha < 1.0 {
                0.5
            } else {
                (res / res_t).clamp(1.2, 10.0)
            };
            dtau = (dtau * ratio).min(1e30);
            res = res_t;
            history.push(res);
        }
        Err(ColumnError::NotConverged {
            iterations: history.len(),
            residual: res,
            hint: format!(
                "k-epsilon pseudo-time iteration did not reach column.tolerance = {tolerance:e}; \
                 try more column.cells or a different column.stretching"
            ),
        })
    }

    /// Newton solve of one θ-step in place.
    fn solve_step(
        &mut self,
        x: &mut [f64],
        tr: &Transient<'_>,
        tolerance: f64,
    ) -> Result<usize, ColumnError> {
        let dim = x.len();
        let mut r = vec![0.0; dim];
        let mut d = vec![0.0; dim];
        let mut trial = vec![0.0; dim];
        let mut rt = vec![0.0; dim];
        let sc = self.eval(x, Some(tr), &mut r);
        let mut res = self.norm(&r, sc);
        let mut floor = self.norm_floor(x, sc);
        for it in 0..MAX_STEP_ITERATIONS {
            if res <= tolerance.max(floor) {
                return Ok(it);
            }
            if !res.is_finite() {
                break;
            }
            self.jacobian(x, Some(tr));
            d.copy_from_slice(&r);
            self.solve(x, None, &mut d, it)?;
            let mut alpha = Self::log_step_limit(&d);
            loop {
                for j in 0..dim {
                    trial[j] = x[j] + alpha * d[j];
                }
                let sct = self.eval(&trial, Some(tr), &mut rt);
                let res_t = self.norm(&rt, sct);
                if res_t.is_finite() && res_t <= (1.0 - 1e-4 * alpha) * res {
                    x.copy_from_slice(&trial);
                    floor = self.norm_floor(x, sct);
                    std::mem::swap(&mut r, &mut rt);
                    res = res_t;
                    break;
                }
                alpha *= 0.5;
                if alpha < 1e-6 {
                    // within 10 × the round-off floor counts as converged
                    if res < 10.0 * tolerance.max(floor) {
                        return Ok(it + 1);
                    }
                    return Err(ColumnError::NotConverged {
                        iterations: it + 1,
                        residual: res,
                        hint: "k-epsilon time step: line search stalled".into(),
                    });
                }
            }
        }
        if res <= tolerance.max(floor) {
            return Ok(MAX_STEP_ITERATIONS);
        }
        Err(ColumnError::NotConverged {
            iterations: MAX_STEP_ITERATIONS,
            residual: res,
            hint: "k-epsilon time step did not converge".into(),
        })
    }

    /// One θ-step from `x_old` over `dt` into `x` (start value in `x`),
    /// split into two half steps (recursively, up to 2⁶ parts) when Newton
    /// fails. Returns the Newton iterations.
    fn advance(
        &mut self,
        x: &mut [f64],
        x_old: &[f64],
        dt: f64,
        theta: f64,
        tolerance: f64,
        depth: usize,
    ) -> Result<usize, ColumnError> {
        let mut r_old = vec![0.0; x.len()];
        self.residual(x_old, &mut r_old);
        let tr = Transient {
            x_old,
            r_old: &r_old,
            dt,
            theta,
        };
        match self.solve_step(x, &tr, tolerance) {
            Ok(it) => Ok(it),
            Err(e) if depth >= 6 => Err(e),
            Err(_) => {
                x.copy_from_slice(x_old);
                let mut mid = x_old.to_vec();
                let a = self.advance(&mut mid, x_old, 0.5 * dt, theta, tolerance, depth + 1)?;
                x.copy_from_slice(&mid);
                let b = self.advance(x, &mid, 0.5 * dt, theta, tolerance, depth + 1)?;
                Ok(a + b)
            }
        }
    }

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
        let rho = case.flow.density;
        let nu = self.nu;
        let drag_law = case.drag();
        let cap = n + 1;
        let mut p = Profile {
            z: self.grid.faces.clone(),
            u: Vec::with_capacity(cap),
            dudz: Vec::with_capacity(cap),
            lm: Vec::with_capacity(cap),
            nut: Vec::with_capacity(cap),
            tau_turb: Vec::with_capacity(cap),
            tau_visc: Vec::with_capacity(cap),
            tau_total: Vec::with_capacity(cap),
            drag: Vec::with_capacity(cap),
        };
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
            p.u.push(u);
            p.dudz.push(g);
            p.lm.push(lm);
            p.nut.push(nut);
            p.tau_turb.push(rho * nut * g);
            p.tau_visc.push(rho * nu * g);
            p.tau_total.push(rho * (nut + nu) * g);
            p.drag.push(drag_law.acceleration(z, u));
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

/// The converged steady k-ε solution as a [`Steady`] (profile, summary,
/// k-ε fields).
fn finish(case: &Case, sys: &KepsSystem, x: &[f64], report: NewtonReport) -> Steady {
    let u = KepsSystem::velocities(x);
    let profile = sys.profile(case, x);
    let summary = steady::summarise(case, sys.grid(), &u, &profile, &report);
    Steady {
        profile,
        summary,
        grid: sys.grid().clone(),
        u_cells: u,
        newton: report,
        turbulence: Some(sys.fields(x)),
        state: x.to_vec(),
    }
}

/// Steady k-ε column on `grid` (its near-bed cells merged into the wall
/// cell, [`wall_grid`]).
pub fn solve_steady_keps(case: &Case, grid: Grid) -> Result<Steady, ColumnError> {
    let mut sys = KepsSystem::new(case, &grid)?;
    let mut x = sys.initial_state(case);
    let report = sys.solve_steady(&mut x, case.column.tolerance)?;
    check_finite(&x)?;
    Ok(finish(case, &sys, &x, report))
}

fn check_finite(x: &[f64]) -> Result<(), ColumnError> {
    if x.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ColumnError::NonFinite {
            what: "k-epsilon solution",
            iteration: 0,
        })
    }
}

/// The profile of a stored k-ε state (for [`Spinup::profile_at`]).
pub(crate) fn profile_of_state(case: &Case, grid: &Grid, x: &[f64]) -> Profile {
    // the stored grid is already wall-merged: rebuild the system on it
    // without merging again (a grid whose first cell already satisfies the
    // rule merges nothing)
    match KepsSystem::new(case, grid) {
        Ok(sys) if sys.cells() * 3 == x.len() => sys.profile(case, x),
        _ => Profile::from_cells(case, grid, &KepsSystem::velocities(x)),
    }
}

/// Surface velocity of a stored k-ε state (m/s).
fn surface_of_state(sys: &KepsSystem, x: &[f64]) -> f64 {
    sys.surface_velocity(x)
}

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

#[cfg(test)]
mod tests {
    use super::*;

    /// The coloured central-difference Jacobian equals a plain
    /// column-by-column central difference of the residual.
    #[test]
    fn coloured_jacobian_matches_plain_differences() {
        let case = Case::paper()
            .with_overrides(&["turbulence.model=k-epsilon", "column.cells=16"])
            .unwrap();
        let grid = Grid::for_case(&case);
        let mut sys = KepsSystem::new(&case, &grid).unwrap();
        let n = sys.cells();
        let x = sys.initial_state(&case);
        sys.jacobian(&x, None);
        let dim = 3 * n;
        let mut rp = vec![0.0; dim];
        let mut rm = vec![0.0; dim];
        for col in 0..dim {
            let h = if col % 3 == 0 {
                1e-5 * (x[col].abs() + sys.u_star)
            } else {
                1e-5
            };
            let mut xp = x.clone();
            xp[col] += h;
            sys.eval(&xp, None, &mut rp);
            xp[col] -= 2.0 * h;
            sys.eval(&xp, None, &mut rm);
            for row in 0..dim {
                let fd = (rp[row] - rm[row]) / (2.0 * h);
                let stored = (sys.col_ptr[col]..sys.col_ptr[col + 1])
                    .find(|&p| sys.row_idx[p] == row)
                    .map(|p| sys.values[p]);
                match stored {
                    Some(v) => assert!(
                        (v - fd).abs() <= 1e-9 * (1.0 + fd.abs()),
                        "({row},{col}): {v} vs {fd}"
                    ),
                    None => assert!(fd == 0.0, "({row},{col}) outside the pattern: {fd}"),
                }
            }
        }
    }

    /// The wall grid puts the wall-cell centre at z_P u*/ν0 >= 30 and keeps
    /// the drag-zone top as a face.
    #[test]
    fn wall_cell_in_the_log_layer() {
        let case = Case::paper()
            .with_overrides(&["turbulence.model=k-epsilon"])
            .unwrap();
        let (g, m) = wall_grid(&case, &Grid::for_case(&case));
        let zp = g.centres[0] - g.bottom();
        assert!(
            zp * case.shear_velocity() / case.flow.viscosity >= 30.0,
            "{zp}"
        );
        assert!(m > 1);
        assert!(g.faces.contains(&case.drag_top()));
        assert_eq!(g.cells(), case.column.cells + 1 - m);
    }
}
