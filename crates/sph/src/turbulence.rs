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
use rayon::prelude::*;

use crate::forces::{
    blocks, dispatch, entries, lanes, min_image_lanes, padded, total, vector, Block, Fields,
    Params, Vector, IOTA, LANES, LANES_LIMIT,
};
use crate::kernel::Kernel;
use crate::lanes::{Lanes, Portable};
use crate::neighbours::{Grid, Segment};
use crate::particles::{par_chunks, Kind, Particles, CHUNK};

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
fn sums<S: Lanes, K: Kernel>(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::WendlandC2;
    use crate::solver::Solver;

    /// The paper case at 4 mm with k-ε, at rest, every fluid particle given
    /// (k, ε) = `field(z)`, evaluated (sorted, pass W and A), with its
    /// model and inputs.
    fn evaluated(field: &dyn Fn(f64) -> (f64, f64)) -> (Solver, Model, Inputs) {
        let case = physics::Case::paper()
            .with_overrides(&["sph.particle_spacing=0.004", "turbulence.model=k-epsilon"])
            .unwrap();
        let mut s = Solver::new(&case, &|_| 0.0);
        for a in 0..s.parts.len() {
            (s.parts.k[a], s.parts.eps[a]) = field(s.parts.z[a]);
        }
        s.evaluate();
        let m = s.turbulence.expect("a k-ε model");
        let mut t = Inputs::default();
        t.fill(&m, &s.parts);
        (s, m, t)
    }

    /// L[D_k; k] and L[D_ε; ε] of every fluid particle, with its height.
    fn laplacians(s: &Solver, m: &Model, t: &Inputs) -> Vec<(f64, f64, f64)> {
        let kern = WendlandC2::new(s.prm.h);
        (0..s.parts.len())
            .filter(|&a| s.parts.kind[a] == Kind::Fluid)
            .map(|a| {
                let z = s.parts.z[a];
                let (top, bottom) = (m.depth - z < m.support, z - m.bed < m.support);
                let wall = m.sees_wall_cell(z);
                let (lk, le) = sums(
                    Portable,
                    kern,
                    m,
                    s.grid(),
                    &s.fields,
                    t,
                    a,
                    top,
                    bottom,
                    wall,
                );
                (z, lk, le)
            })
            .collect()
    }

    /// (E.3) is D ∇²φ for a quadratic φ = c z² with a uniform D (ν_t
    /// uniform: ε ∝ k²), away from the bed and the surface: within 2 %,
    /// the error of the Morris form on the 4 × 3.87 mm lattice with h = 2 d_p.
    #[test]
    fn diffusion_of_a_quadratic_field_is_its_laplacian() {
        let (c, k0, nut) = (5.0, 1e-3, 1e-4);
        let ke = KEpsilon::standard(0.41);
        let field = |z: f64| {
            let k = k0 + c * z * z;
            (k, ke.c_mu * k * k / nut)
        };
        let (s, m, t) = evaluated(&field);
        let d = m.nu0 + nut / ke.sigma_k;
        let interior: Vec<_> = laplacians(&s, &m, &t)
            .into_iter()
            .filter(|&(z, _, _)| z - m.bed > m.support && m.depth - z > m.support)
            .collect();
        assert!(interior.len() > 100);
        for (z, lk, _) in interior {
            let want = d * 2.0 * c;
            assert!(
                (lk / want - 1.0).abs() < 0.02,
                "z = {z}: L[k] = {lk}, D k'' = {want}"
            );
        }
    }

    /// The surface images (E.4): k has no flux through z = H (a uniform k
    /// stays uniform everywhere, bed images included), and ε is pulled to
    /// ε_s(k) there: with ε = ε_s uniform nothing moves, with ε = 2 ε_s the
    /// particles within 2h of the surface lose ε and no other particle does.
    #[test]
    fn surface_images_hold_k_and_pull_epsilon_to_its_surface_value() {
        let ke = KEpsilon::standard(0.41);
        let k0 = 2e-3;
        let case = physics::Case::paper();
        let es = ke.surface_dissipation(k0, case.column_height());
        for (scale, moves) in [(1.0, false), (2.0, true)] {
            let (s, m, t) = evaluated(&|_| (k0, scale * es));
            for (z, lk, le) in laplacians(&s, &m, &t) {
                assert_eq!(lk, 0.0, "z = {z}: a uniform k diffuses");
                let near = m.depth - z < m.support;
                if moves && near {
                    assert!(le < 0.0, "z = {z}: ε above ε_s does not fall ({le})");
                } else {
                    assert!(le.abs() < 1e-9 * es, "z = {z}: L[ε] = {le}");
                }
            }
        }
    }

    /// The wall-cell images (E.6): with k uniform and ε = ε_P(k) nothing
    /// moves near the bed; with ε = 2 ε_P(k) the particles within 2h of
    /// z_w = z_b + y_P lose ε and the others away from the surface do not;
    /// the first-row default has no ε images at the bed, and no particle
    /// of the 4 mm lattice lies in the wall cell's own layer.
    #[test]
    fn wall_cell_images_pull_epsilon_to_the_wall_value() {
        let ke = KEpsilon::standard(0.41);
        let k0 = 2e-3;
        let base = physics::Case::paper()
            .with_overrides(&["sph.particle_spacing=0.004", "turbulence.model=k-epsilon"])
            .unwrap();
        for wall in [KepsWall::WallCell, KepsWall::FirstRow] {
            let key = format!("sph.keps_wall={}", wall.name());
            let case = base.with_overrides(&[&key]).unwrap();
            let m = Model::of(&Params::of(&case)).unwrap();
            assert!(
                (m.wall_height * case.shear_velocity() / case.flow.viscosity - 30.0).abs() < 1e-9
            );
            let ep = ke.wall_dissipation(k0, m.wall_height);
            for (scale, moves) in [(1.0, false), (2.0, true)] {
                let mut s = Solver::new(&case, &|_| 0.0);
                for a in 0..s.parts.len() {
                    (s.parts.k[a], s.parts.eps[a]) = (k0, scale * ep);
                }
                s.evaluate();
                let mut t = Inputs::default();
                t.fill(&m, &s.parts);
                let mut near = 0;
                for (z, lk, le) in laplacians(&s, &m, &t) {
                    assert!(!m.in_wall_layer(z) || wall == KepsWall::FirstRow, "z = {z}");
                    assert!(lk.abs() < 1e-12 * k0, "z = {z}: a uniform k diffuses");
                    if m.depth - z < m.support {
                        continue;
                    }
                    if moves && wall == KepsWall::WallCell && m.sees_wall_cell(z) {
                        near += 1;
                        assert!(le < 0.0, "z = {z}: ε above ε_P does not fall ({le})");
                    } else {
                        assert!(le.abs() < 1e-9 * ep, "z = {z}: L[ε] = {le}");
                    }
                }
                assert_eq!(near > 0, moves && wall == KepsWall::WallCell);
            }
        }
    }

    /// The start: the local equilibrium of the velocity's shear where no
    /// fields are given (ν_t = l² |∂u/∂z|, so P = ε), the wall function in
    /// the wall layer, and never below the rest seed.
    #[test]
    fn seed_is_the_local_equilibrium_and_the_wall_function() {
        let case = physics::Case::paper()
            .with_overrides(&["sph.particle_spacing=0.004", "turbulence.model=k-epsilon"])
            .unwrap();
        let m = Model::of(&Params::of(&case)).unwrap();
        let ke = m.ke;
        let (z, dudz) = (0.02, 8.0);
        let (k, e) = m.seed(z, dudz);
        let l = Closure::KEpsilon(ke).length(z);
        let nut = ke.eddy_viscosity(k, e);
        assert!((nut / (l * l * dudz) - 1.0).abs() < 1e-12, "ν_t {nut}");
        assert!((nut * dudz * dudz / e - 1.0).abs() < 1e-12, "P/ε");
        let zw = m.bed + 0.5 * m.wall_layer;
        let (kw, ew) = m.seed(zw, dudz);
        assert_eq!(ew, ke.wall_dissipation(kw, zw - m.bed));
        let (kr, _) = m.seed(z, 0.0);
        let rest = (REST_SEED * m.shear_velocity).powi(2) / ke.c_mu.sqrt();
        assert!((kr / rest - 1.0).abs() < 1e-12);
    }
}
