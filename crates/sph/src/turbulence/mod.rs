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
//! or, with `sph.keps_wall = "wall-cell"`, the column's wall cell: y_P = 30 ν0/u*,
//!     wall layer z_a − z_b < 2 y_P ((E.5) there), and above it images b' at
//!     z = 2 z_w − z_b about z_w = z_b + y_P (of the particles above z_w, a too):
//!     ε_b' = 2 ε_P(k_b) − ε_b, ε_P(k) = u_k³/(κ y_P)  (ε = ε_P at z_w, K3)      (E.6)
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

use physics::closures::WALL_CELL_YPLUS;
use physics::{Closure, Drag, KEpsilon, KepsWall};

use crate::forces::Params;

#[cfg(test)]
mod tests;
mod transport;

pub use transport::{advance, Inputs};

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
    /// Height above the bed below which (E.5) applies (m): d_p, or 2 y_P
    /// with the wall cell.
    pub wall_layer: f64,
    /// Where the wall function sits (`sph.keps_wall`).
    pub keps_wall: KepsWall,
    /// y_P = 30 ν0/u* (m): the centre of the column's wall cell above the bed (E.6).
    pub wall_height: f64,
    /// u* = sqrt(g S0 H') (m/s), the seed scale of a rest start.
    pub shear_velocity: f64,
    /// H' = H − z_b (m).
    pub column_height: f64,
}

impl Model {
    /// The k-ε model of these parameters, `None` for the other closures.
    pub fn of(prm: &Params) -> Option<Model> {
        let Closure::KEpsilon(ke) = prm.closure else {
            return None;
        };
        let wall_height = WALL_CELL_YPLUS * prm.nu0 / prm.shear_velocity;
        Some(Model {
            ke,
            drag: prm.drag,
            bed: prm.bed,
            depth: prm.depth,
            nu0: prm.nu0,
            eta2: prm.eta2,
            support: prm.support,
            wall_layer: match prm.keps_wall {
                KepsWall::FirstRow => prm.dp,
                KepsWall::WallCell => 2.0 * wall_height,
            },
            keps_wall: prm.keps_wall,
            wall_height,
            shear_velocity: prm.shear_velocity,
            column_height: prm.column_height,
        })
    }

    /// Is a particle at z in the wall layer of (E.5)?
    #[inline]
    pub fn in_wall_layer(&self, z: f64) -> bool {
        z - self.bed < self.wall_layer
    }

    /// z_w = z_b + y_P (m), the plane of the ε images of (E.6).
    #[inline]
    pub fn wall_plane(&self) -> f64 {
        self.bed + self.wall_height
    }

    /// Does a particle at z take the ε images of the wall cell (E.6): at or
    /// above z_w and within 2h of it, with `sph.keps_wall = "wall-cell"`?
    #[inline]
    pub fn sees_wall_cell(&self, z: f64) -> bool {
        self.keps_wall == KepsWall::WallCell
            && z >= self.wall_plane()
            && z - self.wall_plane() < self.support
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
        let k = (l * l * dudz * dudz / ke.c_mu.sqrt()).max(rest);
        self.start_values(z, k, ke.c_mu.powf(0.75) * k.powf(1.5) / l)
    }

    /// (k, ε) of a start as the particles hold them: at least the floors,
    /// and ε of the wall function (E.5) in the wall layer.
    pub fn start_values(&self, z: f64, k: f64, eps: f64) -> (f64, f64) {
        let k = k.max(K_FLOOR);
        let eps = if self.in_wall_layer(z) {
            self.wall_epsilon(z, k)
        } else {
            eps.max(EPS_FLOOR)
        };
        (k, eps)
    }
}
