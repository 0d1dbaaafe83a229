//! The force evaluation: one wall pass and two parallel gather passes over
//! the cell-sorted particles, generic over the kernel.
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
//!           + m_b 4 ν0 (r_ab·∇_a W_ab) u_ab / ((ρ_a + ρ_b)(r_ab² + η²))   Lo–Shao   (B.3)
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
use crate::neighbours::NeighbourList;
use crate::particles::{Kind, Particles};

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

/// What a particle shows its neighbours (recomputed every evaluation).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct View {
    /// P (Pa): EOS for fluid (and DBC walls), extrapolated for Adami walls.
    pub p: f64,
    /// Pressure used in Π_ab (Pa): P, or P − ρ0 g (H − z) for hydrostatic-split.
    pub pk: f64,
    /// ρ (kg/m³) seen by neighbours.
    pub rho: f64,
    /// Velocity used in viscous, stress and gradient terms (m/s): own for
    /// fluid, mirrored (Adami) or zero (DBC) for walls.
    pub u: f64,
    /// As `u`, vertical (m/s).
    pub w: f64,
    /// V = m/ρ (m², per unit width).
    pub vol: f64,
    /// 1/ρ (m³/kg).
    pub inv_rho: f64,
    /// pk/ρ² (Pa m⁶/kg²).
    pub pr: f64,
    /// Fluid particle?
    pub fluid: bool,
}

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

/// Per-evaluation scratch (all indexed like the particles).
#[derive(Debug, Clone, Default)]
pub struct Fields {
    pub view: Vec<View>,
    pub a: Vec<PassA>,
    /// τ/ρ = [τ_xx, τ_xz, τ_zz]/ρ (m²/s²).
    pub stress: Vec<[f64; 3]>,
    /// Du/Dt (m/s²), fluid only.
    pub acc: Vec<[f64; 2]>,
    /// Bonet–Lok matrix L_a = M_a⁻¹ as [L_xx, L_xz, L_zz] (identity for
    /// walls, where M_a is near singular, or with the correction off).
    pub lmat: Vec<[f64; 3]>,
}

const MIN_LEN: usize = 256;

/// Pass W: the neighbour view of every particle, with the Adami wall
/// extrapolation (W.1–W.2).
pub fn pass_wall<K: Kernel>(
    k: K,
    prm: &Params,
    nl: &NeighbourList,
    pt: &Particles,
    out: &mut Vec<View>,
) {
    let split = prm.pg == PressureGradient::HydrostaticSplit;
    out.resize(pt.len(), View::default());
    out.par_iter_mut()
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(a, v)| {
            let (p, rho, u, w) = match (pt.kind[a], prm.wall) {
                (Kind::Fluid, _) => (prm.pressure(pt.rho[a]), pt.rho[a], pt.u[a], pt.w[a]),
                (Kind::Wall, WallKind::Dbc) => (prm.pressure(pt.rho[a]), pt.rho[a], 0.0, 0.0),
                (Kind::Wall, WallKind::Adami) => {
                    let (mut sw, mut sp, mut su, mut sv) = (0.0, 0.0, 0.0, 0.0);
                    let za = pt.z[a];
                    for j in nl.range(a) {
                        let b = nl.idx[j] as usize;
                        if pt.kind[b] == Kind::Fluid {
                            let r = (nl.dx[j] * nl.dx[j] + nl.dz[j] * nl.dz[j]).sqrt();
                            let wk = k.w(r);
                            sw += wk;
                            sp +=
                                (prm.pressure(pt.rho[b]) + pt.rho[b] * prm.g * (pt.z[b] - za)) * wk;
                            su += pt.u[b] * wk;
                            sv += pt.w[b] * wk;
                        }
                    }
                    if sw > 0.0 {
                        let pw = sp / sw;
                        (pw, prm.rho0 + pw / (prm.c0 * prm.c0), -su / sw, -sv / sw)
                    } else {
                        (0.0, prm.rho0, 0.0, 0.0)
                    }
                }
            };
            let pk = if split {
                p - prm.split * prm.rho0 * prm.g * (prm.depth - pt.z[a])
            } else {
                p
            };
            let inv_rho = 1.0 / rho;
            *v = View {
                p,
                pk,
                rho,
                u,
                w,
                vol: pt.mass[a] * inv_rho,
                inv_rho,
                pr: pk * inv_rho * inv_rho,
                fluid: pt.kind[a] == Kind::Fluid,
            };
        });
}

/// Pass A: continuity (A.1), δ-SPH (A.2), velocity, density and
/// concentration gradients (A.3–A.4), and the closure stress (A.5).
pub fn pass_a(
    prm: &Params,
    nl: &NeighbourList,
    pt: &Particles,
    view: &[View],
    out: &mut Vec<PassA>,
    stress: &mut Vec<[f64; 3]>,
    lmat: &mut Vec<[f64; 3]>,
) {
    let dcoef = 2.0 * prm.delta * prm.h * prm.c0;
    let hydro = prm.rho0 * prm.g / (prm.c0 * prm.c0);
    let dbc = prm.wall == WallKind::Dbc;
    out.resize(pt.len(), PassA::default());
    out.par_iter_mut()
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(a, o)| {
            let mut r = PassA::default();
            match pt.kind[a] {
                Kind::Fluid => {
                    let (ua, wa, rhoa) = (pt.u[a], pt.w[a], pt.rho[a]);
                    let mut div = 0.0;
                    let mut diff = 0.0;
                    for j in nl.range(a) {
                        let (b, dx, dz, f) = (nl.idx[j] as usize, nl.dx[j], nl.dz[j], nl.f[j]);
                        let vb = &view[b];
                        let fv = f * vb.vol;
                        let (gx, gz) = (dx * fv, dz * fv);
                        // continuity: the wall's own (zero) velocity
                        let (ub, wb) = if vb.fluid {
                            diff += ((rhoa - vb.rho) + hydro * dz) * fv;
                            (vb.u, vb.w)
                        } else {
                            (0.0, 0.0)
                        };
                        div += (ua - ub) * gx + (wa - wb) * gz;
                        let (du, dw) = (vb.u - ua, vb.w - wa);
                        r.grad[0] += du * gx;
                        r.grad[1] += du * gz;
                        r.grad[2] += dw * gx;
                        r.grad[3] += dw * gz;
                        let drh = vb.rho - rhoa;
                        r.grad_rho[0] += drh * gx;
                        r.grad_rho[1] += drh * gz;
                        r.grad_c[0] += gx;
                        r.grad_c[1] += gz;
                        r.moment[0] -= dx * gx;
                        r.moment[1] -= dx * gz;
                        r.moment[2] -= dz * gz;
                    }
                    r.drho = rhoa * div + dcoef * diff;
                }
                Kind::Wall if dbc => {
                    let rhoa = pt.rho[a];
                    let mut div = 0.0;
                    for j in nl.range(a) {
                        let b = nl.idx[j] as usize;
                        if pt.kind[b] == Kind::Fluid {
                            let vol = view[b].vol;
                            div -= (pt.u[b] * nl.dx[j] + pt.w[b] * nl.dz[j]) * nl.f[j] * vol;
                        }
                    }
                    r.drho = rhoa * div;
                }
                Kind::Wall => {}
            }
            *o = r;
        });
    lmat.resize(pt.len(), [1.0, 0.0, 1.0]);
    if prm.kgc {
        lmat.par_iter_mut()
            .enumerate()
            .with_min_len(MIN_LEN)
            .for_each(|(a, l)| {
                *l = if pt.kind[a] == Kind::Fluid {
                    invert_moment(out[a].moment)
                } else {
                    [1.0, 0.0, 1.0]
                };
            });
    } else {
        lmat.iter_mut().for_each(|l| *l = [1.0, 0.0, 1.0]);
    }
    stress.resize(pt.len(), [0.0; 3]);
    let closure = prm.closure;
    if matches!(closure, Closure::Laminar) {
        stress.iter_mut().for_each(|s| *s = [0.0; 3]);
        return;
    }
    stress
        .par_iter_mut()
        .enumerate()
        .with_min_len(4 * MIN_LEN)
        .for_each(|(a, s)| {
            *s = if pt.kind[a] == Kind::Fluid {
                closure.stress_per_density(pt.z[a], out[a].grad)
            } else {
                [0.0; 3]
            };
        });
}

/// Bonet–Lok renormalisation L_a = M_a⁻¹, M_a = Σ_b V_b (r_b − r_a) ⊗ ∇_a W_ab
/// (symmetric 2×2, returned as [L_xx, L_xz, L_zz]); identity where
/// det M_a < 0.3 (kernel-truncated free surface), where the inverse would
/// amplify the pressure gradient of a one-sided neighbourhood.         (C.1)
pub fn correction_matrix(nl: &NeighbourList, view: &[View], a: usize) -> [f64; 3] {
    let mut m = [0.0; 3];
    for j in nl.range(a) {
        let b = nl.idx[j] as usize;
        let (dx, dz) = (nl.dx[j], nl.dz[j]);
        let fv = nl.f[j] * view[b].vol;
        m[0] -= dx * dx * fv;
        m[1] -= dx * dz * fv;
        m[2] -= dz * dz * fv;
    }
    invert_moment(m)
}

/// L = M⁻¹ of a moment matrix [M_xx, M_xz, M_zz], identity where
/// det M < 0.3 (see [`correction_matrix`]). Pass A accumulates M in its
/// neighbour loop and calls this.
#[inline(always)]
pub fn invert_moment(m: [f64; 3]) -> [f64; 3] {
    let [mxx, mxz, mzz] = m;
    let det = mxx * mzz - mxz * mxz;
    if det < 0.3 {
        return [1.0, 0.0, 1.0];
    }
    [mzz / det, -mxz / det, mxx / det]
}

/// Pair force on fluid particle a from neighbour b (B.2–B.4), `dx, dz` =
/// r_a − r_b, `f` = F_ab. Shared by the force loop and the plane flux.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn pair_force(
    prm: &Params,
    pt: &Particles,
    view: &[View],
    stress: &[[f64; 3]],
    lmat: Option<&[[f64; 3]]>,
    a: usize,
    b: usize,
    dx: f64,
    dz: f64,
    f: f64,
) -> PairForce {
    let r2 = dx * dx + dz * dz;
    let va = &view[a];
    let vb = &view[b];
    let mb = pt.mass[b];
    let pi = match prm.pg {
        PressureGradient::Paper | PressureGradient::HydrostaticSplit => va.pr + vb.pr,
        PressureGradient::Difference => (vb.pk - va.pk) * va.inv_rho * vb.inv_rho,
    };
    let cp = -mb * pi * f;
    let visc = mb * 4.0 * prm.nu0 * r2 * f / ((va.rho + vb.rho) * (r2 + prm.eta2));
    let (sa, sb) = (&stress[a], &stress[b]);
    let t = |i: usize| sa[i] * va.inv_rho + sb[i] * vb.inv_rho;
    let mf = mb * f;
    // pressure gradient direction: ∇W, or ½(L_a + L_b)∇W (C.1), which keeps
    // the pair force antisymmetric for the symmetric form
    let (px, pz) = match lmat {
        Some(l) => {
            let (la, lb) = (&l[a], &l[b]);
            let (lxx, lxz, lzz) = (
                0.5 * (la[0] + lb[0]),
                0.5 * (la[1] + lb[1]),
                0.5 * (la[2] + lb[2]),
            );
            (lxx * dx + lxz * dz, lxz * dx + lzz * dz)
        }
        None => (dx, dz),
    };
    PairForce {
        pressure: [cp * px, cp * pz],
        laminar: [visc * (va.u - vb.u), visc * (va.w - vb.w)],
        turbulent: [mf * (t(0) * dx + t(1) * dz), mf * (t(1) * dx + t(2) * dz)],
    }
}

/// Pass B: the momentum equation (B.1) for every fluid particle.
pub fn pass_b(
    prm: &Params,
    nl: &NeighbourList,
    pt: &Particles,
    view: &[View],
    stress: &[[f64; 3]],
    lmat: &[[f64; 3]],
    out: &mut Vec<[f64; 2]>,
) {
    let lm = if prm.kgc { Some(lmat) } else { None };
    let split = prm.pg == PressureGradient::HydrostaticSplit;
    let turbulent = !matches!(prm.closure, Closure::Laminar);
    out.resize(pt.len(), [0.0; 2]);
    out.par_iter_mut()
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(a, o)| {
            if pt.kind[a] != Kind::Fluid {
                *o = [0.0; 2];
                return;
            }
            let (mut ax, mut az) = (0.0, 0.0);
            if turbulent {
                for j in nl.range(a) {
                    let b = nl.idx[j] as usize;
                    let pf =
                        pair_force(prm, pt, view, stress, lm, a, b, nl.dx[j], nl.dz[j], nl.f[j]);
                    ax += pf.pressure[0] + pf.laminar[0] + pf.turbulent[0];
                    az += pf.pressure[1] + pf.laminar[1] + pf.turbulent[1];
                }
            } else {
                for j in nl.range(a) {
                    let b = nl.idx[j] as usize;
                    let pf =
                        pair_force(prm, pt, view, stress, lm, a, b, nl.dx[j], nl.dz[j], nl.f[j]);
                    ax += pf.pressure[0] + pf.laminar[0];
                    az += pf.pressure[1] + pf.laminar[1];
                }
            }
            let gz = if split {
                prm.g * (prm.split * prm.rho0 / pt.rho[a] - 1.0)
            } else {
                -prm.g
            };
            ax += prm.g * prm.slope + prm.drag.acceleration(pt.z[a], pt.u[a]);
            az += gz;
            *o = [ax, az];
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::WendlandC2;
    use crate::neighbours::Grid;
    use approx::assert_relative_eq;
    use rand::{Rng, SeedableRng};

    /// On a perturbed particle set the difference form gives zero force for
    /// a uniform pressure, the hydrostatic split zero net force for a
    /// hydrostatic one, while the paper form does not.
    #[test]
    fn pressure_schemes_blind_to_background() {
        let case = physics::Case::paper()
            .with_overrides(&["sph.particle_spacing=0.004", "flow.slope=1e-9"])
            .unwrap();
        let (mut pt, _) = crate::particles::Particles::lattice(&case, &|_| 0.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for i in 0..pt.len() {
            if pt.kind[i] == Kind::Fluid {
                pt.x[i] = (pt.x[i] + rng.gen_range(-0.0005..0.0005)).rem_euclid(0.2);
                pt.z[i] += rng.gen_range(-0.0005..0.0005);
            }
        }
        let prm0 = Params::of(&case);
        let k = WendlandC2::new(prm0.h);
        let mut grid = Grid::new(prm0.length, -0.03, 0.11, k.support());
        grid.build(&pt.x, &pt.z);
        let max_mid = |pg: PressureGradient, uniform: bool| {
            let prm = Params { pg, ..prm0 };
            let view: Vec<View> = (0..pt.len())
                .map(|a| {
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
                    View {
                        p,
                        pk,
                        rho: prm.rho0,
                        u: 0.0,
                        w: 0.0,
                        vol: pt.mass[a] / prm.rho0,
                        inv_rho: 1.0 / prm.rho0,
                        pr: pk / (prm.rho0 * prm.rho0),
                        fluid: pt.kind[a] == Kind::Fluid,
                    }
                })
                .collect();
            let stress = vec![[0.0; 3]; pt.len()];
            let mut m: f64 = 0.0;
            for a in 0..pt.len() {
                if pt.kind[a] != Kind::Fluid || pt.z[a] > 0.02 || pt.z[a] < 0.0 {
                    continue;
                }
                let (mut fx, mut fz) = (0.0, 0.0);
                grid.for_each_neighbour(a, &pt.x, &pt.z, |b, dx, dz, r| {
                    let pf = pair_force(&prm, &pt, &view, &stress, None, a, b, dx, dz, k.f(r));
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
    /// gradient exactly on a perturbed particle set; the plain one does not.
    #[test]
    fn kernel_correction_exact_for_linear_field() {
        let case = physics::Case::paper()
            .with_overrides(&["sph.particle_spacing=0.004"])
            .unwrap();
        let (mut pt, _) = crate::particles::Particles::lattice(&case, &|_| 0.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for i in 0..pt.len() {
            if pt.kind[i] == Kind::Fluid {
                pt.x[i] = (pt.x[i] + rng.gen_range(-0.0008..0.0008)).rem_euclid(0.2);
                pt.z[i] += rng.gen_range(-0.0008..0.0008);
            }
        }
        let prm = Params::of(&case);
        let k = WendlandC2::new(prm.h);
        let mut grid = Grid::new(prm.length, -0.03, 0.11, k.support());
        grid.build(&pt.x, &pt.z);
        let mut nl = NeighbourList::default();
        nl.build(&k, &grid, &pt.x, &pt.z, 64);
        let view: Vec<View> = (0..pt.len())
            .map(|a| View {
                vol: pt.mass[a] / prm.rho0,
                ..View::default()
            })
            .collect();
        // the matrix pass A accumulates in its own loop is the same
        let (mut pa, mut stress, mut lmat) = (Vec::new(), Vec::new(), Vec::new());
        let prm_kgc = Params { kgc: true, ..prm };
        pass_a(&prm_kgc, &nl, &pt, &view, &mut pa, &mut stress, &mut lmat);
        let (mut worst_c, mut worst_plain): (f64, f64) = (0.0, 0.0);
        for (a, la) in lmat.iter().enumerate() {
            if pt.kind[a] != Kind::Fluid || pt.z[a] > 0.02 {
                continue;
            }
            let l = correction_matrix(&nl, &view, a);
            for (li, lpi) in l.iter().zip(la) {
                assert_relative_eq!(*li, *lpi, max_relative = 1e-12, epsilon = 1e-12);
            }
            let (mut gx, mut gz) = (0.0, 0.0);
            for j in nl.range(a) {
                let b = nl.idx[j] as usize;
                let (dx, dz) = (nl.dx[j], nl.dz[j]);
                let dphi = -(3.0 * dx + 5.0 * dz); // φ = 3x + 5z, φ_b − φ_a
                let fv = nl.f[j] * view[b].vol;
                gx += dphi * dx * fv;
                gz += dphi * dz * fv;
            }
            worst_plain = worst_plain.max((gx - 3.0).abs()).max((gz - 5.0).abs());
            let (cx, cz) = (l[0] * gx + l[1] * gz, l[1] * gx + l[2] * gz);
            worst_c = worst_c.max((cx - 3.0).abs()).max((cz - 5.0).abs());
        }
        assert!(worst_c < 1e-9, "corrected gradient error {worst_c}");
        assert!(
            worst_plain > 1e-2,
            "plain gradient unexpectedly exact: {worst_plain}"
        );
    }
}
