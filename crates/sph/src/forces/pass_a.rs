//! Pass A: continuity, δ-SPH, gradients, the Bonet–Lok matrix and the
//! closure stress (A.1–A.5, C.1).

use super::*;

/// Pass A: continuity (A.1), δ-SPH (A.2), velocity, density and
/// concentration gradients (A.3–A.4), the moment matrix and its inverse
/// (C.1), and the closure stress (A.5); then the bed drag (pass D,
/// [`pass_drag`]).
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
                    Kind::Fluid => match (prm.shifting > 0.0, prm.corrects_pressure()) {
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
                let (lm, c) = if prm.corrects_pressure() && fluid {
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
    pass_drag(k, prm, grid, pt, f);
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
