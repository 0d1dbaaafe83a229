//! The named derived quantities of a case: one definition each, called by
//! every crate (docs/architecture.md, "Named derived quantities").

use super::Case;

impl Case {
    /// H' = H − z_b (m): water-column height above the bed.
    pub fn column_height(&self) -> f64 {
        self.flow.depth - self.bed.level
    }

    /// u* = sqrt(g S0 (H − z_b)) (m/s): shear velocity at the bed.
    pub fn shear_velocity(&self) -> f64 {
        (self.flow.gravity * self.flow.slope * self.column_height()).sqrt()
    }

    /// Linear shear law of steady uniform flow, τ(z) = ρ g S0 (H − z) (Pa).
    pub fn linear_shear_stress(&self, z: f64) -> f64 {
        self.flow.density * self.flow.gravity * self.flow.slope * (self.flow.depth - z)
    }

    /// h = smoothing_ratio · d_p (m): SPH smoothing length.
    pub fn smoothing_length(&self) -> f64 {
        self.sph.smoothing_ratio * self.sph.particle_spacing
    }

    /// 2h (m): radius of the SPH kernel support (both kernels vanish beyond
    /// it, docs/sph.md §2).
    pub fn support(&self) -> f64 {
        2.0 * self.smoothing_length()
    }

    /// z_b + R_k (m): top of the drag zone (exclusive), [`Bed::drag_top`](super::Bed::drag_top).
    pub fn drag_top(&self) -> f64 {
        self.bed.drag_top()
    }

    /// H − 2h (m): bottom of the surface band, the layer within one kernel
    /// support of the free surface where the SPH kernel is truncated. The
    /// SPH-vs-1-D comparisons (E_u, E_τ, the mid-depth band) use only
    /// z < H − 2h (docs/validation.md §1).
    pub fn surface_band(&self) -> f64 {
        self.flow.depth - self.support()
    }

    /// Wall-particle layers needed to cover the kernel support 2h (at least 3).
    pub fn wall_layers(&self) -> usize {
        ((2.0 * self.sph.smoothing_ratio - 1e-9).ceil() as usize).max(3)
    }
}
