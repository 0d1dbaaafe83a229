//! The transport pass: the per-particle inputs of the sums ([`Inputs`]),
//! the diffusion sums (E.3) with the surface, bed and wall-cell images
//! (E.4, E.6), and the implicit update of k and ε by one step ([`advance`]).

use physics::KepsWall;
use rayon::prelude::*;

use super::{Model, EPS_FLOOR, K_FLOOR};
use crate::forces::{
    blocks, dispatch, entries, lanes, min_image_lanes, padded, total, vector, Block, Fields,
    Vector, IOTA, LANES, LANES_LIMIT,
};
use crate::kernel::Kernel;
use crate::lanes::{Lanes, Portable};
use crate::neighbours::{Grid, Segment};
use crate::particles::{par_chunks, Kind, Particles, CHUNK};

/// Per-particle inputs of the sums (padded by [`LANES`] like [`Fields`]):
/// k, ε, D_k = ν0 + ν_t/σ_k, D_ε = ν0 + ν_t/σ_ε, ε_s(k) of the surface
/// images (E.4) and ε_P(k) of the wall-cell images (E.6); zero for walls,
/// which take no part.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    k: Vec<f64>,
    eps: Vec<f64>,
    dk: Vec<f64>,
    de: Vec<f64>,
    es: Vec<f64>,
    ew: Vec<f64>,
    next: Vec<[f64; 2]>,
}

impl Inputs {
    /// The inputs of the particles' current k and ε.
    pub fn fill(&mut self, m: &Model, pt: &Particles) {
        let t = self;
        let n = pt.len();
        let ke = &m.ke;
        let height = m.column_height;
        for v in [
            &mut t.k, &mut t.eps, &mut t.dk, &mut t.de, &mut t.es, &mut t.ew,
        ] {
            padded(v, n, 0.0);
        }
        {
            par_chunks(
                [
                    &mut t.k, &mut t.eps, &mut t.dk, &mut t.de, &mut t.es, &mut t.ew,
                ],
                n,
                CHUNK,
            )
            .for_each(|(lo, [k, e, dk, de, es, ew])| {
                for i in 0..k.len() {
                    let a = lo + i;
                    if pt.kind[a] == Kind::Fluid {
                        let nut = ke.eddy_viscosity(pt.k[a], pt.eps[a]);
                        (k[i], e[i]) = (pt.k[a], pt.eps[a]);
                        dk[i] = m.nu0 + nut / ke.sigma_k;
                        de[i] = m.nu0 + nut / ke.sigma_e;
                        // ε_s only where surface images are taken (E.4)
                        es[i] = if m.depth - pt.z[a] < 2.0 * m.support {
                            ke.surface_dissipation(pt.k[a], height)
                        } else {
                            0.0
                        };
                        // ε_P only where wall-cell images are taken (E.6)
                        ew[i] = if m.keps_wall == KepsWall::WallCell
                            && pt.z[a] - m.wall_plane() < 2.0 * m.support
                        {
                            ke.wall_dissipation(pt.k[a], m.wall_height)
                        } else {
                            0.0
                        };
                    } else {
                        (k[i], e[i], dk[i], de[i], es[i], ew[i]) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
                    }
                }
            });
        }
    }
}

/// Advance k and ε of every fluid particle by dt (module docs), with the
/// fields of pass A on the current positions (∇u, V). `t` is scratch
/// space (kept to reuse its memory).
pub fn advance<K: Kernel>(
    kern: K,
    m: &Model,
    grid: &Grid,
    pt: &mut Particles,
    f: &Fields,
    dt: f64,
    t: &mut Inputs,
) {
    let n = pt.len();
    t.fill(m, pt);
    let mut next = std::mem::take(&mut t.next);
    next.resize(n, [0.0; 2]);
    {
        let (pt, t) = (&*pt, &*t);
        par_chunks([&mut next[..]], n, PASS_CHUNK).for_each(|(lo, [out])| {
            for (i, o) in out.iter_mut().enumerate() {
                let a = lo + i;
                *o = if pt.kind[a] == Kind::Fluid {
                    let za = pt.z[a];
                    let (top, bottom) = (m.depth - za < m.support, za - m.bed < m.support);
                    let wall = m.sees_wall_cell(za);
                    let (lk, le) = dispatch!(
                        sums,
                        sums_entry,
                        (kern, m, grid, f, t, a, top, bottom, wall)
                    );
                    updated(m, pt, f, t, a, dt, lk, le)
                } else {
                    [pt.k[a], pt.eps[a]]
                };
            }
        });
    }
    par_chunks([&mut pt.k, &mut pt.eps], n, CHUNK).for_each(|(lo, [k, e])| {
        for i in 0..k.len() {
            [k[i], e[i]] = next[lo + i];
        }
    });
    t.next = next;
}

/// Particles per task of the sums (as pass A).
const PASS_CHUNK: usize = 64;

/// L[D_k; k] and L[D_ε; ε] of fluid particle a (E.3) with the images of
/// (E.4) when a is within 2h of the surface (`top`) and of the bed (k only,
/// `bottom`), and the ε images of the wall cell (E.6, `wall`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn sums<S: Lanes, K: Kernel>(
    s: S,
    kern: K,
    m: &Model,
    grid: &Grid,
    f: &Fields,
    t: &Inputs,
    a: usize,
    top: bool,
    bottom: bool,
    wall: bool,
) -> (f64, f64) {
    let (ka, ea) = (s.splat(t.k[a]), s.splat(t.eps[a]));
    let (dka, dea) = (s.splat(t.dk[a]), s.splat(t.de[a]));
    let eta2 = s.splat(m.eta2);
    let s2 = s.splat(m.support * m.support);
    let zero = s.splat(0.0);
    let two = s.splat(2.0);
    let za = f.z[a];
    // z_a + z_b − 2 z_plane = the vertical distance of b's image
    let (top_off, bed_off) = (s.splat(za - 2.0 * m.depth), s.splat(za - 2.0 * m.bed));
    let (zw, wall_off) = (s.splat(m.wall_plane()), s.splat(za - 2.0 * m.wall_plane()));
    let mut acc = [zero; 2];
    blocks!(s, grid, &f.x, &f.z, a, |r| kern.f_lanes(s, r), |j, b| {
        let (kb, eb) = (s.load(lanes(&t.k, j)), s.load(lanes(&t.eps, j)));
        let (dkb, deb) = (s.load(lanes(&t.dk, j)), s.load(lanes(&t.de, j)));
        let v = s.mul(s.load(lanes(&f.vol, j)), s.load(lanes(&f.fluid, j)));
        let zb = s.load(lanes(&f.z, j));
        let (ck, ce) = (s.add(dka, dkb), s.add(dea, deb));
        let w = s.mul(v, s.div(s.mul(b.r2, b.f), s.add(b.r2, eta2)));
        let dkab = s.mul(ck, s.sub(ka, kb));
        acc[0] = s.add(acc[0], s.mul(dkab, w));
        acc[1] = s.add(acc[1], s.mul(s.mul(ce, s.sub(ea, eb)), w));
        if top {
            let wi = image(s, kern, b, v, s.add(zb, top_off), s2, eta2);
            let es = s.load(lanes(&t.es, j));
            acc[0] = s.add(acc[0], s.mul(dkab, wi));
            let ei = s.sub(s.mul(two, es), eb);
            acc[1] = s.add(acc[1], s.mul(s.mul(ce, s.sub(ea, ei)), wi));
        }
        if bottom {
            let wi = image(s, kern, b, v, s.add(zb, bed_off), s2, eta2);
            acc[0] = s.add(acc[0], s.mul(dkab, wi));
        }
        if wall {
            // images of the particles at or above z_w only
            let wi = image(s, kern, b, v, s.add(zb, wall_off), s2, eta2);
            let wi = s.select(s.lt(zb, zw), zero, wi);
            let ei = s.sub(s.mul(two, s.load(lanes(&t.ew, j))), eb);
            acc[1] = s.add(acc[1], s.mul(s.mul(ce, s.sub(ea, ei)), wi));
        }
    });
    let (lk, mut le) = (total(s, acc[0]), total(s, acc[1]));
    if top {
        // a's own image (its k term is 0)
        let dzi = 2.0 * (za - m.depth);
        let r2 = dzi * dzi;
        if r2 < m.support * m.support && r2 > 0.0 {
            let w = f.vol[a] * r2 * kern.f(r2.sqrt()) / (r2 + m.eta2);
            le += 2.0 * t.de[a] * (t.eps[a] - (2.0 * t.es[a] - t.eps[a])) * w;
        }
    }
    if wall {
        // a's own image about z_w
        let dzi = 2.0 * (za - m.wall_plane());
        let r2 = dzi * dzi;
        if r2 < m.support * m.support && r2 > 0.0 {
            let w = f.vol[a] * r2 * kern.f(r2.sqrt()) / (r2 + m.eta2);
            le += 2.0 * t.de[a] * (t.eps[a] - (2.0 * t.ew[a] - t.eps[a])) * w;
        }
    }
    (lk, le)
}

/// V_b r² F(r)/(r² + η²) of the images at vertical distance `dzi` from a
/// (the horizontal distance is b's), 0 where b is no neighbour of a (F = 0:
/// b = a, past the segment) or the image lies outside the support.
#[inline(always)]
fn image<S: Lanes, K: Kernel>(
    s: S,
    kern: K,
    b: &Block<S::V>,
    v: S::V,
    dzi: S::V,
    s2: S::V,
    eta2: S::V,
) -> S::V {
    let zero = s.splat(0.0);
    let r2 = s.add(s.mul(b.dx, b.dx), s.mul(dzi, dzi));
    let fi = kern.f_lanes(s, s.sqrt(r2));
    let wi = s.mul(v, s.div(s.mul(r2, fi), s.add(r2, eta2)));
    let inside = s.and(s.lt(b.f, zero), s.and(s.lt(r2, s2), s.gt(r2, zero)));
    s.select(inside, wi, zero)
}

entries!(sums_entry, sums, (kern: K, m: &Model, grid: &Grid, f: &Fields, t: &Inputs, a: usize, top: bool, bottom: bool, wall: bool) -> (f64, f64));

/// (k, ε) of fluid particle a after dt (module docs), from its sums.
#[inline]
#[allow(clippy::too_many_arguments)]
fn updated(
    m: &Model,
    pt: &Particles,
    f: &Fields,
    t: &Inputs,
    a: usize,
    dt: f64,
    lk: f64,
    le: f64,
) -> [f64; 2] {
    let ke = &m.ke;
    let (ka, ea) = (t.k[a], t.eps[a]);
    let za = pt.z[a];
    let ua = pt.u[a];
    let (s_k, _) = ke.drag_sources(m.drag.coefficient_at(za), ua, ka, ea);
    let wall = m.in_wall_layer(za);
    let p = if wall {
        let y = za - m.bed;
        let tau_w = ke.wall_shear(ua, ka, y, m.nu0);
        ke.wall_production(tau_w, ka, y)
    } else {
        physics::closures::shear_production(ke.eddy_viscosity(ka, ea), f.a[a].grad)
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
