//! Turbulence closures, bed drag and the linear shear law (docs/physics.md §2–4).
//!
//! Both solvers call these functions; nothing here knows about grids or
//! particles.
//!
//! ```text
//! mixing length (Nezu–Rodi, zero reference z_m):
//!     l_m(z) = κ (z − z_m) sqrt(1 − z/H)      z_m < z < H,   0 otherwise     (1.1)
//! turbulent shear stress:
//!     τ_xz = ρ l² |∂u/∂z| ∂u/∂z                                             (1.2)
//! drag acceleration in the drag zone z_b <= z < z_b + R_k:
//!     τ_d/ρ = −(C_d / (2 d_s)) |u| u                                          (1.3)
//! SPS-Smagorinsky:
//!     ν_t = (C_s Δ)² |S|,  |S| = sqrt(2 S_ij S_ij)
//!     τ_ij/ρ = 2 ν_t (S_ij − S_kk δ_ij / 3) − (2/3) C_I Δ² |S|² δ_ij          (1.4)
//! standard k-ε (Launder & Spalding 1974), docs/physics.md §2.1:
//!     ν_t = C_μ k²/ε                                                         (1.5)
//!     wall functions, free-surface ε and drag-zone sources: [`KEpsilon`]
//! ```

use crate::case::{Case, TurbulenceModel};

/// A turbulence closure with its constants resolved from a case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Closure {
    /// Nezu–Rodi mixing length, eq (1.1).
    MixingLength {
        /// κ (-).
        kappa: f64,
        /// z_m (m): zero reference.
        zero_reference: f64,
        /// H (m): free-surface level.
        depth: f64,
    },
    /// SPS-Smagorinsky, eq (1.4).
    Sps {
        /// C_s (-).
        smagorinsky: f64,
        /// Δ (m): filter width (= d_p).
        filter_width: f64,
        /// C_I (-).
        ci: f64,
    },
    /// No turbulence stress.
    Laminar,
    /// Standard k-ε, eq (1.5): ν_t comes from the transported k and ε, so
    /// it has no algebraic length scale: the column solves k and ε per
    /// cell (docs/column.md §7), SPH per particle (docs/sph.md §9), and the
    /// stress is [`eddy_stress`] of that ν_t. [`Closure::length`] gives its
    /// local-equilibrium limit, used for start values only.
    KEpsilon(KEpsilon),
}

// The closure and the drag law of a case are defined here, beside the
// laws, so that the case schema (case/) does not depend on the closures:
// the dependency runs one way, closures -> case.
impl Case {
    /// The turbulence closure of this case.
    pub fn closure(&self) -> Closure {
        Closure::from_case(self)
    }

    /// The bed-drag law of this case.
    pub fn drag(&self) -> Drag {
        Drag::from_case(self)
    }
}

impl Closure {
    /// The closure of a case (Δ = sph.particle_spacing for SPS).
    pub fn from_case(case: &Case) -> Closure {
        let t = &case.turbulence;
        match t.model {
            TurbulenceModel::MixingLength => Closure::MixingLength {
                kappa: t.kappa,
                zero_reference: t.zero_reference,
                depth: case.flow.depth,
            },
            TurbulenceModel::Sps => Closure::Sps {
                smagorinsky: t.smagorinsky,
                filter_width: case.sph.particle_spacing,
                ci: t.ci,
            },
            TurbulenceModel::Laminar => Closure::Laminar,
            TurbulenceModel::KEpsilon => Closure::KEpsilon(KEpsilon {
                wall: case.bed.level,
                depth: case.flow.depth,
                ..KEpsilon::standard(t.kappa)
            }),
        }
    }

    /// Length scale l(z) (m) of the 1-D (pure shear) form of the closure:
    /// the mixing length (1.1), the constant C_s Δ for SPS (in pure shear
    /// |S| = |∂u/∂z| so (1.4) reduces to (1.2) with l = C_s Δ), 0 for laminar.
    pub fn length(&self, z: f64) -> f64 {
        match *self {
            Closure::MixingLength {
                kappa,
                zero_reference,
                depth,
            } => mixing_length(z, kappa, zero_reference, depth),
            Closure::Sps {
                smagorinsky,
                filter_width,
                ..
            } => smagorinsky * filter_width,
            Closure::Laminar => 0.0,
            // local equilibrium (P = ε) of k-ε over a wall at z_b: the
            // log-layer length κ (z − z_b) with the Nezu–Rodi surface damping
            Closure::KEpsilon(ke) => mixing_length(z, ke.kappa, ke.wall, ke.depth),
        }
    }

    /// d l / dz (1/1) of [`Closure::length`] (used by Jacobians; 0 where l is constant).
    pub fn length_derivative(&self, z: f64) -> f64 {
        match *self {
            Closure::MixingLength {
                kappa,
                zero_reference,
                depth,
            } => {
                if z <= zero_reference || z >= depth {
                    0.0
                } else {
                    let s = (1.0 - z / depth).sqrt();
                    kappa * (s - (z - zero_reference) / (2.0 * depth * s))
                }
            }
            _ => 0.0,
        }
    }

    /// Eddy viscosity of pure shear, ν_t = l² |∂u/∂z| (m²/s).
    pub fn eddy_viscosity(&self, z: f64, dudz: f64) -> f64 {
        let l = self.length(z);
        l * l * dudz.abs()
    }

    /// Eddy viscosity ν_t (m²/s) of a 2-D velocity gradient `g` (as in
    /// [`Closure::stress_per_density`]): l² |∂u/∂z| for the mixing length
    /// (and the k-ε equilibrium form), (C_s Δ)² |S| for SPS, 0 for laminar.
    pub fn eddy_viscosity_of(&self, z: f64, g: [f64; 4]) -> f64 {
        match *self {
            Closure::Sps {
                smagorinsky,
                filter_width,
                ..
            } => {
                let [sxx, sxz, szz] = strain_rate(g);
                let l = smagorinsky * filter_width;
                l * l * (2.0 * (sxx * sxx + szz * szz + 2.0 * sxz * sxz)).sqrt()
            }
            Closure::Laminar => 0.0,
            _ => self.eddy_viscosity(z, g[1]),
        }
    }

    /// Turbulent shear stress per unit density, τ_xz/ρ = l² |∂u/∂z| ∂u/∂z (m²/s²), eq (1.2).
    pub fn shear_stress_per_density(&self, z: f64, dudz: f64) -> f64 {
        self.eddy_viscosity(z, dudz) * dudz
    }

    /// Full 2-D modelled stress per unit density, `[τ_xx, τ_xz, τ_zz]/ρ`
    /// (m²/s²), from the velocity gradient `g = [∂u/∂x, ∂u/∂z, ∂w/∂x, ∂w/∂z]`.
    ///
    /// * mixing length: only the xz component, eq (1.2) with ∂u/∂z;
    /// * SPS: eq (1.4), with the deviatoric strain in 3-D convention (S_kk/3)
    ///   as in SPHysics / DualSPHysics;
    /// * laminar: zero.
    pub fn stress_per_density(&self, z: f64, g: [f64; 4]) -> [f64; 3] {
        match *self {
            Closure::MixingLength { .. } => [0.0, self.shear_stress_per_density(z, g[1]), 0.0],
            Closure::Sps {
                smagorinsky,
                filter_width,
                ci,
            } => sps_stress(g, smagorinsky, filter_width, ci),
            Closure::Laminar => [0.0; 3],
            // the local-equilibrium shear stress (start values, callers
            // without k and ε); the solvers use `eddy_stress` of their ν_t
            Closure::KEpsilon(_) => [0.0, self.shear_stress_per_density(z, g[1]), 0.0],
        }
    }
}

/// Nezu–Rodi mixing length with zero reference, eq (1.1) (m).
pub fn mixing_length(z: f64, kappa: f64, zero_reference: f64, depth: f64) -> f64 {
    if z <= zero_reference || z >= depth {
        0.0
    } else {
        kappa * (z - zero_reference) * (1.0 - z / depth).sqrt()
    }
}

/// SPS-Smagorinsky stress per unit density, eq (1.4): `[τ_xx, τ_xz, τ_zz]/ρ`.
pub fn sps_stress(g: [f64; 4], smagorinsky: f64, filter_width: f64, ci: f64) -> [f64; 3] {
    let [sxx, sxz, szz] = strain_rate(g);
    let s2 = 2.0 * (sxx * sxx + szz * szz + 2.0 * sxz * sxz); // |S|² = 2 S_ij S_ij
    let s = s2.sqrt();
    let l = smagorinsky * filter_width;
    let nut = l * l * s;
    let iso = (2.0 / 3.0) * ci * filter_width * filter_width * s2;
    let t = eddy_stress(nut, g);
    [t[0] - iso, t[1], t[2] - iso]
}

/// The strain rate S_ij = ½(∂_j u_i + ∂_i u_j) as `[S_xx, S_xz, S_zz]` (1/s)
/// of the velocity gradient `g = [∂u/∂x, ∂u/∂z, ∂w/∂x, ∂w/∂z]`.
#[inline]
pub fn strain_rate(g: [f64; 4]) -> [f64; 3] {
    [g[0], 0.5 * (g[1] + g[2]), g[3]]
}

/// The Boussinesq stress of an eddy viscosity ν_t per unit density,
/// `[τ_xx, τ_xz, τ_zz]/ρ = 2 ν_t (S_ij − S_kk δ_ij / 3)` (m²/s²), the
/// deviatoric strain in the 3-D convention (S_yy = 0) as for SPS (1.4). The
/// isotropic −(2/3) k δ_ij of k-ε is left to the pressure (docs/sph.md §9).
#[inline]
pub fn eddy_stress(nut: f64, g: [f64; 4]) -> [f64; 3] {
    let [sxx, sxz, szz] = strain_rate(g);
    let trace = (sxx + szz) / 3.0;
    [
        2.0 * nut * (sxx - trace),
        2.0 * nut * sxz,
        2.0 * nut * (szz - trace),
    ]
}

/// Shear production of turbulent kinetic energy per unit mass,
/// P = (τ_ij/ρ) S_ij with the stress of [`eddy_stress`] (m²/s³):
/// ν_t (∂u/∂z)² in pure shear, as in (K1).
#[inline]
pub fn shear_production(nut: f64, g: [f64; 4]) -> f64 {
    let [sxx, sxz, szz] = strain_rate(g);
    let t = eddy_stress(nut, g);
    t[0] * sxx + 2.0 * t[1] * sxz + t[2] * szz
}

/// Smallest wall distance of the k-ε wall-cell centre in wall units of the
/// bed shear velocity, z_P u*/ν0 (-): the bottom of the log layer (the
/// column's wall cell, docs/column.md §7; the SPH `sph.keps_wall =
/// "wall-cell"`, docs/sph.md §9).
pub const WALL_CELL_YPLUS: f64 = 30.0;

/// The standard k-ε model with the open-channel boundary conditions and the
/// drag-zone sources of docs/physics.md §2.1. All quantities per unit
/// density; k (m²/s²), ε (m²/s³).
///
/// ```text
/// ν_t = C_μ k²/ε                                                           (K1)
/// wall functions (Launder & Spalding 1974; Rodi 1993 §4.2), cell centre z_P
/// above the wall, u_k = C_μ^{1/4} k_P^{1/2}, y* = z_P u_k/ν0:
///     τ_w = u_P max(ν0/z_P, κ u_k / ln(E y*))                              (K2)
///     ε_P = u_k³/(κ z_P),   P_P = τ_w²/(κ u_k z_P)                          (K3)
/// free surface (Celik & Rodi 1984; Rodi 1993): ∂k/∂z = 0 and
///     ε_s = C_μ^{3/4} k_s^{3/2} / (κ a H'),   a = 0.07                     (K4)
/// drag zone (Lopez & García 2001), f_d = C_d/(2 d_s):
///     S_k = C_fk f_d |u|³,   S_ε = C_fε (ε/k) S_k                           (K5)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KEpsilon {
    /// C_μ (-).
    pub c_mu: f64,
    /// C_1ε (-).
    pub c1: f64,
    /// C_2ε (-).
    pub c2: f64,
    /// σ_k (-).
    pub sigma_k: f64,
    /// σ_ε (-).
    pub sigma_e: f64,
    /// κ (-) of the wall functions and of the surface condition.
    pub kappa: f64,
    /// E (-): smooth-wall log-law constant, u+ = ln(E y+)/κ.
    pub e_wall: f64,
    /// C_fk (-): share of the drag work that feeds k (eq K5).
    pub c_fk: f64,
    /// C_fε (-): drag-zone ε source coefficient (eq K5).
    pub c_fe: f64,
    /// a (-): surface length scale as a fraction of the depth (eq K4).
    pub surface_fraction: f64,
    /// z_b (m): the wall (only for [`Closure::length`], start values).
    pub wall: f64,
    /// H (m): the free surface (only for [`Closure::length`], start values).
    pub depth: f64,
}

impl KEpsilon {
    /// Launder–Spalding constants C_μ = 0.09, C_1ε = 1.44, C_2ε = 1.92,
    /// σ_k = 1.0, σ_ε = 1.3; E = 9.0 (Rodi 1993); Lopez & García (2001)
    /// C_fk = 1.0, C_fε = 1.33; Celik & Rodi (1984) a = 0.07. The wall and
    /// depth fields are set by [`Closure::from_case`] (0 here).
    pub const fn standard(kappa: f64) -> KEpsilon {
        KEpsilon {
            c_mu: 0.09,
            c1: 1.44,
            c2: 1.92,
            sigma_k: 1.0,
            sigma_e: 1.3,
            kappa,
            e_wall: 9.0,
            c_fk: 1.0,
            c_fe: 1.33,
            surface_fraction: 0.07,
            wall: 0.0,
            depth: 0.0,
        }
    }

    /// The κ of the log layer implied by the ε equation,
    /// κ_ε = sqrt((C_2ε − C_1ε) σ_ε sqrt(C_μ)) (-): 0.4327 for the standard
    /// constants (docs/physics.md §2.1).
    pub fn log_layer_kappa(&self) -> f64 {
        ((self.c2 - self.c1) * self.sigma_e * self.c_mu.sqrt()).sqrt()
    }

    /// ν_t = C_μ k²/ε (m²/s), eq (K1).
    #[inline]
    pub fn eddy_viscosity(&self, k: f64, eps: f64) -> f64 {
        self.c_mu * k * k / eps
    }

    /// u_k = C_μ^{1/4} k^{1/2} (m/s): the velocity scale of the wall functions.
    #[inline]
    pub fn wall_velocity_scale(&self, k: f64) -> f64 {
        self.c_mu.powf(0.25) * k.max(0.0).sqrt()
    }

    /// y* where the linear and the log law meet, y = ln(E y)/κ (-):
    /// 11.27 for κ = 0.41, E = 9. Below it (K2) is the viscous sublayer.
    pub fn sublayer_edge(&self) -> f64 {
        let mut y: f64 = 11.0;
        for _ in 0..50 {
            y = (self.e_wall * y).ln() / self.kappa;
        }
        y
    }

    /// Wall shear stress per unit density τ_w/ρ (m²/s²), eq (K2), with the
    /// sign of u_P: the log law above the sublayer edge, the linear law
    /// ν0 u_P/z_P below it (the two meet there, so τ_w is continuous).
    pub fn wall_shear(&self, u_p: f64, k_p: f64, z_p: f64, nu: f64) -> f64 {
        u_p * self.wall_friction_factor(k_p, z_p, nu)
    }

    /// τ_w / u_P (m/s) of (K2).
    pub fn wall_friction_factor(&self, k_p: f64, z_p: f64, nu: f64) -> f64 {
        let uk = self.wall_velocity_scale(k_p);
        let ystar = z_p * uk / nu;
        let laminar = nu / z_p;
        if ystar <= self.sublayer_edge() {
            laminar
        } else {
            (self.kappa * uk / (self.e_wall * ystar).ln()).max(laminar)
        }
    }

    /// ε_P = u_k³/(κ z_P) (m²/s³) in the wall cell, eq (K3).
    pub fn wall_dissipation(&self, k_p: f64, z_p: f64) -> f64 {
        self.wall_velocity_scale(k_p).powi(3) / (self.kappa * z_p)
    }

    /// P_P = τ_w²/(κ u_k z_P) (m²/s³) in the wall cell, eq (K3).
    pub fn wall_production(&self, tau_w: f64, k_p: f64, z_p: f64) -> f64 {
        let uk = self.wall_velocity_scale(k_p).max(1e-300);
        tau_w * tau_w / (self.kappa * uk * z_p)
    }

    /// ε_s = C_μ^{3/4} k_s^{3/2}/(κ a H') (m²/s³) at the free surface,
    /// eq (K4); `column_height` = H' = H − z_b.
    pub fn surface_dissipation(&self, k_s: f64, column_height: f64) -> f64 {
        self.c_mu.powf(0.75) * k_s.max(0.0).powf(1.5)
            / (self.kappa * self.surface_fraction * column_height)
    }

    /// Drag-zone sources (S_k (m²/s³), S_ε (m²/s⁴)) of eq (K5) for a drag
    /// coefficient f_d (1/m) (0 outside the zone).
    pub fn drag_sources(&self, f_d: f64, u: f64, k: f64, eps: f64) -> (f64, f64) {
        let s_k = self.c_fk * f_d * u.abs().powi(3);
        (s_k, self.c_fe * eps / k * s_k)
    }
}

/// Drag of the bed grains, eq (1.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drag {
    /// f_d = C_d / (2 d_s) (1/m).
    pub coefficient: f64,
    /// z_b (m): bottom of the drag zone.
    pub bottom: f64,
    /// z_b + R_k (m): top of the drag zone (exclusive).
    pub top: f64,
}

impl Drag {
    /// The drag law of a case.
    pub fn from_case(case: &Case) -> Drag {
        Drag {
            coefficient: case.bed.drag_coefficient / (2.0 * case.bed.grain_diameter),
            bottom: case.bed.level,
            top: case.drag_top(),
        }
    }

    /// Is z inside the drag zone z_b <= z < z_b + R_k?
    pub fn in_zone(&self, z: f64) -> bool {
        z >= self.bottom && z < self.top
    }

    /// f_d(z) (1/m): the coefficient inside the zone, 0 outside.
    pub fn coefficient_at(&self, z: f64) -> f64 {
        if self.in_zone(z) {
            self.coefficient
        } else {
            0.0
        }
    }

    /// Drag acceleration −f_d |u| u (m/s²) at height z.
    pub fn acceleration(&self, z: f64, u: f64) -> f64 {
        -self.coefficient_at(z) * u.abs() * u
    }

    /// Fraction of the interval [lo, hi] that lies in the drag zone (for
    /// finite volumes whose cell straddles the zone edge).
    pub fn overlap_fraction(&self, lo: f64, hi: f64) -> f64 {
        if hi <= lo {
            return 0.0;
        }
        let a = lo.max(self.bottom);
        let b = hi.min(self.top);
        ((b - a) / (hi - lo)).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn mixing_length_shape() {
        let c = Case::paper().closure();
        assert_eq!(c.length(-0.004), 0.0); // below z_m
        assert_eq!(c.length(0.05), 0.0); // at the surface
        let z = 0.02;
        assert_relative_eq!(
            c.length(z),
            0.41 * (0.02 + 0.0035) * (1.0f64 - 0.4).sqrt(),
            epsilon = 1e-15
        );
    }

    #[test]
    fn length_derivative_matches_finite_difference() {
        let c = Case::paper().closure();
        for &z in &[0.0, 0.01, 0.03, 0.045] {
            let e = 1e-7;
            let fd = (c.length(z + e) - c.length(z - e)) / (2.0 * e);
            assert_relative_eq!(c.length_derivative(z), fd, max_relative = 1e-6);
        }
    }

    #[test]
    fn sps_reduces_to_constant_mixing_length_in_pure_shear() {
        let case = Case::paper()
            .with_overrides(&["turbulence.model=sps"])
            .unwrap();
        let c = case.closure();
        let dudz = 7.0;
        let t = c.stress_per_density(0.01, [0.0, dudz, 0.0, 0.0]);
        let l = 0.15 * 0.002;
        assert_relative_eq!(t[1], l * l * dudz * dudz, max_relative = 1e-12);
        assert_relative_eq!(
            c.shear_stress_per_density(0.01, dudz),
            t[1],
            max_relative = 1e-12
        );
        // isotropic part: -(2/3) C_I Δ² |S|²
        assert_relative_eq!(
            t[0],
            -(2.0 / 3.0) * 0.0066 * 4e-6 * dudz * dudz,
            max_relative = 1e-12
        );
    }

    #[test]
    fn drag_is_resolution_independent_and_zonal() {
        let d = Case::paper().drag();
        assert_relative_eq!(d.coefficient, 0.5 / 0.048, epsilon = 1e-12);
        assert_eq!(d.acceleration(0.005, 1.0), 0.0);
        assert_relative_eq!(d.acceleration(0.0, -0.5), 0.25 * d.coefficient);
        assert!(d.in_zone(-0.008) && !d.in_zone(0.004));
        assert_relative_eq!(d.overlap_fraction(0.002, 0.006), 0.5);
    }

    /// The k-ε building blocks: standard constants, the log-layer κ they
    /// imply, the wall functions meeting the linear law continuously at the
    /// sublayer edge, local equilibrium of the wall cell, and the
    /// Celik–Rodi surface dissipation.
    #[test]
    fn k_epsilon_constants_and_wall_functions() {
        let case = Case::paper()
            .with_overrides(&["turbulence.model=k-epsilon"])
            .unwrap();
        let Closure::KEpsilon(ke) = case.closure() else {
            panic!("not k-epsilon");
        };
        assert_eq!(
            (ke.c_mu, ke.c1, ke.c2, ke.sigma_k, ke.sigma_e),
            (0.09, 1.44, 1.92, 1.0, 1.3)
        );
        assert_relative_eq!(ke.log_layer_kappa(), 0.43267, max_relative = 1e-4);
        let nu = 1e-6;
        let y0 = ke.sublayer_edge();
        assert_relative_eq!(y0, (ke.e_wall * y0).ln() / ke.kappa, max_relative = 1e-12);
        assert_relative_eq!(y0, 11.2659, max_relative = 1e-4);
        // continuity of τ_w at y* = y0: z_P chosen so that y* = y0 exactly
        let k = 0.01;
        let uk = ke.wall_velocity_scale(k);
        let zp = y0 * nu / uk;
        let below = ke.wall_friction_factor(k, zp * (1.0 - 1e-9), nu);
        let above = ke.wall_friction_factor(k, zp * (1.0 + 1e-9), nu);
        assert_relative_eq!(below, above, max_relative = 1e-6);
        // in the log layer with τ_w = u_k², P = ε (local equilibrium)
        let zp = 100.0 * nu / uk;
        let u = uk / ke.kappa * (ke.e_wall * 100.0f64).ln();
        let tau = ke.wall_shear(u, k, zp, nu);
        assert_relative_eq!(tau, uk * uk, max_relative = 1e-12);
        assert_relative_eq!(
            ke.wall_production(tau, k, zp),
            ke.wall_dissipation(k, zp),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            ke.surface_dissipation(k, 0.058),
            0.09f64.powf(0.75) * 1e-3 / (0.41 * 0.07 * 0.058),
            max_relative = 1e-12
        );
        let (sk, se) = ke.drag_sources(10.0, -0.2, k, 1e-3);
        assert_relative_eq!(sk, 10.0 * 0.008);
        assert_relative_eq!(se, 1.33 * 1e-3 / k * sk);
        // SPH never sees it, but nothing downstream gets a NaN
        assert!(case
            .closure()
            .stress_per_density(0.01, [0.0, 5.0, 0.0, 0.0])
            .iter()
            .all(|v| v.is_finite()));
    }

    #[test]
    fn linear_shear_law() {
        let c = Case::paper();
        assert_relative_eq!(
            c.linear_shear_stress(c.bed.level),
            1000.0 * 9.81 * 0.004 * 0.058
        );
        assert_eq!(c.linear_shear_stress(c.flow.depth), 0.0);
    }
}
