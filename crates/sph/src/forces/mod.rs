//! The force evaluation: one wall pass and two parallel passes over the
//! cell-sorted particles, generic over the kernel.
//!
//! Every pass runs, for each particle a, over the contiguous candidate
//! ranges of its stencil ([`Grid::stencil`]) in blocks of [`LANES`]
//! candidates: the kernel factor F_ab is computed for the whole block and
//! set to 0 for candidates outside the support (or past the range), and
//! each sum is kept in `LANES` partial sums combined in a fixed order at the
//! end. The wall pass and pass A gather (a sums its own candidates); pass B
//! is pair-symmetric: a visits the forward half of its stencil (candidates
//! b > a) and gives b its share too, into per-stripe windows added in a
//! fixed order ([`pass_b`]). The arithmetic of a pair is the same whatever
//! the machine; the order of the sums depends only on the particle
//! arrangement, so results are bit-identical for any thread count, and the
//! block loops vectorise (AVX2 where the CPU has it, chosen at run time,
//! with AVX-512VL's 32 registers where present; the same operations in the
//! same order, no fused multiply–add, so the same bits as the SSE2 path).
//!
//! ```text
//! pass W (walls, Adami et al. 2012; fluid neighbours f only):
//!   P_w  = Σ_f (P_f + ρ_f g (z_f − z_w)) W_wf / Σ_f W_wf         (vertical gravity only)   (W.1)
//!   ũ_w  = Σ_f u_f W_wf / Σ_f W_wf,   u_w = 2·0 − ũ_w  (no slip, viscous/stress/gradient)  (W.2)
//!   ρ_w  = ρ0 + P_w / c0²
//! pass A (every fluid particle a; DBC walls for their density):
//!   Dρ_a/Dt = ρ_a Σ_b V_b (u_a − u_b)·∇_a W_ab                          paper eq 8 (A.1)
//!           + 2 δ h c0 Σ_{b fluid} V_b [(ρ_a − ρ_b) + ρ0 g z_ab / c0²] F_ab       δ-SPH (A.2)
//!   ∇u_a    = Σ_b V_b (u_b − u_a) ⊗ ∇_a W_ab     (u_b mirrored for walls)            (A.3)
//!   ∇ρ_a    = Σ_b V_b (ρ_b − ρ_a) ∇_a W_ab,   ∇C_a = Σ_b V_b ∇_a W_ab  (shifting)   (A.4)
//!   τ_a/ρ_a = Closure::stress_per_density(z_a, ∇u_a)                                  (A.5)
//! pass D (every fluid particle a, after pass A; `sph.drag_spreading`):
//!   τ_d,a/ρ_a = −f_d(z_a) |u_a| u_a                                      point (B.1)
//!   τ_d,a/ρ_a = (1/ρ_a) Σ_{b∈Z} W_ab m_b (−f_d |u_b| u_b) / Σ_{c∈Z} V_c W_cb   one-sided (B.8)
//!     Z = the fluid particles in the drag zone z_b ≤ z < z_b + R_k (a = b, c = b included)
//! pass B (every fluid particle a):
//!   Du_a/Dt = Σ_b f_ab + g + τ_d,a/ρ_a                                  paper eq 9 (B.1)
//!   f_ab    = −m_b Π_ab ∇_a W_ab                                       pressure      (B.2)
//!           + m_b 4 ν0 c̄_ab (r_ab·∇_a W_ab) u_ab / ((ρ_a + ρ_b)(r_ab² + η²))   Lo–Shao (B.3)
//!   c̄_ab = ½ (c_a + c_b),  c_a = clamp(2 / tr M_a, 1, 2)   (free-surface factor)   (B.7)
//!           + m_b (τ_a/ρ_a² + τ_b/ρ_b²)·∇_a W_ab                      closure       (B.4)
//!   Π_ab = P_a/ρ_a² + P_b/ρ_b²            (paper)
//!        = (P_b − P_a)/(ρ_a ρ_b)          (difference)
//!        = P̃_a/ρ_a² + P̃_b/ρ_b²,  P̃ = P − ρ0 g (H − z), vertical g → g (ρ0/ρ − 1)  (hydrostatic-split)
//! ```
//! with V_b = m_b/ρ_b, r_ab = r_a − r_b, ∇_a W_ab = r_ab F_ab, η = 0.1 h.
//! The same [`pair_force`] is used by the plane-flux diagnostic.
//!
//! Files: `params.rs` the case as the passes read it ([`Params`]);
//! `block.rs` the block loop and the lane dispatch (`blocks!`, `dispatch!`,
//! `entries!`, shared with the k-ε transport); `wall.rs` pass W; `pass_a.rs`
//! pass A and the Bonet–Lok matrix; `drag.rs` pass D; `pair.rs` the pair force; `pass_b.rs`
//! pass B and its stripes; `tests.rs` the unit tests. This file holds the
//! per-evaluation [`Fields`] and [`prepare`].

mod block;
mod drag;
mod pair;
mod params;
mod pass_a;
mod pass_b;
#[cfg(test)]
mod tests;
mod wall;

use physics::{Closure, PressureGradient, WallKind};
use rayon::prelude::*;

use crate::kernel::Kernel;
use crate::neighbours::{Grid, Segment};
use crate::particles::{par_chunks, Kind, Particles, CHUNK};

use block::lanes_mut;
pub use block::LANES_LIMIT;
pub(crate) use block::{
    blocks, dispatch, entries, lanes, min_image_lanes, padded, total, vector, Block, Vector, IOTA,
};
pub use drag::pass_drag;
pub use pair::pair_force;
use pair::pair_terms;
pub use params::Params;
pub use pass_a::{
    correction_matrix, invert_moment, pass_a, surface_factor, Terms, KGC_FADE_FROM, KGC_FADE_TO,
};
pub use pass_b::{for_each_pair, pass_b, stripes, Form, Window};
pub use wall::pass_wall;

pub use crate::lanes::LANES;
use crate::lanes::{Lanes, Portable};

/// Results of pass A.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PassA {
    /// Dρ/Dt (kg/m³/s).
    pub drho: f64,
    /// [∂u/∂x, ∂u/∂z, ∂w/∂x, ∂w/∂z] (1/s).
    pub grad: [f64; 4],
    /// ∇ρ (kg/m⁴).
    pub grad_rho: [f64; 2],
    /// ∇C (1/m), the concentration gradient of Fickian shifting.
    pub grad_c: [f64; 2],
    /// Bonet–Lok moment matrix M_a as [M_xx, M_xz, M_zz] (C.1).
    pub moment: [f64; 3],
}

/// Acceleration of particle a due to particle b, by kind (m/s²).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairForce {
    /// Pressure term (B.2).
    pub pressure: [f64; 2],
    /// Lo–Shao laminar viscosity (B.3).
    pub laminar: [f64; 2],
    /// Modelled turbulent stress (B.4).
    pub turbulent: [f64; 2],
}

/// Per-evaluation fields, structure of arrays indexed like the particles
/// and padded by [`LANES`] entries (harmless values) so that a block may
/// run past the last particle.
#[derive(Debug, Clone, Default)]
pub struct Fields {
    /// x, z (m): copies of the positions, padded.
    pub x: Vec<f64>,
    /// See `x`.
    pub z: Vec<f64>,
    /// P (Pa): EOS for fluid (and DBC walls), extrapolated for Adami walls.
    pub p: Vec<f64>,
    /// Pressure used in Π_ab (Pa): P, or P − β ρ0 g (H − z) for hydrostatic-split.
    pub pk: Vec<f64>,
    /// pk/ρ² (Pa m⁶/kg²).
    pub pr: Vec<f64>,
    /// ρ (kg/m³) seen by neighbours.
    pub rho: Vec<f64>,
    /// 1/ρ (m³/kg).
    pub inv_rho: Vec<f64>,
    /// Velocity seen in viscous, stress and gradient terms (m/s): own for
    /// fluid, mirrored (Adami) or zero (DBC) for walls.
    pub u: Vec<f64>,
    /// As `u`, vertical (m/s).
    pub w: Vec<f64>,
    /// V = m/ρ (m², per unit width).
    pub vol: Vec<f64>,
    /// m (kg per unit width).
    pub mass: Vec<f64>,
    /// 1 for fluid particles, 0 for walls (a factor, so that the loops
    /// need no branches).
    pub fluid: Vec<f64>,
    /// Results of pass A.
    pub a: Vec<PassA>,
    /// τ/ρ = [τ_xx, τ_xz, τ_zz]/ρ (m²/s²).
    pub stress: Vec<[f64; 3]>,
    /// τ_i/ρ² per component (padded; the closure term of B.4).
    pub ts: [Vec<f64>; 3],
    /// Bonet–Lok matrix L_a = M_a⁻¹ as [L_xx, L_xz, L_zz] per component
    /// (padded; identity for walls, where M_a is near singular, or with the
    /// correction off — then ½(L_a + L_b)∇W is ∇W to the bit).
    pub l: [Vec<f64>; 3],
    /// Free-surface factor of the Lo–Shao term, c_a = 2/tr M_a in [1, 2]
    /// (padded; 1 for walls or without the moment matrix), docs/sph.md §3.
    pub cv: Vec<f64>,
    /// Du/Dt (m/s²), fluid only.
    pub acc: Vec<[f64; 2]>,
    /// τ_d/ρ (m/s²): the bed drag of pass D ([`pass_drag`], B.1 or B.8),
    /// fluid only.
    pub drag: Vec<f64>,
    /// Pass D's V_a of the zone particles (padded; kept to reuse its memory).
    pub zone: Vec<f64>,
    /// Pass D's m_b τ_d,b/ρ_b / S_b (padded; kept to reuse its memory).
    pub share: Vec<f64>,
    /// Pass B's per-stripe sums (kept to reuse their memory).
    pub windows: Vec<Window>,
    /// Pass B's stripe bounds ([`stripes`]).
    pub stripes: Vec<usize>,
    /// Pass B's running work estimate per cell row ([`stripes`]; kept to reuse
    /// its memory).
    pub stripe_work: Vec<u64>,
    /// Height of the lowest fluid particle (m; +∞ if there is none), set by
    /// [`prepare`]: the wall pass and pass B skip what lies below its reach.
    pub lowest_fluid: f64,
    /// Pass W's sums per wall particle, in the order of `walls` (kept to
    /// reuse their memory).
    pub wall_sums: Vec<(f64, f64, f64, f64)>,
    /// The indices of the wall particles in index order (pass W).
    pub walls: Vec<u32>,
}

/// Particles per task of the gather passes: small enough that the tasks
/// balance (the first rows are walls with no work in pass A), large enough
/// that a task costs far more than its scheduling. Any length gives the same
/// bits (each particle's sums are its own).
const PASS_CHUNK: usize = 64;

/// Wall particles per task of the wall pass.
const WALL_CHUNK: usize = 32;

impl Fields {
    /// Assert that every field the gather loops read holds `n + LANES`
    /// values, the bound [`lanes`] relies on.
    fn check(&self, grid: &Grid, n: usize) {
        assert_eq!(grid.len(), n, "grid built for other particles");
        let all = [
            &self.x,
            &self.z,
            &self.mass,
            &self.fluid,
            &self.p,
            &self.pk,
            &self.pr,
            &self.rho,
            &self.inv_rho,
            &self.u,
            &self.w,
            &self.vol,
            &self.ts[0],
            &self.ts[1],
            &self.ts[2],
            &self.l[0],
            &self.l[1],
            &self.l[2],
            &self.cv,
        ];
        for v in all {
            assert!(v.len() >= n + LANES, "unpadded field");
        }
    }
}

/// Copy the positions and masses into the padded fields (start of an
/// evaluation). Padding sits far outside every support.
pub fn prepare(pt: &Particles, f: &mut Fields) {
    let n = pt.len();
    for (v, pad) in [
        (&mut f.x, 0.0),
        (&mut f.z, 1e30),
        (&mut f.mass, 0.0),
        (&mut f.fluid, 0.0),
    ] {
        padded(v, n, pad);
    }
    // copied in parallel; the lowest fluid particle of each chunk, then of
    // the chunks in order
    let lowest: Vec<f64> = par_chunks([&mut f.x, &mut f.z, &mut f.mass, &mut f.fluid], n, CHUNK)
        .map(|(lo, [x, z, mass, fluid])| {
            let hi = lo + x.len();
            x.copy_from_slice(&pt.x[lo..hi]);
            z.copy_from_slice(&pt.z[lo..hi]);
            mass.copy_from_slice(&pt.mass[lo..hi]);
            let mut low = f64::INFINITY;
            for (i, fl) in fluid.iter_mut().enumerate() {
                let is = pt.kind[lo + i] == Kind::Fluid;
                *fl = f64::from(u8::from(is));
                if is {
                    low = low.min(z[i]);
                }
            }
            low
        })
        .collect();
    f.lowest_fluid = lowest.into_iter().fold(f64::INFINITY, f64::min);
    // the Bonet–Lok matrices start as the identity (pass A sets them)
    for (c, v) in f.l.iter_mut().enumerate() {
        padded(v, pt.len(), [1.0, 0.0, 1.0][c]);
    }
    for v in f.ts.iter_mut() {
        padded(v, pt.len(), 0.0);
    }
    padded(&mut f.cv, pt.len(), 1.0);
}
