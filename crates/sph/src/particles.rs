//! Structure-of-arrays particle storage and the initial lattice.
//!
//! Entry points: [`Particles::lattice`] builds the initial state (docs/sph.md),
//! [`Particles::permute`] reorders every array at once (cell sort).

use physics::Case;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Particle kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u8)]
pub enum Kind {
    /// Moving fluid particle.
    Fluid = 0,
    /// Fixed bed (wall) particle.
    Wall = 1,
}

/// All particles, structure of arrays. Index order changes every step (cell
/// sort); `id` is permanent (fluid first, then wall, in lattice order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Particles {
    /// x (m), periodic in [0, L).
    pub x: Vec<f64>,
    /// z (m).
    pub z: Vec<f64>,
    /// u (m/s): streamwise velocity.
    pub u: Vec<f64>,
    /// w (m/s): vertical velocity.
    pub w: Vec<f64>,
    /// ρ (kg/m³): density (walls: evolved for DBC, extrapolated for Adami).
    pub rho: Vec<f64>,
    /// m (kg/m, per unit width).
    pub mass: Vec<f64>,
    /// Fluid or wall.
    pub kind: Vec<Kind>,
    /// Permanent id.
    pub id: Vec<u32>,
    /// k (m²/s²) of the k-ε closure (docs/sph.md §9); empty for the other
    /// closures.
    pub k: Vec<f64>,
    /// ε (m²/s³) of the k-ε closure; empty for the other closures.
    pub eps: Vec<f64>,
}

/// Geometry of the initial lattice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lattice {
    /// d_p (m): horizontal spacing (and wall spacing).
    pub dx: f64,
    /// (m): vertical fluid spacing, (H − z_b)/n_z.
    pub dz: f64,
    /// Fluid columns (L/d_p).
    pub nx: usize,
    /// Fluid rows.
    pub nz: usize,
    /// Wall layers below z_b.
    pub wall_layers: usize,
}

impl Lattice {
    /// Lattice of a case: fluid rows adjusted so the column fills exactly z_b..H.
    pub fn of(case: &Case) -> Lattice {
        let dp = case.sph.particle_spacing;
        let hh = case.column_height();
        let nz = ((hh / dp).round() as usize).max(1);
        Lattice {
            dx: dp,
            dz: hh / nz as f64,
            nx: (case.sph.length / dp).round() as usize,
            nz,
            wall_layers: case.wall_layers(),
        }
    }
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// No particles?
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Initial state (docs/sph.md): fluid on the lattice from z_b to H at
    /// hydrostatic density ρ = ρ0 + ρ0 g (H − z)/c0² (the EOS inverted),
    /// velocity `u0(z)`, mass ρ d_p d_z; `wall_layers` rows of wall particles
    /// at z_b − (k + ½) d_p, hydrostatic density (used by DBC), mass ρ d_p².
    /// Each particle's volume m/ρ is thus its lattice cell: the column stands
    /// at H from the start whatever c0 (with mass ρ0 d_p d_z it would settle
    /// by ≈ g H / (2 c0²), 0.5 % of the depth at c0 = 10 √(gH); docs/sph.md).
    pub fn lattice(case: &Case, u0: &dyn Fn(f64) -> f64) -> (Particles, Lattice) {
        let lat = Lattice::of(case);
        let rho0 = case.flow.density;
        let g = case.flow.gravity;
        let c2 = case.sph.sound_speed * case.sph.sound_speed;
        let hsurf = case.flow.depth;
        let zb = case.bed.level;
        let nf = lat.nx * lat.nz;
        let nw = lat.nx * lat.wall_layers;
        let mut p = Particles {
            x: Vec::with_capacity(nf + nw),
            z: Vec::with_capacity(nf + nw),
            u: Vec::with_capacity(nf + nw),
            w: Vec::with_capacity(nf + nw),
            rho: Vec::with_capacity(nf + nw),
            mass: Vec::with_capacity(nf + nw),
            kind: Vec::with_capacity(nf + nw),
            id: Vec::with_capacity(nf + nw),
            k: Vec::new(),
            eps: Vec::new(),
        };
        let mut push = |x: f64, z: f64, u: f64, cell: f64, kind: Kind| {
            let id = p.x.len() as u32;
            let rho = rho0 + rho0 * g * (hsurf - z) / c2;
            p.x.push(x);
            p.z.push(z);
            p.u.push(u);
            p.w.push(0.0);
            p.rho.push(rho);
            p.mass.push(rho * cell);
            p.kind.push(kind);
            p.id.push(id);
        };
        for j in 0..lat.nz {
            let z = zb + (j as f64 + 0.5) * lat.dz;
            let u = u0(z);
            for i in 0..lat.nx {
                push(
                    (i as f64 + 0.5) * lat.dx,
                    z,
                    u,
                    lat.dx * lat.dz,
                    Kind::Fluid,
                );
            }
        }
        for k in 0..lat.wall_layers {
            let z = zb - (k as f64 + 0.5) * lat.dx;
            for i in 0..lat.nx {
                push(
                    (i as f64 + 0.5) * lat.dx,
                    z,
                    0.0,
                    lat.dx * lat.dx,
                    Kind::Wall,
                );
            }
        }
        (p, lat)
    }

    /// Reorder every array: new index i holds old index `order[i]` (see
    /// [`apply`]; [`Particles::permute_with`] with scratch space of its own).
    pub fn permute(&mut self, order: &[u32], _scratch: &mut Vec<f64>) {
        self.permute_with(order, &mut PermuteScratch::default());
    }

    /// Reorder every array: new index i holds old index `order[i]`, which
    /// must be a permutation of 0..n. One gather of all arrays over fixed
    /// chunks of new indices in parallel (a gather: the same values whatever
    /// the threads) into `scratch`, whose arrays are then swapped in.
    pub fn permute_with(&mut self, order: &[u32], scratch: &mut PermuteScratch) {
        let n = self.len();
        assert_eq!(order.len(), n, "a permutation of every particle");
        let PermuteScratch { f, kind, id, turb } = scratch;
        for v in f.iter_mut() {
            v.resize(n, 0.0);
        }
        kind.resize(n, Kind::Fluid);
        id.resize(n, 0);
        {
            // every source array exactly n long, so one check of o < n covers all
            let (x, z, u, w) = (&self.x[..n], &self.z[..n], &self.u[..n], &self.w[..n]);
            let (rho, mass, ks, is) = (
                &self.rho[..n],
                &self.mass[..n],
                &self.kind[..n],
                &self.id[..n],
            );
            let [fx, fz, fu, fw, fr, fm] = f;
            par_chunks(
                [
                    &mut fx[..],
                    &mut fz[..],
                    &mut fu[..],
                    &mut fw[..],
                    &mut fr[..],
                    &mut fm[..],
                ],
                n,
                CHUNK,
            )
            .zip(kind[..n].par_chunks_mut(CHUNK))
            .zip(id[..n].par_chunks_mut(CHUNK))
            .for_each(|(((lo, [tx, tz, tu, tw, tr, tm]), tk), ti)| {
                for i in 0..tx.len() {
                    let o = order[lo + i] as usize;
                    tx[i] = x[o];
                    tz[i] = z[o];
                    tu[i] = u[o];
                    tw[i] = w[o];
                    tr[i] = rho[o];
                    tm[i] = mass[o];
                    tk[i] = ks[o];
                    ti[i] = is[o];
                }
            });
        }
        let [fx, fz, fu, fw, fr, fm] = f;
        std::mem::swap(&mut self.x, fx);
        std::mem::swap(&mut self.z, fz);
        std::mem::swap(&mut self.u, fu);
        std::mem::swap(&mut self.w, fw);
        std::mem::swap(&mut self.rho, fr);
        std::mem::swap(&mut self.mass, fm);
        std::mem::swap(&mut self.kind, kind);
        std::mem::swap(&mut self.id, id);
        if !self.k.is_empty() {
            // the k-ε fields (docs/sph.md §9), the same gather
            let [fk, fe] = turb;
            fk.resize(n, 0.0);
            fe.resize(n, 0.0);
            let (k, e) = (&self.k[..n], &self.eps[..n]);
            par_chunks([&mut fk[..], &mut fe[..]], n, CHUNK).for_each(|(lo, [tk, te])| {
                for i in 0..tk.len() {
                    let o = order[lo + i] as usize;
                    tk[i] = k[o];
                    te[i] = e[o];
                }
            });
            std::mem::swap(&mut self.k, fk);
            std::mem::swap(&mut self.eps, fe);
        }
    }

    /// Indices sorted by permanent id (for output).
    pub fn by_id(&self) -> Vec<usize> {
        let mut idx = vec![0usize; self.len()];
        for (i, &id) in self.id.iter().enumerate() {
            idx[id as usize] = i;
        }
        idx
    }
}

/// Scratch space of [`Particles::permute_with`] (kept between steps to
/// reuse its memory).
#[derive(Debug, Clone, Default)]
pub struct PermuteScratch {
    f: [Vec<f64>; 6],
    kind: Vec<Kind>,
    id: Vec<u32>,
    turb: [Vec<f64>; 2],
}

/// Particles per chunk of the parallel per-particle loops ([`par_chunks`]):
/// these loops cost 5–30 instructions per particle, so a chunk of 1024 is
/// worth a task (with 256 the tasks' scheduling cost more than they gave:
/// criterion at 2 mm, 1 thread 2.17–2.25 M particle-steps/s with 256, 2.22–
/// 2.32 M with 1024; 2 threads 3.76–3.97 M and 4.01–4.24 M).
pub const CHUNK: usize = 1024;

/// The first `n` entries of each slice of `vs` cut into the same chunks of
/// `len` entries, as a parallel iterator of (index of the chunk's first
/// entry, the chunks), one chunk per task. The chunks are fixed by `n` and
/// `len`, never by the thread count; the loops that use this compute each
/// particle's values from that particle's inputs alone (or take maxima), so
/// their results are the same bits for any thread count and any chunking.
pub fn par_chunks<T: Send, const K: usize>(
    vs: [&mut [T]; K],
    n: usize,
    len: usize,
) -> impl IndexedParallelIterator<Item = (usize, [&mut [T]; K])> {
    let mut its = vs.map(|v| v[..n].chunks_mut(len));
    (0..n.div_ceil(len))
        .map(|c| {
            (
                c * len,
                its.each_mut().map(|it| it.next().expect("a chunk")),
            )
        })
        .collect::<Vec<_>>()
        .into_par_iter()
        .with_max_len(1)
}

/// Reorder one array: new index i holds old index `order[i]` (`tmp` is
/// scratch space).
pub fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32], tmp: &mut Vec<T>) {
    tmp.clear();
    tmp.extend(order.iter().map(|&o| v[o as usize]));
    std::mem::swap(v, tmp);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn column_fills_exactly_to_surface() {
        let case = Case::paper()
            .with_overrides(&["sph.particle_spacing=0.004"])
            .unwrap();
        let (p, lat) = Particles::lattice(&case, &|_| 0.0);
        assert_eq!(lat.nx, 50);
        // 58 mm / 4 mm = 14.5 rows -> 15 rows of 3.8667 mm (round half away from zero)
        let top =
            p.z.iter()
                .zip(&p.kind)
                .filter(|(_, k)| **k == Kind::Fluid)
                .map(|(z, _)| *z)
                .fold(f64::MIN, f64::max);
        assert!((top + 0.5 * lat.dz - case.flow.depth).abs() < 1e-12);
        let volume: f64 = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid)
            .map(|i| p.mass[i] / p.rho[i])
            .sum();
        assert!((volume / case.sph.length - case.column_height()).abs() < 1e-12);
        assert_eq!(p.len(), 50 * lat.nz + 50 * case.wall_layers());
    }

    #[test]
    fn permute_moves_every_array() {
        let case = Case::paper()
            .with_overrides(&["sph.particle_spacing=0.004"])
            .unwrap();
        let (mut p, _) = Particles::lattice(&case, &|z| z);
        let q = p.clone();
        let order: Vec<u32> = (0..p.len() as u32).rev().collect();
        p.permute(&order, &mut Vec::new());
        let n = p.len();
        assert_eq!(p.z[0], q.z[n - 1]);
        assert_eq!(p.u[0], q.u[n - 1]);
        assert_eq!(p.id[0], q.id[n - 1]);
        assert_eq!(p.kind[0], q.kind[n - 1]);
        let by = p.by_id();
        assert_eq!(p.id[by[5]], 5);
    }
}
