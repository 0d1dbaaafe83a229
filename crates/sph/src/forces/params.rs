//! [`Params`]: the case as the force passes read it.

use physics::{Closure, Drag, PressureGradient, WallKind};

/// Physical and numerical parameters resolved from the case.
#[derive(Debug, Clone, Copy)]
pub struct Params {
    /// d_p (m).
    pub dp: f64,
    /// h (m).
    pub h: f64,
    /// c0 (m/s).
    pub c0: f64,
    /// ρ0 (kg/m³).
    pub rho0: f64,
    /// g (m/s²).
    pub g: f64,
    /// S0 (-).
    pub slope: f64,
    /// H (m): free surface.
    pub depth: f64,
    /// z_b (m): bed.
    pub bed: f64,
    /// ν0 (m²/s).
    pub nu0: f64,
    /// η² = (0.1 h)² (m²).
    pub eta2: f64,
    /// δ of δ-SPH (-).
    pub delta: f64,
    /// Shifting coefficient A (-).
    pub shifting: f64,
    /// Courant number (-).
    pub cfl: f64,
    /// L (m).
    pub length: f64,
    /// Pressure-gradient scheme.
    pub pg: PressureGradient,
    /// β (-): share of the hydrostatic pressure removed (0 unless hydrostatic-split).
    pub split: f64,
    /// Bonet–Lok correction of the pressure term (`sph.kernel_correction`).
    pub kgc: bool,
    /// Wall treatment.
    pub wall: WallKind,
    /// Turbulence closure.
    pub closure: Closure,
    /// Bed drag.
    pub drag: Drag,
}

impl Params {
    /// Resolve from a case.
    pub fn of(case: &physics::Case) -> Params {
        let h = case.smoothing_length();
        Params {
            dp: case.sph.particle_spacing,
            h,
            c0: case.sph.sound_speed,
            rho0: case.flow.density,
            g: case.flow.gravity,
            slope: case.flow.slope,
            depth: case.flow.depth,
            bed: case.bed.level,
            nu0: case.flow.viscosity,
            eta2: 0.01 * h * h,
            delta: case.sph.density_diffusion,
            shifting: case.sph.shifting,
            cfl: case.sph.cfl,
            length: case.sph.length,
            pg: case.sph.pressure_gradient,
            split: if case.sph.pressure_gradient == PressureGradient::HydrostaticSplit {
                case.sph.split_fraction
            } else {
                0.0
            },
            kgc: case.sph.kernel_correction == physics::KernelCorrection::Pressure,
            wall: case.sph.wall,
            closure: case.closure(),
            drag: case.drag(),
        }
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
