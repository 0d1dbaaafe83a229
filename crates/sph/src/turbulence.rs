//! k-ε transport per fluid particle (docs/sph.md §9), the SPH form of the
//! column's k-ε (docs/physics.md §2.1) in the manner of Violeau & Issa
//! (2007): each fluid particle carries k_a and ε_a, ν_t,a = C_μ k_a²/ε_a
//! gives the modelled stress of pass A, and after pass A
//!
//! ```text
//! Dk_a/Dt = L_a[D_k; k] + P_a + S_k,a − ε_a                                   (E.1)
//! Dε_a/Dt = L_a[D_ε; ε] + (ε_a/k_a)(C_1ε P_a + C_fε S_k,a − C_2ε ε_a)         (E.2)
//! L_a[D; φ] = Σ_b V_b (D_a + D_b)(φ_a − φ_b) r_ab·∇_a W_ab/(r_ab² + η²)       (E.3)
//!     D_k = ν0 + ν_t/σ_k,  D_ε = ν0 + ν_t/σ_ε;  b over fluid neighbours and mirror images
//! P_a = (τ_a/ρ_a) : S_a = ν_t,a (∂u/∂z)² in pure shear          (eddy_stress of ∇u_a)
//! S_k,a = C_fk f_d(z_a) |u_a|³                                   drag zone (K5)
//! free surface z = H, images b' at z = 2H − z_b (b = a too):
//!     k_b' = k_b (no flux),  ε_b' = 2 ε_s(k_b) − ε_b  (ε = ε_s at H, K4)          (E.4)
//! bed z = z_b, images at 2 z_b − z_b for k only (no k flux through the bed, K3)
//! wall layer z_a − z_b < d_p (the first particle row), y = z_a − z_b:
//!     P_a = τ_w²/(κ u_k y),  τ_w from the wall function (K2),  ε_a = u_k³/(κ y)  (E.5)
//! ```
//!
//! (E.3) is the Morris et al. (1997) form the Lo–Shao viscous term (B.3)
//! uses, a consistent Laplacian of φ with a variable diffusivity. The wall
//! particles take no part: their k and ε would be boundary values the bed
//! condition replaces. The momentum wall is the same no-slip Adami wall as
//! for every closure (the stress of the first row is its own ν_t at its
//! resolved shear), so only k and ε see the wall function.
//!
//! Time stepping, once per step with the rates of φ^n (the k-ε time
//! scales k/ε ≥ 10⁻² s are far above dt ≈ 10⁻⁴ s): the sinks implicit, so
//! that k and ε stay positive for any dt,
//!
//! ```text
//! k^{n+1} = (k + dt (L[D_k; k] + P + S_k)) / (1 + dt ε/k)
//! ε^{n+1} = (ε + dt (L[D_ε; ε] + (ε/k)(C_1ε P + C_fε S_k))) / (1 + dt C_2ε ε/k)
//! ```
//! floored at [`K_FLOOR`] and [`EPS_FLOOR`] (a strongly negative diffusion
//! term could otherwise make the numerator negative; the floors are never
//! reached in the verified runs).
//!
//! Every particle's rates come from its own neighbours in the gather order,
//! so results are bit-identical for any thread count.

use physics::{Closure, Drag, KEpsilon};
use rayon::prelude::*;

use crate::forces::{for_each_pair, Fields, Params};
use crate::kernel::Kernel;
use crate::neighbours::Grid;
use crate::particles::{par_chunks, Kind, Particles, CHUNK};

/// Smallest k (m²/s²) after an update.
pub const K_FLOOR: f64 = 1e-12;
/// Smallest ε (m²/s³) after an update.
pub const EPS_FLOOR: f64 = 1e-15;
/// Turbulence of a start without k-ε fields where the start is at rest:
/// k = (s u*)²/sqrt(C_μ) with this s (the column's rest seed,
/// docs/column.md §7).
pub const REST_SEED: f64 = 0.01;

/// The k-ε model of an SPH run: the constants, the drag zone and the
/// geometry of the boundary conditions.
#[derive(Debug, Clone, Copy)]
pub struct Model {
    /// Constants, wall functions, surface and drag-zone terms.
    pub ke: KEpsilon,
    /// The drag zone (f_d of S_k).
    pub drag: Drag,
    /// z_b (m): the bed.
    pub bed: f64,
    /// H (m): the free surface.
    pub depth: f64,
    /// ν0 (m²/s).
    pub nu0: f64,
    /// η² (m²) of (E.3).
    pub eta2: f64,
    /// 2h (m).
    pub support: f64,
    /// Height above the bed below which (E.5) applies (m): d_p.
    pub wall_layer: f64,
    /// u* = sqrt(g S0 H') (m/s), the seed scale of a rest start.
    pub shear_velocity: f64,
}

impl Model {
    /// The k-ε model of these parameters, `None` for the other closures.
    pub fn of(prm: &Params) -> Option<Model> {
        let Closure::KEpsilon(ke) = prm.closure else {
            return None;
        };
        Some(Model {
            ke,
            drag: prm.drag,
            bed: prm.bed,
            depth: prm.depth,
            nu0: prm.nu0,
            eta2: prm.eta2,
            support: 2.0 * prm.h,
            wall_layer: prm.dp,
            shear_velocity: (prm.g * prm.slope * (prm.depth - prm.bed)).sqrt(),
        })
    }

    /// H' = H − z_b (m).
    fn height(&self) -> f64 {
        self.depth - self.bed
    }

    /// Is a particle at z in the wall layer of (E.5)?
    #[inline]
    pub fn in_wall_layer(&self, z: f64) -> bool {
        z - self.bed < self.wall_layer
    }

    /// ε of a wall-layer particle at z with turbulent energy k (E.5).
    #[inline]
    pub fn wall_epsilon(&self, z: f64, k: f64) -> f64 {
        self.ke.wall_dissipation(k, z - self.bed).max(EPS_FLOOR)
    }

    /// Start values (k, ε) at z where no k-ε fields are given: the local
    /// equilibrium P = ε of the shear `dudz` with the closure's
    /// equilibrium length l (Closure::length), k = l² (∂u/∂z)²/sqrt(C_μ),
    /// ε = C_μ^{3/4} k^{3/2}/l, but at least the rest seed of
    /// [`REST_SEED`]; (E.5) in the wall layer.
    pub fn seed(&self, z: f64, dudz: f64) -> (f64, f64) {
        let ke = &self.ke;
        let l = Closure::KEpsilon(*ke)
            .length(z)
            .max(ke.kappa * 0.5 * self.wall_layer);
        let rest = (REST_SEED * self.shear_velocity).powi(2) / ke.c_mu.sqrt();
        let k = (l * l * dudz * dudz / ke.c_mu.sqrt()).max(rest).max(K_FLOOR);
        let eps = if self.in_wall_layer(z) {
            self.wall_epsilon(z, k)
        } else {
            (ke.c_mu.powf(0.75) * k.powf(1.5) / l).max(EPS_FLOOR)
        };
        (k, eps)
    }
}

/// Advance k and ε of every fluid particle by dt (module docs), with the
/// fields of pass A on the current positions (∇u, V). `next` is scratch
/// space (kept to reuse its memory).
#[allow(clippy::too_many_arguments)]
pub fn advance<K: Kernel>(
    kern: K,
    m: &Model,
    grid: &Grid,
    pt: &mut Particles,
    f: &Fields,
    dt: f64,
    next: &mut Vec<[f64; 2]>,
) {
    let n = pt.len();
    next.clear();
    next.resize(n, [0.0; 2]);
    {
        let pt = &*pt;
        par_chunks([&mut next[..]], n, CHUNK).for_each(|(lo, [out])| {
            for (i, o) in out.iter_mut().enumerate() {
                let a = lo + i;
                *o = if pt.kind[a] == Kind::Fluid {
                    updated(kern, m, grid, pt, f, a, dt)
                } else {
                    [pt.k[a], pt.eps[a]]
                };
            }
        });
    }
    let nr = &*next;
    par_chunks([&mut pt.k, &mut pt.eps], n, CHUNK).for_each(|(lo, [k, e])| {
        for i in 0..k.len() {
            [k[i], e[i]] = nr[lo + i];
        }
    });
}

/// (k, ε) of fluid particle a after dt (module docs).
#[inline]
fn updated<K: Kernel>(
    kern: K,
    m: &Model,
    grid: &Grid,
    pt: &Particles,
    f: &Fields,
    a: usize,
    dt: f64,
) -> [f64; 2] {
    let ke = &m.ke;
    let (ka, ea) = (pt.k[a], pt.eps[a]);
    let za = pt.z[a];
    let nut_a = ke.eddy_viscosity(ka, ea);
    let (dka, dea) = (m.nu0 + nut_a / ke.sigma_k, m.nu0 + nut_a / ke.sigma_e);
    let s2 = m.support * m.support;
    let top = m.depth - za < m.support;
    let bottom = za - m.bed < m.support;
    let height = m.height();
    // r² F(r)/(r² + η²) of an image at squared distance r2 (0 outside the support)
    let image = |r2: f64| {
        if r2 < s2 {
            r2 * kern.f(r2.sqrt()) / (r2 + m.eta2)
        } else {
            0.0
        }
    };
    let (mut lk, mut le) = (0.0, 0.0);
    for_each_pair(kern, grid, f, a, |b, dx, _dz, r2, fab| {
        if pt.kind[b] != Kind::Fluid {
            return;
        }
        let (kb, eb) = (pt.k[b], pt.eps[b]);
        let nut_b = ke.eddy_viscosity(kb, eb);
        let ck = dka + m.nu0 + nut_b / ke.sigma_k;
        let ce = dea + m.nu0 + nut_b / ke.sigma_e;
        let vb = f.vol[b];
        let w = vb * r2 * fab / (r2 + m.eta2);
        lk += ck * (ka - kb) * w;
        le += ce * (ea - eb) * w;
        if top {
            // the image of b above the surface (E.4)
            let dzi = za + pt.z[b] - 2.0 * m.depth;
            let wi = vb * image(dx * dx + dzi * dzi);
            let es = ke.surface_dissipation(kb, height);
            lk += ck * (ka - kb) * wi;
            le += ce * (ea - (2.0 * es - eb)) * wi;
        }
        if bottom {
            // the image of b below the bed (k only)
            let dzi = za + pt.z[b] - 2.0 * m.bed;
            lk += ck * (ka - kb) * vb * image(dx * dx + dzi * dzi);
        }
    });
    if top {
        // a's own image (its k term is 0)
        let dzi = 2.0 * (za - m.depth);
        let es = ke.surface_dissipation(ka, height);
        le += 2.0 * dea * (ea - (2.0 * es - ea)) * f.vol[a] * image(dzi * dzi);
    }
    let ua = pt.u[a];
    let (s_k, _) = ke.drag_sources(m.drag.coefficient_at(za), ua, ka, ea);
    let wall = m.in_wall_layer(za);
    let p = if wall {
        let y = za - m.bed;
        let tau_w = ke.wall_shear(ua, ka, y, m.nu0);
        ke.wall_production(tau_w, ka, y)
    } else {
        physics::closures::shear_production(nut_a, f.a[a].grad)
    };
    let rate = ea / ka;
    let k1 = ((ka + dt * (lk + p + s_k)) / (1.0 + dt * rate)).max(K_FLOOR);
    let e1 = if wall {
        m.wall_epsilon(za, k1)
    } else {
        let num = ea + dt * (le + rate * (ke.c1 * p + ke.c_fe * s_k));
        (num / (1.0 + dt * ke.c2 * rate)).max(EPS_FLOOR)
    };
    [k1, e1]
}
