//! [`Params`]: the case as the force passes read it.

use physics::{
    Case, Closure, Drag, DragSpreading, KepsWall, KernelCorrection, PressureGradient, WallKind,
};

/// The case as the SPH model reads it: a flat copy of the values the hot
/// loops use, under the case's names (`sph.pressure_gradient` is
/// `pressure_gradient`, …). The physical constants keep the symbols of the
/// equations in docs/sph.md (d_p, h, c0, ρ0, g, ν0, δ), and every derived
/// value is taken from the case's named derived quantities
/// (`physics::Case::support`, `column_height`, `shear_velocity`;
/// docs/architecture.md, "Named derived quantities"), never recomputed here.
#[derive(Debug, Clone, Copy)]
pub struct Params {
    /// d_p (m): `sph.particle_spacing`.
    pub dp: f64,
    /// h (m): [`Case::smoothing_length`].
    pub h: f64,
    /// 2h (m): the kernel support, [`Case::support`].
    pub support: f64,
    /// c0 (m/s): `sph.sound_speed`.
    pub c0: f64,
    /// ρ0 (kg/m³): `flow.density`.
    pub rho0: f64,
    /// g (m/s²): `flow.gravity`.
    pub g: f64,
    /// S0 (-): `flow.slope`.
    pub slope: f64,
    /// H (m): free surface, `flow.depth`.
    pub depth: f64,
    /// z_b (m): bed, `bed.level`.
    pub bed: f64,
    /// H − z_b (m): [`Case::column_height`].
    pub column_height: f64,
    /// u* = √(g S0 (H − z_b)) (m/s): [`Case::shear_velocity`].
    pub shear_velocity: f64,
    /// ν0 (m²/s): `flow.viscosity`.
    pub nu0: f64,
    /// η² = (0.1 h)² (m²).
    pub eta2: f64,
    /// δ of δ-SPH (-): `sph.density_diffusion`.
    pub delta: f64,
    /// Shifting coefficient A (-): `sph.shifting`.
    pub shifting: f64,
    /// Courant number (-): `sph.cfl`.
    pub cfl: f64,
    /// L (m): `sph.length`.
    pub length: f64,
    /// Pressure-gradient scheme: `sph.pressure_gradient`.
    pub pressure_gradient: PressureGradient,
    /// β (-): `sph.split_fraction`, the share of the hydrostatic pressure
    /// removed; 0 unless the scheme is hydrostatic-split.
    pub split_fraction: f64,
    /// Bonet–Lok correction of the pressure term: `sph.kernel_correction`.
    pub kernel_correction: KernelCorrection,
    /// Wall treatment: `sph.wall`.
    pub wall: WallKind,
    /// Turbulence closure.
    pub closure: Closure,
    /// Bed drag.
    pub drag: Drag,
    /// Where the drag acts: `sph.drag_spreading` (B.8).
    pub drag_spreading: DragSpreading,
    /// Where the k-ε wall function sits: `sph.keps_wall` (E.5).
    pub keps_wall: KepsWall,
}

impl Params {
    /// Resolve from a case.
    pub fn of(case: &Case) -> Params {
        let h = case.smoothing_length();
        Params {
            dp: case.sph.particle_spacing,
            h,
            support: case.support(),
            c0: case.sph.sound_speed,
            rho0: case.flow.density,
            g: case.flow.gravity,
            slope: case.flow.slope,
            depth: case.flow.depth,
            bed: case.bed.level,
            column_height: case.column_height(),
            shear_velocity: case.shear_velocity(),
            nu0: case.flow.viscosity,
            eta2: 0.01 * h * h,
            delta: case.sph.density_diffusion,
            shifting: case.sph.shifting,
            cfl: case.sph.cfl,
            length: case.sph.length,
            pressure_gradient: case.sph.pressure_gradient,
            split_fraction: if case.sph.pressure_gradient == PressureGradient::HydrostaticSplit {
                case.sph.split_fraction
            } else {
                0.0
            },
            kernel_correction: case.sph.kernel_correction,
            wall: case.sph.wall,
            closure: case.closure(),
            drag: case.drag(),
            drag_spreading: case.sph.drag_spreading,
            keps_wall: case.sph.keps_wall,
        }
    }

    /// Is the pressure term Bonet–Lok corrected (`sph.kernel_correction =
    /// "pressure"`)?
    #[inline(always)]
    pub fn corrects_pressure(&self) -> bool {
        self.kernel_correction == KernelCorrection::Pressure
    }

    /// Equation of state P = c0² (ρ − ρ0) (Pa), paper eq 10.
    #[inline(always)]
    pub fn pressure(&self, rho: f64) -> f64 {
        self.c0 * self.c0 * (rho - self.rho0)
    }

    /// Hydrostatic density ρ0 + ρ0 g (H − z)/c0² (kg/m³).
    #[inline(always)]
    pub fn hydrostatic_density(&self, z: f64) -> f64 {
        self.rho0 + self.rho0 * self.g * (self.depth - z) / (self.c0 * self.c0)
    }
}
