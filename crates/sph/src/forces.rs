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

use physics::{Closure, Drag, PressureGradient, WallKind};
use rayon::prelude::*;

use crate::kernel::Kernel;
use crate::neighbours::{Grid, Segment};
use crate::particles::{par_chunks, Kind, Particles, CHUNK};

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

/// Pair geometry of one block: x_a − x_b, z_a − z_b, r², and F_ab (0
/// outside the support, for b = a and past the range).
pub(crate) struct Block<V> {
    pub(crate) dx: V,
    pub(crate) dz: V,
    pub(crate) r2: V,
    pub(crate) f: V,
}

/// The four values v[j..j + LANES] of a padded field.
///
/// The gather loops call this for j < n (a segment's start plus a multiple
/// of LANES below its end), and every field they read holds n + LANES
/// values ([`Fields::check`] asserts it before each pass), so the read is
/// in bounds; without the per-block bounds checks the block loop is about a
/// third shorter.
#[inline(always)]
pub(crate) fn lanes(v: &[f64], j: usize) -> &[f64; LANES] {
    debug_assert!(j + LANES <= v.len());
    // SAFETY: j + LANES <= v.len() (see above); [f64; LANES] has the
    // alignment of f64.
    unsafe { &*(v.as_ptr().add(j) as *const [f64; LANES]) }
}

/// The four values v[j..j + LANES] of a window, to store into; as
/// [`lanes`], the caller keeps j + LANES ≤ v.len() (pass B sizes each
/// window to its stripe's farthest forward index plus LANES).
#[inline(always)]
fn lanes_mut(v: &mut [f64], j: usize) -> &mut [f64; LANES] {
    debug_assert!(j + LANES <= v.len());
    // SAFETY: j + LANES <= v.len() (see above); [f64; LANES] has the
    // alignment of f64.
    unsafe { &mut *(v.as_mut_ptr().add(j) as *mut [f64; LANES]) }
}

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

/// `blocks!(s, grid, xs, zs, a, kernel, |j, b| body)`: run `body` for the
/// blocks j, j + 1, …, j + LANES − 1 of every segment of particle a's
/// stencil, with `b: &Block<S::V>` their geometry (F = 0 outside the
/// support, for b = a and past the segment); `kernel(r)` gives F on the
/// lanes (W for the wall pass). A macro, so that the body is inlined into
/// the block loop.
macro_rules! blocks {
    ($s:expr, $grid:expr, $xs:expr, $zs:expr, $a:expr, $kernel:expr, |$j:ident, $b:ident| $body:block) => {{
        let (grid, xs, zs): (&Grid, &[f64], &[f64]) = ($grid, $xs, $zs);
        let st = grid.stencil_of($a, xs[$a], zs[$a], None);
        blocks!(@in st, $s, grid, xs, zs, $a, $kernel, |$j, $b| $body)
    }};
    // the same over the given stencil
    (@in $st:expr, $s:expr, $grid:expr, $xs:expr, $zs:expr, $a:expr, $kernel:expr, |$j:ident, $b:ident| $body:block) => {{
        let s = $s;
        let (grid, xs, zs): (&Grid, &[f64], &[f64]) = ($grid, $xs, $zs);
        let (xa, za) = (s.splat(xs[$a]), s.splat(zs[$a]));
        let s2 = s.splat(grid.support2());
        let zero = s.splat(0.0);
        let period = grid.period();
        let st: crate::neighbours::Stencil = $st;
        for row in st.row_lo..=st.row_hi {
        for run in 0..st.runs() {
            let Segment { start, end, shift } = st.segment(row, run);
            if end <= start {
                continue;
            }
            // minimum image only on domains of fewer than 5 cells
            let image = shift.is_nan();
            let sh = s.splat(if image { 0.0 } else { shift });
            let mut $j = start;
            // lane positions within the segment, against its length
            let mut pos = s.load(&IOTA);
            let len = s.splat((end - start) as f64);
            while $j < end {
                let mut dx = s.sub(xa, s.add(s.load(lanes(xs, $j)), sh));
                if image {
                    dx = min_image_lanes(s, dx, period);
                }
                let dz = s.sub(za, s.load(lanes(zs, $j)));
                let r2 = s.add(s.mul(dx, dx), s.mul(dz, dz));
                let fk = $kernel(s.sqrt(r2));
                let inside = s.and(s.and(s.lt(pos, len), s.lt(r2, s2)), s.gt(r2, zero));
                pos = s.add(pos, s.splat(LANES as f64));
                let blk = Block {
                    dx,
                    dz,
                    r2,
                    f: s.select(inside, fk, zero),
                };
                let $b = &blk;
                $body
                $j += LANES;
            }
        }
        }
    }};
}
pub(crate) use blocks;

/// Minimum image of x distances on the lanes: d − L where d > L/2, d + L
/// where d < −L/2 (as [`Grid::dx`], lane by lane, with no call in the block
/// loop so that its sums stay in registers).
#[inline(always)]
pub(crate) fn min_image_lanes<S: Lanes>(s: S, d: S::V, period: f64) -> S::V {
    let (p, half) = (s.splat(period), s.splat(0.5 * period));
    let above = s.gt(d, half);
    let below = s.lt(d, s.sub(s.splat(0.0), half));
    let d1 = s.select(above, s.sub(d, p), d);
    s.select(below, s.add(d, p), d1)
}

/// Lane positions 0, 1, …, LANES − 1.
pub(crate) const IOTA: [f64; LANES] = {
    let mut v = [0.0; LANES];
    let mut l = 0;
    while l < LANES {
        v[l] = l as f64;
        l += 1;
    }
    v
};

/// Sum of the partial sums of one quantity, in a fixed order.
#[inline(always)]
pub(crate) fn total<S: Lanes>(s: S, v: S::V) -> f64 {
    let v = s.store(v);
    (v[0] + v[1]) + (v[2] + v[3])
}

/// Resize a padded field (n + LANES entries, padding `pad`).
pub(crate) fn padded(v: &mut Vec<f64>, n: usize, pad: f64) {
    v.resize(n + LANES, pad);
    v[n..].iter_mut().for_each(|x| *x = pad);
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

/// The vector lanes this CPU has, best first (checked once).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub(crate) enum Vector {
    /// AVX2 operations with AVX-512VL's 32 registers.
    Wide(crate::lanes::Avx2),
    Avx2(crate::lanes::Avx2),
    None,
}

#[cfg(target_arch = "x86_64")]
pub(crate) fn vector() -> Vector {
    static HAS: std::sync::OnceLock<Vector> = std::sync::OnceLock::new();
    *HAS.get_or_init(|| match crate::lanes::Avx2::new() {
        Some(v) if v.wide_registers() => Vector::Wide(v),
        Some(v) => Vector::Avx2(v),
        None => Vector::None,
    })
}

/// Which code the passes use: 0 = the best this CPU has, 1 = AVX2 with 16
/// registers at most, 2 = portable only (tests compare them; same bits).
pub static LANES_LIMIT: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// `dispatch!(kernel_fn, entry, (args…))`: `kernel_fn(lanes, args…)` with
/// the AVX2 lanes (through the entry points `entry::wide` / `entry::avx2`,
/// compiled with AVX-512VL and AVX2 / with AVX2 only) where the CPU has
/// them, else with the portable lanes. Same bits either way.
macro_rules! dispatch {
    ($plain:ident, $entry:ident, ($($arg:expr),*)) => {{
        #[cfg(target_arch = "x86_64")]
        {
            let limit = LANES_LIMIT.load(std::sync::atomic::Ordering::Relaxed);
            match (vector(), limit) {
                // SAFETY: the tokens exist only if the CPU has the features.
                (Vector::Wide(v), 0) => unsafe { $entry::wide(v, $($arg),*) },
                (Vector::Wide(v) | Vector::Avx2(v), 0 | 1) => unsafe { $entry::avx2(v, $($arg),*) },
                _ => $plain(Portable, $($arg),*),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            $plain(Portable, $($arg),*)
        }
    }};
}
pub(crate) use dispatch;

/// `entries!(module, kernel_fn, (arg: Type, …) -> Out)`: the entry points
/// `module::avx2` (AVX2) and `module::wide` (AVX2 + AVX-512VL registers) of
/// a lane-generic kernel function.
macro_rules! entries {
    ($name:ident, $f:ident, ($($arg:ident: $t:ty),*) -> $out:ty) => {
        entries!($name, $f, [K: Kernel], ($($arg: $t),*) -> $out);
    };
    // with the given generic parameters
    ($name:ident, $f:ident, [$($gen:tt)*], ($($arg:ident: $t:ty),*) -> $out:ty) => {
        #[cfg(target_arch = "x86_64")]
        mod $name {
            use super::*;
            #[target_feature(enable = "avx2")]
            #[allow(clippy::too_many_arguments)]
            pub(super) unsafe fn avx2<$($gen)*>(v: crate::lanes::Avx2, $($arg: $t),*) -> $out {
                $f(v, $($arg),*)
            }
            #[target_feature(enable = "avx2,avx512f,avx512vl")]
            #[allow(clippy::too_many_arguments)]
            pub(super) unsafe fn wide<$($gen)*>(v: crate::lanes::Avx2, $($arg: $t),*) -> $out {
                $f(v, $($arg),*)
            }
        }
    };
}
pub(crate) use entries;

/// Pass W: what every particle shows its neighbours, with the Adami wall
/// extrapolation (W.1–W.2). [`prepare`] must have run for these positions.
pub fn pass_wall<K: Kernel>(k: K, prm: &Params, grid: &Grid, pt: &Particles, f: &mut Fields) {
    let n = pt.len();
    let split = prm.pg == PressureGradient::HydrostaticSplit;
    for v in [
        &mut f.p, &mut f.pk, &mut f.pr, &mut f.u, &mut f.w, &mut f.vol,
    ] {
        padded(v, n, 0.0);
    }
    padded(&mut f.rho, n, prm.rho0);
    padded(&mut f.inv_rho, n, 1.0 / prm.rho0);
    // fluid (and DBC walls): EOS pressure and own state; Adami walls: below
    par_chunks([&mut f.p, &mut f.rho, &mut f.u, &mut f.w], n, CHUNK).for_each(
        |(lo, [p, rho, u, w])| {
            for i in 0..p.len() {
                let a = lo + i;
                (p[i], rho[i], u[i], w[i]) = match (pt.kind[a], prm.wall) {
                    (Kind::Fluid, _) => (prm.pressure(pt.rho[a]), pt.rho[a], pt.u[a], pt.w[a]),
                    (Kind::Wall, WallKind::Dbc) => (prm.pressure(pt.rho[a]), pt.rho[a], 0.0, 0.0),
                    (Kind::Wall, WallKind::Adami) => (0.0, prm.rho0, 0.0, 0.0),
                };
            }
        },
    );
    let adami = prm.wall == WallKind::Adami;
    let mut walls = std::mem::take(&mut f.walls);
    let mut wall = std::mem::take(&mut f.wall_sums);
    walls.clear();
    wall.clear();
    if adami {
        // the wall particles in index order, their sums in parallel (the
        // rows below the lowest fluid particle's hold no fluid: skipped)
        walls.extend((0..n as u32).filter(|&a| pt.kind[a as usize] == Kind::Wall));
        wall.resize(walls.len(), (0.0, 0.0, 0.0, 0.0));
        let fluid_row = grid.row(f.lowest_fluid);
        let fr = &*f;
        fr.check(grid, n);
        wall.par_chunks_mut(WALL_CHUNK)
            .zip(walls.par_chunks(WALL_CHUNK))
            .with_max_len(1)
            .for_each(|(o, ws)| {
                for (o, &a) in o.iter_mut().zip(ws) {
                    let a = a as usize;
                    *o = dispatch!(wall_sums, wall_sums_entry, (k, prm, grid, fr, a, fluid_row));
                }
            });
    }
    // the walls' extrapolated state, then what every particle shows
    let (walls_r, wall_r) = (&walls, &wall);
    par_chunks(
        [
            &mut f.p,
            &mut f.rho,
            &mut f.u,
            &mut f.w,
            &mut f.pk,
            &mut f.inv_rho,
            &mut f.vol,
            &mut f.pr,
        ],
        n,
        CHUNK,
    )
    .for_each(|(lo, [p, rho, u, w, pk, ir, vol, pr])| {
        let mut j = walls_r.partition_point(|&a| (a as usize) < lo);
        for i in 0..p.len() {
            let a = lo + i;
            if adami && pt.kind[a] == Kind::Wall {
                let (sw, sp, su, sv) = wall_r[j];
                j += 1;
                if sw > 0.0 {
                    let pw = sp / sw;
                    p[i] = pw;
                    rho[i] = prm.rho0 + pw / (prm.c0 * prm.c0);
                    u[i] = -su / sw;
                    w[i] = -sv / sw;
                }
            }
            let pv = p[i];
            let pkv = if split {
                pv - prm.split * prm.rho0 * prm.g * (prm.depth - pt.z[a])
            } else {
                pv
            };
            let inv_rho = 1.0 / rho[i];
            pk[i] = pkv;
            ir[i] = inv_rho;
            vol[i] = pt.mass[a] * inv_rho;
            pr[i] = pkv * inv_rho * inv_rho;
        }
    });
    f.walls = walls;
    f.wall_sums = wall;
}

/// Σ_f W, Σ_f (P_f + ρ_f g (z_f − z_w)) W, Σ_f u_f W, Σ_f w_f W over the
/// fluid neighbours of wall particle a (W.1–W.2), from the cell row
/// `fluid_row` up (no fluid below it).
#[inline(always)]
fn wall_sums<S: Lanes, K: Kernel>(
    s: S,
    k: K,
    prm: &Params,
    grid: &Grid,
    f: &Fields,
    a: usize,
    fluid_row: usize,
) -> (f64, f64, f64, f64) {
    let mut acc = [s.splat(0.0); 4];
    let za = s.splat(f.z[a]);
    let g = s.splat(prm.g);
    let st = grid.stencil_of(a, f.x[a], f.z[a], None).from_row(fluid_row);
    blocks!(@in st, s, grid, &f.x, &f.z, a, |r| k.w_lanes(s, r), |j, b| {
        let wk = s.mul(b.f, s.load(lanes(&f.fluid, j)));
        let (p, rho, z) = (
            s.load(lanes(&f.p, j)),
            s.load(lanes(&f.rho, j)),
            s.load(lanes(&f.z, j)),
        );
        let (u, w) = (s.load(lanes(&f.u, j)), s.load(lanes(&f.w, j)));
        acc[0] = s.add(acc[0], wk);
        let ph = s.add(p, s.mul(s.mul(rho, g), s.sub(z, za)));
        acc[1] = s.add(acc[1], s.mul(ph, wk));
        acc[2] = s.add(acc[2], s.mul(u, wk));
        acc[3] = s.add(acc[3], s.mul(w, wk));
    });
    (
        total(s, acc[0]),
        total(s, acc[1]),
        total(s, acc[2]),
        total(s, acc[3]),
    )
}

entries!(wall_sums_entry, wall_sums, (k: K, prm: &Params, grid: &Grid, f: &Fields, a: usize, fluid_row: usize) -> (f64, f64, f64, f64));

/// Pass A: continuity (A.1), δ-SPH (A.2), velocity, density and
/// concentration gradients (A.3–A.4), the moment matrix and its inverse
/// (C.1), and the closure stress (A.5).
///
/// One parallel loop over fixed chunks of particles: each particle's sums,
/// then its L_a, c_a (B.7), τ_a/ρ_a and τ_a/ρ_a² (its own values only: the same bits
/// for any thread count and chunk length).
pub fn pass_a<K: Kernel>(k: K, prm: &Params, grid: &Grid, pt: &Particles, f: &mut Fields) {
    let n = pt.len();
    f.check(grid, n);
    // the padding of f.l, f.ts and f.cv was set by `prepare`; the sums read none
    let mut out = std::mem::take(&mut f.a);
    out.resize(n, PassA::default());
    let mut stress = std::mem::take(&mut f.stress);
    stress.resize(n, [0.0; 3]);
    let mut l = std::mem::take(&mut f.l);
    let mut ts = std::mem::take(&mut f.ts);
    let mut cv = std::mem::take(&mut f.cv);
    let fr = &*f;
    let closure = prm.closure;
    let laminar = matches!(closure, Closure::Laminar);
    {
        let [l0, l1, l2] = &mut l;
        let [t0, t1, t2] = &mut ts;
        par_chunks(
            [
                &mut l0[..],
                &mut l1[..],
                &mut l2[..],
                &mut t0[..],
                &mut t1[..],
                &mut t2[..],
                &mut cv[..],
            ],
            n,
            PASS_CHUNK,
        )
        .zip(out.par_chunks_mut(PASS_CHUNK))
        .zip(stress.par_chunks_mut(PASS_CHUNK))
        .for_each(|(((lo, [l0, l1, l2, t0, t1, t2, cv]), o), st)| {
            for i in 0..o.len() {
                let a = lo + i;
                let fluid = pt.kind[a] == Kind::Fluid;
                o[i] = match pt.kind[a] {
                    Kind::Fluid => match (prm.shifting > 0.0, prm.kgc) {
                        (false, false) => dispatch!(
                            continuity,
                            continuity_entry,
                            (k, prm, grid, fr, a, Terms::<false, false>)
                        ),
                        (false, true) => dispatch!(
                            continuity,
                            continuity_entry,
                            (k, prm, grid, fr, a, Terms::<false, true>)
                        ),
                        (true, false) => dispatch!(
                            continuity,
                            continuity_entry,
                            (k, prm, grid, fr, a, Terms::<true, false>)
                        ),
                        (true, true) => dispatch!(
                            continuity,
                            continuity_entry,
                            (k, prm, grid, fr, a, Terms::<true, true>)
                        ),
                    },
                    Kind::Wall if prm.wall == WallKind::Dbc => {
                        dispatch!(continuity_dbc, continuity_dbc_entry, (k, prm, grid, fr, a))
                    }
                    Kind::Wall => PassA::default(),
                };
                let (lm, c) = if prm.kgc && fluid {
                    (invert_moment(o[i].moment), surface_factor(o[i].moment))
                } else {
                    ([1.0, 0.0, 1.0], 1.0)
                };
                (l0[i], l1[i], l2[i]) = (lm[0], lm[1], lm[2]);
                cv[i] = c;
                st[i] = if fluid && !laminar {
                    match closure {
                        // ν_t of the particle's own k and ε (docs/sph.md §9)
                        Closure::KEpsilon(ke) => physics::closures::eddy_stress(
                            ke.eddy_viscosity(pt.k[a], pt.eps[a]),
                            o[i].grad,
                        ),
                        _ => closure.stress_per_density(pt.z[a], o[i].grad),
                    }
                } else {
                    [0.0; 3]
                };
                let ir = fr.inv_rho[a];
                (t0[i], t1[i], t2[i]) = (st[i][0] * ir, st[i][1] * ir, st[i][2] * ir);
            }
        });
    }
    f.a = out;
    f.stress = stress;
    f.l = l;
    f.ts = ts;
    f.cv = cv;
}

/// Which optional sums pass A takes: the density and concentration
/// gradients (A.4, used by shifting only) and the moment matrix (C.1, used
/// by the kernel-gradient correction only); a type, so that the block loop
/// is compiled without the sums it does not need (those fields stay 0).
#[derive(Debug, Clone, Copy)]
pub struct Terms<const SHIFT: bool, const KGC: bool>;

/// Pass A sums of fluid particle a.
#[inline(always)]
fn continuity<S: Lanes, K: Kernel, const SHIFT: bool, const KGC: bool>(
    s: S,
    k: K,
    prm: &Params,
    grid: &Grid,
    f: &Fields,
    a: usize,
    _terms: Terms<SHIFT, KGC>,
) -> PassA {
    let dcoef = 2.0 * prm.delta * prm.h * prm.c0;
    let hydro = s.splat(prm.rho0 * prm.g / (prm.c0 * prm.c0));
    let (ua, wa, rhoa) = (s.splat(f.u[a]), s.splat(f.w[a]), s.splat(f.rho[a]));
    // div, diff, grad ×4, grad_rho ×2, grad_c ×2, moment ×3
    let mut acc = [s.splat(0.0); 13];
    blocks!(s, grid, &f.x, &f.z, a, |r| k.f_lanes(s, r), |j, b| {
        let (u, w, rho) = (
            s.load(lanes(&f.u, j)),
            s.load(lanes(&f.w, j)),
            s.load(lanes(&f.rho, j)),
        );
        let (vol, fl) = (s.load(lanes(&f.vol, j)), s.load(lanes(&f.fluid, j)));
        let (dx, dz) = (b.dx, b.dz);
        let fv = s.mul(b.f, vol);
        let (gx, gz) = (s.mul(dx, fv), s.mul(dz, fv));
        // continuity: the wall's own (zero) velocity; δ-SPH among fluid only
        let (ub, wb) = (s.mul(u, fl), s.mul(w, fl));
        let diff = s.mul(s.add(s.sub(rhoa, rho), s.mul(hydro, dz)), fv);
        acc[1] = s.add(acc[1], s.mul(fl, diff));
        let div = s.add(s.mul(s.sub(ua, ub), gx), s.mul(s.sub(wa, wb), gz));
        acc[0] = s.add(acc[0], div);
        let (du, dw) = (s.sub(u, ua), s.sub(w, wa));
        acc[2] = s.add(acc[2], s.mul(du, gx));
        acc[3] = s.add(acc[3], s.mul(du, gz));
        acc[4] = s.add(acc[4], s.mul(dw, gx));
        acc[5] = s.add(acc[5], s.mul(dw, gz));
        if SHIFT {
            let drh = s.sub(rho, rhoa);
            acc[6] = s.add(acc[6], s.mul(drh, gx));
            acc[7] = s.add(acc[7], s.mul(drh, gz));
            acc[8] = s.add(acc[8], gx);
            acc[9] = s.add(acc[9], gz);
        }
        if KGC {
            acc[10] = s.sub(acc[10], s.mul(dx, gx));
            acc[11] = s.sub(acc[11], s.mul(dx, gz));
            acc[12] = s.sub(acc[12], s.mul(dz, gz));
        }
    });
    let t = |i: usize| total(s, acc[i]);
    PassA {
        drho: f.rho[a] * t(0) + dcoef * t(1),
        grad: [t(2), t(3), t(4), t(5)],
        grad_rho: [t(6), t(7)],
        grad_c: [t(8), t(9)],
        moment: [t(10), t(11), t(12)],
    }
}

entries!(continuity_entry, continuity, [K: Kernel, const SHIFT: bool, const KGC: bool], (k: K, prm: &Params, grid: &Grid, f: &Fields, a: usize, terms: Terms<SHIFT, KGC>) -> PassA);

/// Dρ/Dt of DBC wall particle a (fluid neighbours only).
#[inline(always)]
fn continuity_dbc<S: Lanes, K: Kernel>(
    s: S,
    k: K,
    _prm: &Params,
    grid: &Grid,
    f: &Fields,
    a: usize,
) -> PassA {
    let mut acc = s.splat(0.0);
    blocks!(s, grid, &f.x, &f.z, a, |r| k.f_lanes(s, r), |j, b| {
        let (u, w) = (s.load(lanes(&f.u, j)), s.load(lanes(&f.w, j)));
        let (vol, fl) = (s.load(lanes(&f.vol, j)), s.load(lanes(&f.fluid, j)));
        let flux = s.add(s.mul(u, b.dx), s.mul(w, b.dz));
        acc = s.sub(acc, s.mul(fl, s.mul(s.mul(flux, b.f), vol)));
    });
    PassA {
        drho: f.rho[a] * total(s, acc),
        ..PassA::default()
    }
}

entries!(continuity_dbc_entry, continuity_dbc, (k: K, prm: &Params, grid: &Grid, f: &Fields, a: usize) -> PassA);

/// Bonet–Lok renormalisation L_a = M_a⁻¹, M_a = Σ_b V_b (r_b − r_a) ⊗ ∇_a W_ab
/// (symmetric 2×2, returned as [L_xx, L_xz, L_zz]) by a plain loop over a's
/// neighbours (the reference for pass A's accumulated matrix), faded to the
/// identity in the kernel-truncated band under the free surface
/// ([`invert_moment`]).                                                 (C.1)
pub fn correction_matrix<K: Kernel>(
    k: K,
    grid: &Grid,
    pt: &Particles,
    f: &Fields,
    a: usize,
) -> [f64; 3] {
    let mut m = [0.0; 3];
    grid.for_each_neighbour(a, &pt.x, &pt.z, |b, dx, dz, r| {
        let fv = k.f(r) * f.vol[b];
        m[0] -= dx * dx * fv;
        m[1] -= dx * dz * fv;
        m[2] -= dz * dz * fv;
    });
    invert_moment(m)
}

/// det M below which the correction is off (the identity): the truncated
/// neighbourhood of the top particle rows (det M ≈ 0.25 at a flat free
/// surface), docs/sph.md §3.
pub const KGC_FADE_FROM: f64 = 0.5;
/// det M from which the correction is whole, L = M⁻¹: a full support
/// (det M = 1 up to the particle disorder).
pub const KGC_FADE_TO: f64 = 0.9;

/// The free-surface factor c = clamp(2 / tr M, 1, 2) of the Lo–Shao term
/// (B.7) from a moment matrix [M_xx, M_xz, M_zz]: 1 on a full support,
/// up to 2 where the kernel is truncated (docs/sph.md §3).
#[inline(always)]
pub fn surface_factor(m: [f64; 3]) -> f64 {
    (2.0 / (m[0] + m[2])).clamp(1.0, 2.0)
}

/// L of a moment matrix [M_xx, M_xz, M_zz] (see [`correction_matrix`]):
/// M⁻¹ where det M ≥ [`KGC_FADE_TO`], the identity where det M ≤
/// [`KGC_FADE_FROM`], and in between I + w (M⁻¹ − I) with the smoothstep
/// w = t² (3 − 2t), t = (det M − 0.5)/(0.9 − 0.5), so that L changes
/// continuously as a particle moves through the truncated band under the
/// free surface. The earlier hard switch (identity below det M = 0.3) kicked
/// the particles crossing it, and the velocity noise it raised carried a
/// resolved stress that left the surface layer 4–7 % slow
/// (docs/validation.md §1, "Whole-column metrics"). Pass A accumulates M
/// in its neighbour loop and calls this.
#[inline(always)]
pub fn invert_moment(m: [f64; 3]) -> [f64; 3] {
    let [mxx, mxz, mzz] = m;
    let det = mxx * mzz - mxz * mxz;
    if det <= KGC_FADE_FROM {
        return [1.0, 0.0, 1.0];
    }
    let l = [mzz / det, -mxz / det, mxx / det];
    if det >= KGC_FADE_TO {
        return l;
    }
    let t = (det - KGC_FADE_FROM) / (KGC_FADE_TO - KGC_FADE_FROM);
    let w = t * t * (3.0 - 2.0 * t);
    [1.0 + w * (l[0] - 1.0), w * l[1], 1.0 + w * (l[2] - 1.0)]
}

/// What one side of a pair contributes to the pair force (one value per
/// lane).
#[derive(Debug, Clone, Copy)]
struct Side<V> {
    mass: V,
    pr: V,
    pk: V,
    inv_rho: V,
    rho: V,
    u: V,
    w: V,
    ts: [V; 3],
    l: [V; 3],
    cv: V,
}

impl Fields {
    /// Particle a on every lane.
    #[inline(always)]
    fn side<S: Lanes>(&self, s: S, a: usize) -> Side<S::V> {
        Side {
            mass: s.splat(self.mass[a]),
            pr: s.splat(self.pr[a]),
            pk: s.splat(self.pk[a]),
            inv_rho: s.splat(self.inv_rho[a]),
            rho: s.splat(self.rho[a]),
            u: s.splat(self.u[a]),
            w: s.splat(self.w[a]),
            ts: [
                s.splat(self.ts[0][a]),
                s.splat(self.ts[1][a]),
                s.splat(self.ts[2][a]),
            ],
            l: [
                s.splat(self.l[0][a]),
                s.splat(self.l[1][a]),
                s.splat(self.l[2][a]),
            ],
            cv: s.splat(self.cv[a]),
        }
    }

    /// Particles j, …, j + LANES − 1 on the lanes.
    #[inline(always)]
    fn sides<S: Lanes>(&self, s: S, j: usize) -> Side<S::V> {
        Side {
            mass: s.load(lanes(&self.mass, j)),
            pr: s.load(lanes(&self.pr, j)),
            pk: s.load(lanes(&self.pk, j)),
            inv_rho: s.load(lanes(&self.inv_rho, j)),
            rho: s.load(lanes(&self.rho, j)),
            u: s.load(lanes(&self.u, j)),
            w: s.load(lanes(&self.w, j)),
            ts: [
                s.load(lanes(&self.ts[0], j)),
                s.load(lanes(&self.ts[1], j)),
                s.load(lanes(&self.ts[2], j)),
            ],
            l: [
                s.load(lanes(&self.l[0], j)),
                s.load(lanes(&self.l[1], j)),
                s.load(lanes(&self.l[2], j)),
            ],
            cv: s.load(lanes(&self.cv, j)),
        }
    }
}

/// Pair force on fluid particle a from neighbour b (B.2–B.4), `dx, dz` =
/// r_a − r_b, `r2` = |r_ab|², `f` = F_ab. The plane-flux diagnostic's entry
/// to [`pair_lanes`], the one definition of the pair force.
#[allow(clippy::too_many_arguments)]
pub fn pair_force(
    prm: &Params,
    fd: &Fields,
    a: usize,
    b: usize,
    dx: f64,
    dz: f64,
    r2: f64,
    f: f64,
) -> PairForce {
    let s = Portable;
    let t = pair_lanes(
        s,
        prm,
        &fd.side(s, a),
        &fd.side(s, b),
        [s.splat(dx), s.splat(dz), s.splat(r2), s.splat(f)],
    );
    PairForce {
        pressure: [t[0][0], t[1][0]],
        laminar: [t[2][0], t[3][0]],
        turbulent: [t[4][0], t[5][0]],
    }
}

/// The pair force (B.2–B.4) of a on every lane, from the lane's b, with
/// `g` = [dx, dz, r², F] (F = 0 makes every term 0): [pressure x, z,
/// laminar x, z, turbulent x, z].
#[inline(always)]
fn pair_lanes<S: Lanes>(
    s: S,
    prm: &Params,
    sa: &Side<S::V>,
    sb: &Side<S::V>,
    g: [S::V; 4],
) -> [S::V; 6] {
    let [dx, dz, r2, f] = g;
    let mf = s.mul(sb.mass, f);
    let diff = prm.pg == PressureGradient::Difference;
    pair_terms(s, prm, diff, sa, sb, dx, dz, r2).map(|t| s.mul(mf, t))
}

/// The terms of the pair force (B.2–B.4) per unit m_b F_ab: f_ab = m_b
/// F_ab × [pressure x, z, laminar x, z, turbulent x, z]. With b's mass and
/// a's exchanged, b gets −(these terms) from a (each term is odd in
/// r_ab or u_ab), except the pressure term of the difference form, which is
/// even (that form does not conserve momentum).
/// `diff`: the difference form of Π_ab (else the symmetric sum); a
/// parameter so that the block loops are compiled once per form.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_terms<S: Lanes>(
    s: S,
    prm: &Params,
    diff: bool,
    sa: &Side<S::V>,
    sb: &Side<S::V>,
    dx: S::V,
    dz: S::V,
    r2: S::V,
) -> [S::V; 6] {
    let pi = if diff {
        s.mul(s.mul(s.sub(sb.pk, sa.pk), sa.inv_rho), sb.inv_rho)
    } else {
        s.add(sa.pr, sb.pr)
    };
    let npi = s.sub(s.splat(0.0), pi);
    // 4 ν0 c̄_ab r² / ((ρ_a + ρ_b)(r² + η²)), c̄_ab of (B.7)
    let num = s.mul(s.splat(4.0 * prm.nu0), r2);
    let den = s.mul(s.add(sa.rho, sb.rho), s.add(r2, s.splat(prm.eta2)));
    let visc = s.mul(s.div(num, den), s.mul(s.splat(0.5), s.add(sa.cv, sb.cv)));
    let t = |i: usize| s.add(sa.ts[i], sb.ts[i]);
    // pressure gradient direction ½(L_a + L_b)∇W (C.1), which keeps the
    // pair force antisymmetric for the symmetric form; ∇W to the bit where
    // L is the identity
    let half = s.splat(0.5);
    let l = |i: usize| s.mul(half, s.add(sa.l[i], sb.l[i]));
    let (lxx, lxz, lzz) = (l(0), l(1), l(2));
    let px = s.add(s.mul(lxx, dx), s.mul(lxz, dz));
    let pz = s.add(s.mul(lxz, dx), s.mul(lzz, dz));
    [
        s.mul(npi, px),
        s.mul(npi, pz),
        s.mul(visc, s.sub(sa.u, sb.u)),
        s.mul(visc, s.sub(sa.w, sb.w)),
        s.add(s.mul(t(0), dx), s.mul(t(1), dz)),
        s.add(s.mul(t(1), dx), s.mul(t(2), dz)),
    ]
}

/// Stripe length of pass B before balancing: the number of stripes is
/// n / this, fixed by the particle count alone (never by the thread count).
fn stripe_len(n: usize) -> usize {
    n.div_ceil(8).max(128)
}

/// Pass B's estimate of a particle's work besides its candidates (which
/// count 1 each): its set-up and the partly filled blocks at the ends of its
/// segments.
const PARTICLE_WORK: u64 = 8;

/// The stripes of pass B: `bounds` becomes 0 = b_0 < b_1 < … < b_S = n, stripe
/// k holding the particles b_k..b_{k+1}. Their number is fixed by the
/// particle count ([`stripe_len`]), their bounds by an estimate of the work,
/// so that they hold about equal work (the first rows are walls with no
/// pairs to give, the last the free surface with few): a particle of cell
/// row r counts [`PARTICLE_WORK`] plus its expected forward candidates, the
/// particles of the rows r + 1 … r + REACH and half of those of row r in
/// one stencil's span of columns (rows taken as uniform along x); the walls
/// below `reach`, which pass B skips, count 0. Stripe k ends where the
/// running estimate reaches k/S of the total. Integers from the particle
/// arrangement only: the order of every sum, and its bits, do not depend on
/// the threads. `work` is scratch space (the running total per row).
pub fn stripes(
    grid: &Grid,
    f: &Fields,
    n: usize,
    reach: f64,
    work: &mut Vec<u64>,
    bounds: &mut Vec<usize>,
) {
    bounds.clear();
    bounds.push(0);
    if n == 0 {
        return;
    }
    let s = n.div_ceil(stripe_len(n)) as u64;
    let (ncx, ncz) = (grid.columns() as u64, grid.rows());
    let span = grid.span() as u64;
    let count = |r: usize| (grid.row_start(r + 1) - grid.row_start(r)) as u64;
    // per particle of row r, in units of 1/(2 ncx) candidates
    let weight = |r: usize| {
        let above: u64 = (r + 1..=r + grid.reach())
            .filter(|&q| q < ncz)
            .map(count)
            .sum();
        2 * PARTICLE_WORK * ncx + 2 * span * above + span * count(r)
    };
    // the first row with a particle pass B does not skip, and how many of
    // its particles it does not skip
    let row0 = grid.row(reach);
    let active0 = (grid.row_start(row0)..grid.row_start(row0 + 1))
        .filter(|&i| f.fluid[i] != 0.0 || f.z[i] >= reach)
        .count() as u64;
    let counted = |r: usize| if r == row0 { active0 } else { count(r) };
    work.clear();
    let mut total = 0u64;
    for r in 0..ncz {
        if r >= row0 {
            total += counted(r) * weight(r);
        }
        work.push(total);
    }
    for k in 1..s {
        let target = k * total / s;
        // the row where the running total reaches the target, and how far in
        let r = work.partition_point(|&w| w < target);
        if r >= ncz || counted(r) == 0 {
            continue;
        }
        let before = if r == 0 { 0 } else { work[r - 1] };
        let o = (target - before).div_ceil(weight(r)).min(counted(r));
        // the uncounted walls of row0 spread evenly among its particles
        let o = if r == row0 && active0 > 0 {
            o * count(r) / active0
        } else {
            o
        };
        let b = grid.row_start(r) + o as usize;
        if b > bounds[bounds.len() - 1] && b < n {
            bounds.push(b);
        }
    }
    bounds.push(n);
}

/// What the pairs of one stripe of pass B give the particles lo.. of
/// their forward halves: Σ f (m/s²) per particle, relative to `lo`.
#[derive(Debug, Clone, Default)]
pub struct Window {
    lo: usize,
    x: Vec<f64>,
    z: Vec<f64>,
}

/// Pass B: the momentum equation (B.1) for every fluid particle,
/// pair-symmetric: each pair of stencil neighbours is visited once, from
/// its lower index (its forward half, [`Grid::forward_segments`]), and
/// gives both particles their share (f_ba = −(m_a/m_b) f_ab, the
/// difference form's pressure term with the other sign). The stripes of
/// [`stripes`] run in parallel, each into its own [`Window`], and the
/// windows are added up in stripe order: bit-identical for any thread
/// count.
pub fn pass_b<K: Kernel>(k: K, prm: &Params, grid: &Grid, pt: &Particles, f: &mut Fields) {
    let split = prm.pg == PressureGradient::HydrostaticSplit;
    let n = pt.len();
    // wall particles whose forward half lies below every fluid particle
    // have no pair to give
    let reach = f.lowest_fluid - grid.support();
    let (mut work, mut bounds) = (
        std::mem::take(&mut f.stripe_work),
        std::mem::take(&mut f.stripes),
    );
    stripes(grid, f, n, reach, &mut work, &mut bounds);
    let mut windows = std::mem::take(&mut f.windows);
    windows.resize_with(bounds.len() - 1, Window::default);
    let fr = &*f;
    fr.check(grid, n);
    let bd = &bounds;
    windows
        .par_iter_mut()
        .enumerate()
        .with_max_len(1)
        .for_each(|(st, w)| {
            let (lo, hi) = (bd[st], bd[st + 1]);
            let end = grid.forward_end(fr.x[hi - 1], fr.z[hi - 1]).max(hi);
            w.lo = lo;
            for v in [&mut w.x, &mut w.z] {
                v.clear();
                v.resize(end - lo + LANES, 0.0);
            }
            if prm.pg == PressureGradient::Difference {
                dispatch!(
                    momentum,
                    momentum_entry,
                    (k, prm, Form::<true>, grid, fr, lo, hi, reach, w)
                );
            } else {
                dispatch!(
                    momentum,
                    momentum_entry,
                    (k, prm, Form::<false>, grid, fr, lo, hi, reach, w)
                );
            }
        });
    // Σ f per particle: the windows that hold it, in stripe order; then
    // the body forces (parallel over fixed chunks of particles, each its own)
    let mut out = std::mem::take(&mut f.acc);
    out.resize(n, [0.0; 2]);
    let ws = &windows;
    out.par_chunks_mut(CHUNK)
        .enumerate()
        .with_max_len(1)
        .for_each(|(c, out)| {
            let (lo, hi) = (c * CHUNK, c * CHUNK + out.len());
            out.iter_mut().for_each(|o| *o = [0.0; 2]);
            for w in ws {
                // window w holds particles w.lo .. w.lo + w.x.len() (clipped to n)
                let (a0, a1) = (w.lo.max(lo), (w.lo + w.x.len()).min(hi));
                for a in a0..a1 {
                    out[a - lo][0] += w.x[a - w.lo];
                    out[a - lo][1] += w.z[a - w.lo];
                }
            }
            for (i, o) in out.iter_mut().enumerate() {
                let a = lo + i;
                if pt.kind[a] != Kind::Fluid {
                    *o = [0.0; 2];
                    continue;
                }
                let gz = if split {
                    prm.g * (prm.split * prm.rho0 / pt.rho[a] - 1.0)
                } else {
                    -prm.g
                };
                o[0] += prm.g * prm.slope + prm.drag.acceleration(pt.z[a], pt.u[a]);
                o[1] += gz;
            }
        });
    f.windows = windows;
    f.stripe_work = work;
    f.stripes = bounds;
    f.acc = out;
}

/// The pressure term of pass B: `Form::<true>` the difference form, else
/// the symmetric one; a type, so that the block loop is compiled once per
/// form (as [`Terms`] for pass A).
#[derive(Debug, Clone, Copy)]
pub struct Form<const DIFF: bool>;

/// The pairs of the forward halves of particles lo..hi into `w` (pass B);
/// wall particles below `reach` are skipped.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn momentum<S: Lanes, K: Kernel, const DIFF: bool>(
    s: S,
    k: K,
    prm: &Params,
    _form: Form<DIFF>,
    grid: &Grid,
    f: &Fields,
    lo: usize,
    hi: usize,
    reach: f64,
    w: &mut Window,
) {
    let diff = DIFF;
    // sign of the pressure term b gets, relative to the other terms
    let back = s.splat(if diff { 1.0 } else { -1.0 });
    for a in lo..hi {
        if f.fluid[a] == 0.0 && f.z[a] < reach {
            continue;
        }
        let mut acc = [s.splat(0.0); 2];
        let sa = f.side(s, a);
        let ma = sa.mass;
        let st = grid.stencil_of(a, f.x[a], f.z[a], Some(a));
        blocks!(@in st, s, grid, &f.x, &f.z, a, |r| k.f_lanes(s, r), |j, b| {
            let sb = f.sides(s, j);
            let t = pair_terms(s, prm, diff, &sa, &sb, b.dx, b.dz, b.r2);
            let (qx, qz) = (s.add(t[2], t[4]), s.add(t[3], t[5]));
            let hx = s.mul(b.f, s.add(t[0], qx));
            let hz = s.mul(b.f, s.add(t[1], qz));
            acc[0] = s.add(acc[0], s.mul(sb.mass, hx));
            acc[1] = s.add(acc[1], s.mul(sb.mass, hz));
            let gx = s.mul(ma, s.mul(b.f, s.sub(s.mul(back, t[0]), qx)));
            let gz = s.mul(ma, s.mul(b.f, s.sub(s.mul(back, t[1]), qz)));
            let i = j - lo;
            let (wx, wz) = (lanes_mut(&mut w.x, i), lanes_mut(&mut w.z, i));
            *wx = s.store(s.add(s.load(wx), gx));
            *wz = s.store(s.add(s.load(wz), gz));
        });
        w.x[a - lo] += total(s, acc[0]);
        w.z[a - lo] += total(s, acc[1]);
    }
}

entries!(momentum_entry, momentum, [K: Kernel, const DIFF: bool], (k: K, prm: &Params, form: Form<DIFF>, grid: &Grid, f: &Fields, lo: usize, hi: usize, reach: f64, w: &mut Window) -> ());

/// Call `g(b, dx, dz, r2, F_ab)` for every neighbour b of particle a (the
/// plane-flux diagnostic), in the gather order.
pub fn for_each_pair<K: Kernel>(
    k: K,
    grid: &Grid,
    f: &Fields,
    a: usize,
    mut g: impl FnMut(usize, f64, f64, f64, f64),
) {
    let s = Portable;
    f.check(grid, grid.len());
    blocks!(s, grid, &f.x, &f.z, a, |r| k.f_lanes(s, r), |j, b| {
        for l in 0..LANES {
            if b.f[l] != 0.0 {
                g(j + l, b.dx[l], b.dz[l], b.r2[l], b.f[l]);
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{CubicSpline, WendlandC2};
    use approx::assert_relative_eq;
    use rand::{Rng, SeedableRng};

    /// The paper case at 4 mm with the fluid particles displaced randomly by
    /// up to `jitter` (m), sorted into cell order, and its grid.
    fn perturbed(jitter: f64, seed: u64) -> (physics::Case, Particles, Grid) {
        let case = physics::Case::paper()
            .with_overrides(&["sph.particle_spacing=0.004", "flow.slope=1e-9"])
            .unwrap();
        let (mut pt, _) = crate::particles::Particles::lattice(&case, &|z| 0.3 * z);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        for i in 0..pt.len() {
            if pt.kind[i] == Kind::Fluid {
                pt.x[i] = (pt.x[i] + rng.gen_range(-jitter..jitter)).rem_euclid(0.2);
                pt.z[i] += rng.gen_range(-jitter..jitter);
                pt.rho[i] += rng.gen_range(-1.0..1.0);
            }
        }
        let h = case.smoothing_length();
        let mut grid = Grid::new(0.2, -0.03, 0.11, 2.0 * h);
        grid.build(&pt.x, &pt.z);
        let order = grid.sorted.clone();
        pt.permute(&order, &mut Vec::new());
        grid.build(&pt.x, &pt.z);
        assert!(grid.is_identity());
        (case, pt, grid)
    }

    /// On a perturbed particle set the difference form gives zero force for
    /// a uniform pressure, the hydrostatic split zero net force for a
    /// hydrostatic one, while the paper form does not.
    #[test]
    fn pressure_schemes_blind_to_background() {
        let (case, pt, grid) = perturbed(0.0005, 7);
        let prm0 = Params::of(&case);
        let k = WendlandC2::new(prm0.h);
        let max_mid = |pg: PressureGradient, uniform: bool| {
            let prm = Params { pg, ..prm0 };
            let mut f = Fields::default();
            prepare(&pt, &mut f);
            pass_wall(k, &prm, &grid, &pt, &mut f);
            for a in 0..pt.len() {
                let p = if uniform {
                    500.0
                } else {
                    prm.rho0 * prm.g * (prm.depth - pt.z[a])
                };
                let pk = if pg == PressureGradient::HydrostaticSplit {
                    p - prm.rho0 * prm.g * (prm.depth - pt.z[a])
                } else {
                    p
                };
                f.p[a] = p;
                f.pk[a] = pk;
                f.rho[a] = prm.rho0;
                f.inv_rho[a] = 1.0 / prm.rho0;
                f.pr[a] = pk / (prm.rho0 * prm.rho0);
                f.u[a] = 0.0;
                f.w[a] = 0.0;
            }
            let mut m: f64 = 0.0;
            for a in 0..pt.len() {
                if pt.kind[a] != Kind::Fluid || pt.z[a] > 0.02 || pt.z[a] < 0.0 {
                    continue;
                }
                let (mut fx, mut fz) = (0.0, 0.0);
                grid.for_each_neighbour(a, &pt.x, &pt.z, |b, dx, dz, r| {
                    let pf = pair_force(&prm, &f, a, b, dx, dz, r * r, k.f(r));
                    fx += pf.pressure[0];
                    fz += pf.pressure[1];
                });
                m = m.max(fx.abs()).max(fz.abs());
            }
            m
        };
        assert!(max_mid(PressureGradient::Difference, true) < 1e-9);
        assert!(max_mid(PressureGradient::HydrostaticSplit, false) < 1e-9);
        assert!(max_mid(PressureGradient::Paper, true) > 1e-2);
    }

    /// The Bonet–Lok corrected gradient reproduces a linear field's
    /// gradient exactly on a perturbed particle set; the plain one does not;
    /// and pass A's accumulated matrix equals a plain neighbour loop's.
    #[test]
    fn kernel_correction_exact_for_linear_field() {
        let (case, pt, grid) = perturbed(0.0008, 11);
        let prm = Params {
            kgc: true,
            ..Params::of(&case)
        };
        let k = WendlandC2::new(prm.h);
        let mut f = Fields::default();
        prepare(&pt, &mut f);
        pass_wall(k, &prm, &grid, &pt, &mut f);
        pass_a(k, &prm, &grid, &pt, &mut f);
        let (mut worst_c, mut worst_plain): (f64, f64) = (0.0, 0.0);
        let (mut deep, mut whole) = (0, 0);
        for a in 0..pt.len() {
            if pt.kind[a] != Kind::Fluid || pt.z[a] > 0.02 {
                continue;
            }
            deep += 1;
            let [mxx, mxz, mzz] = f.a[a].moment;
            let l = correction_matrix(k, &grid, &pt, &f, a);
            for (lc, fl) in l.iter().zip(&f.l) {
                assert_relative_eq!(*lc, fl[a], max_relative = 1e-12, epsilon = 1e-12);
            }
            // exact where the correction is whole (not faded, det M ≥ 0.9)
            if mxx * mzz - mxz * mxz < KGC_FADE_TO {
                continue;
            }
            whole += 1;
            let (mut gx, mut gz) = (0.0, 0.0);
            grid.for_each_neighbour(a, &pt.x, &pt.z, |b, dx, dz, r| {
                let dphi = -(3.0 * dx + 5.0 * dz); // φ = 3x + 5z, φ_b − φ_a
                let fv = k.f(r) * f.vol[b];
                gx += dphi * dx * fv;
                gz += dphi * dz * fv;
            });
            worst_plain = worst_plain.max((gx - 3.0).abs()).max((gz - 5.0).abs());
            let (cx, cz) = (l[0] * gx + l[1] * gz, l[1] * gx + l[2] * gz);
            worst_c = worst_c.max((cx - 3.0).abs()).max((cz - 5.0).abs());
        }
        eprintln!("{whole} of {deep} deep particles with the whole correction");
        assert!(
            whole * 10 >= deep * 9,
            "only {whole} of {deep} deep particles have det M ≥ {KGC_FADE_TO}"
        );
        assert!(worst_c < 1e-9, "corrected gradient error {worst_c}");
        assert!(
            worst_plain > 1e-2,
            "plain gradient unexpectedly exact: {worst_plain}"
        );
    }

    /// Pass B's stripes cut 0..n into at most n / stripe_len(n) non-empty
    /// ranges in order, of about equal estimated work (here: the largest
    /// within 15 % of the mean in particles that pass B does not skip).
    #[test]
    fn stripes_partition_the_particles() {
        let (_, pt, grid) = perturbed(0.0008, 3);
        let mut f = Fields::default();
        prepare(&pt, &mut f);
        let n = pt.len();
        let reach = f.lowest_fluid - grid.support();
        let (mut work, mut bounds) = (Vec::new(), Vec::new());
        stripes(&grid, &f, n, reach, &mut work, &mut bounds);
        assert_eq!(bounds[0], 0);
        assert_eq!(*bounds.last().unwrap(), n);
        assert!(bounds.windows(2).all(|b| b[0] < b[1]), "{bounds:?}");
        let s = bounds.len() - 1;
        assert!(s <= n.div_ceil(stripe_len(n)) && s >= 4, "{s} stripes");
        let active = |r: &[usize]| {
            (r[0]..r[1])
                .filter(|&i| f.fluid[i] != 0.0 || f.z[i] >= reach)
                .count()
        };
        let per: Vec<usize> = bounds.windows(2).map(active).collect();
        let mean = per.iter().sum::<usize>() as f64 / s as f64;
        // the top stripe holds the free surface (few candidates): more particles
        for (k, &c) in per[..s - 1].iter().enumerate() {
            assert!(
                (c as f64) < 1.15 * mean,
                "stripe {k}: {c} of mean {mean}: {per:?}"
            );
        }
    }

    /// The correction fades continuously from the identity (det M ≤ 0.5,
    /// the truncated rows under the free surface) to M⁻¹ (det M ≥ 0.9): on
    /// a sheared moment matrix swept through the band, no step of L between
    /// neighbouring samples exceeds what the slope of M⁻¹ and the fade allow
    /// (a switch, like the earlier one at det M = 0.3, jumps by ≈ 1 and fails).
    #[test]
    fn kernel_correction_fades_continuously() {
        let at = |s: f64| invert_moment([s, 0.1 * s, 0.8 * s]); // det = 0.79 s²
        let det = |s: f64| 0.79 * s * s;
        let n = 20_000;
        let (s0, s1) = (0.5, 1.3);
        let ds = (s1 - s0) / n as f64;
        let mut worst: f64 = 0.0;
        for i in 0..n {
            let (a, b) = (at(s0 + i as f64 * ds), at(s0 + (i + 1) as f64 * ds));
            for c in 0..3 {
                worst = worst.max((a[c] - b[c]).abs());
            }
        }
        assert!(worst < 1e-3, "L jumps by {worst} over a step of {ds} in M");
        // the ends: the identity below the band, M⁻¹ above it
        let lo = (KGC_FADE_FROM / 0.79).sqrt() * 0.99;
        assert_eq!(at(lo), [1.0, 0.0, 1.0]);
        let hi = (KGC_FADE_TO / 0.79).sqrt() * 1.01;
        assert!(det(hi) > KGC_FADE_TO);
        let m = [hi, 0.1 * hi, 0.8 * hi];
        let d = m[0] * m[2] - m[1] * m[1];
        assert_eq!(at(hi), [m[2] / d, -m[1] / d, m[0] / d]);
    }

    /// Every field of an evaluation, as bits.
    fn evaluate_bits<K: Kernel>(k: K, prm: &Params, grid: &Grid, pt: &Particles) -> Vec<u64> {
        let mut f = Fields::default();
        prepare(pt, &mut f);
        pass_wall(k, prm, grid, pt, &mut f);
        pass_a(k, prm, grid, pt, &mut f);
        pass_b(k, prm, grid, pt, &mut f);
        let mut v: Vec<f64> = Vec::new();
        for a in 0..pt.len() {
            let r = f.a[a];
            v.extend([f.p[a], f.rho[a], f.u[a], f.w[a], r.drho]);
            v.extend(
                r.grad
                    .iter()
                    .chain(&r.grad_rho)
                    .chain(&r.grad_c)
                    .chain(&r.moment),
            );
            v.extend(f.acc[a]);
        }
        v.into_iter().map(f64::to_bits).collect()
    }

    /// The block loops give the same bits as a plain pair-by-pair sum up to
    /// round-off, the same bits with the AVX2 lanes (16 or 32 registers) as
    /// with the portable ones, and the same bits on 1 and 2 threads.
    #[test]
    fn passes_agree_across_lanes_threads_and_a_plain_sum() {
        let (case, pt, grid) = perturbed(0.0008, 5);
        for (kernel, kgc) in [("wendland", true), ("cubic", false)] {
            let prm = Params {
                kgc,
                ..Params::of(&case)
            };
            let run = |limit: u8, threads: usize| {
                LANES_LIMIT.store(limit, std::sync::atomic::Ordering::SeqCst);
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let bits = pool.install(|| match kernel {
                    "cubic" => evaluate_bits(CubicSpline::new(prm.h), &prm, &grid, &pt),
                    _ => evaluate_bits(WendlandC2::new(prm.h), &prm, &grid, &pt),
                });
                LANES_LIMIT.store(0, std::sync::atomic::Ordering::SeqCst);
                bits
            };
            let reference = run(2, 1);
            assert_eq!(run(1, 1), reference, "{kernel}: AVX2 lanes differ");
            assert_eq!(run(0, 1), reference, "{kernel}: AVX-512VL build differs");
            assert_eq!(run(0, 2), reference, "{kernel}: 2 threads differ");
            // Dρ/Dt against a plain pair loop (same terms, other order)
            let k = WendlandC2::new(prm.h);
            if kernel == "wendland" {
                let mut f = Fields::default();
                prepare(&pt, &mut f);
                pass_wall(k, &prm, &grid, &pt, &mut f);
                pass_a(k, &prm, &grid, &pt, &mut f);
                pass_b(k, &prm, &grid, &pt, &mut f);
                for a in (0..pt.len()).filter(|&a| pt.kind[a] == Kind::Fluid) {
                    let (mut ax, mut az) = (0.0, 0.0);
                    grid.for_each_neighbour(a, &pt.x, &pt.z, |b, dx, dz, r| {
                        let pf = pair_force(&prm, &f, a, b, dx, dz, r * r, k.f(r));
                        ax += pf.pressure[0] + pf.laminar[0] + pf.turbulent[0];
                        az += pf.pressure[1] + pf.laminar[1] + pf.turbulent[1];
                    });
                    ax += prm.g * prm.slope + prm.drag.acceleration(pt.z[a], pt.u[a]);
                    az -= prm.g;
                    assert_relative_eq!(ax, f.acc[a][0], epsilon = 1e-9, max_relative = 1e-9);
                    assert_relative_eq!(az, f.acc[a][1], epsilon = 1e-9, max_relative = 1e-9);
                }
            }
        }
    }
}
