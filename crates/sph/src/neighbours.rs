//! Cell-linked list, periodic in x (minimum image), rebuilt every step by a
//! counting sort of the particles by cell: O(N), and the sorted order is
//! used to permute the particle arrays for memory locality.
//!
//! Cells are at least the kernel support 2h wide, so all neighbours of a
//! particle are in its own and the eight surrounding cells.

/// The cell grid and the particles sorted by cell.
#[derive(Debug, Clone)]
pub struct Grid {
    /// Periodic length L (m).
    pub length: f64,
    ncx: usize,
    ncz: usize,
    cell_w: f64,
    cell_h: f64,
    z0: f64,
    support2: f64,
    /// cell c holds sorted[cell_start[c]..cell_start[c+1]].
    cell_start: Vec<u32>,
    /// Particle indices sorted by cell (stable: index order within a cell).
    pub sorted: Vec<u32>,
    cell_of: Vec<u32>,
    /// Neighbouring columns of each column with the x shift that maps
    /// their particles next to it (deduplicated, shift NaN = use the
    /// minimum image, when there are too few columns).
    cols: Vec<([(usize, f64); 2 * REACH + 1], usize)>,
    /// Sorted order is the identity (cells are contiguous index ranges).
    identity: bool,
}

/// Cells are support/REACH wide; the search covers ±REACH cells.
const REACH: usize = 2;

impl Grid {
    /// Grid over x ∈ [0, L), z ∈ [z_lo, z_hi] with cells of at least
    /// `support` (m), the search radius.
    pub fn new(length: f64, z_lo: f64, z_hi: f64, support: f64) -> Grid {
        let cell = support / REACH as f64;
        let ncx = ((length / cell).floor() as usize).max(1);
        let cell_w = length / ncx as f64;
        let ncz = (((z_hi - z_lo) / cell).ceil() as usize).max(1);
        let safe = ncx > 2 * REACH;
        let cols = (0..ncx)
            .map(|ix| {
                let mut c = [(0usize, f64::NAN); 2 * REACH + 1];
                let mut n = 0;
                for d in -(REACH as isize)..=REACH as isize {
                    let j = (ix as isize + d).rem_euclid(ncx as isize) as usize;
                    let shift = if !safe {
                        f64::NAN
                    } else if ix as isize + d < 0 {
                        -length
                    } else if ix as isize + d >= ncx as isize {
                        length
                    } else {
                        0.0
                    };
                    if !c[..n].iter().any(|e| e.0 == j) {
                        c[n] = (j, shift);
                        n += 1;
                    }
                }
                (c, n)
            })
            .collect();
        Grid {
            length,
            ncx,
            ncz,
            cell_w,
            cell_h: cell,
            z0: z_lo,
            support2: support * support,
            cell_start: vec![0; ncx * ncz + 1],
            sorted: Vec::new(),
            cell_of: Vec::new(),
            cols,
            identity: false,
        }
    }

    #[inline(always)]
    fn cell_coords(&self, x: f64, z: f64) -> (usize, usize) {
        let ix = ((x / self.cell_w) as isize).clamp(0, self.ncx as isize - 1) as usize;
        let iz = (((z - self.z0) / self.cell_h).floor() as isize).clamp(0, self.ncz as isize - 1)
            as usize;
        (ix, iz)
    }

    /// Counting sort of the particles by cell (O(N)).
    pub fn build(&mut self, x: &[f64], z: &[f64]) {
        let n = x.len();
        let mut cell_of = std::mem::take(&mut self.cell_of);
        cell_of.clear();
        cell_of.extend((0..n).map(|i| {
            let (ix, iz) = self.cell_coords(x[i], z[i]);
            (iz * self.ncx + ix) as u32
        }));
        self.cell_of = cell_of;
        self.cell_start.iter_mut().for_each(|c| *c = 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..self.ncx * self.ncz {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.resize(n, 0);
        let mut next = self.cell_start.clone();
        for (i, &c) in self.cell_of.iter().enumerate() {
            let k = &mut next[c as usize];
            self.sorted[*k as usize] = i as u32;
            *k += 1;
        }
        self.identity = self.sorted.iter().enumerate().all(|(i, &s)| i as u32 == s);
    }

    /// Minimum-image x distance x_a − x_b.
    #[inline(always)]
    pub fn dx(&self, xa: f64, xb: f64) -> f64 {
        let mut d = xa - xb;
        let half = 0.5 * self.length;
        if d > half {
            d -= self.length;
        } else if d < -half {
            d += self.length;
        }
        d
    }

    /// Call `f(b, dx, dz, r)` for every particle b ≠ a within the support of
    /// particle a (dx = x_a − x_b minimum image, dz = z_a − z_b, r = |r_ab| > 0),
    /// in a fixed order.
    #[inline(always)]
    pub fn for_each_neighbour<F: FnMut(usize, f64, f64, f64)>(
        &self,
        a: usize,
        x: &[f64],
        z: &[f64],
        mut f: F,
    ) {
        let (xa, za) = (x[a], z[a]);
        let (ix, iz) = self.cell_coords(xa, za);
        let (cols, nc) = self.cols[ix];
        let z_lo = iz.saturating_sub(REACH);
        let z_hi = (iz + REACH).min(self.ncz - 1);
        for row in z_lo..=z_hi {
            for &(col, shift) in &cols[..nc] {
                let c = row * self.ncx + col;
                let (s, e) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
                for &b in &self.sorted[s..e] {
                    let b = b as usize;
                    if b == a {
                        continue;
                    }
                    let dx = if shift.is_nan() {
                        self.dx(xa, x[b])
                    } else {
                        xa - (x[b] + shift)
                    };
                    let dz = za - z[b];
                    let r2 = dx * dx + dz * dz;
                    if r2 < self.support2 && r2 > 0.0 {
                        f(b, dx, dz, r2.sqrt());
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};

    fn brute(a: usize, x: &[f64], z: &[f64], l: f64, s: f64) -> Vec<usize> {
        let mut v = Vec::new();
        for b in 0..x.len() {
            if b == a {
                continue;
            }
            let mut dx = (x[a] - x[b]).rem_euclid(l);
            if dx > 0.5 * l {
                dx -= l;
            }
            let dz = z[a] - z[b];
            let r2 = dx * dx + dz * dz;
            if r2 < s * s && r2 > 0.0 {
                v.push(b);
            }
        }
        v
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn matches_brute_force(seed in 0u64..1_000_000, n in 2usize..300,
                               cells in 1usize..9, frac in 0.3f64..1.0) {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let support = 0.01;
            let l = support * (cells as f64 + frac) ;
            let (zlo, zhi) = (-0.02, 0.03);
            let x: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..l)).collect();
            let z: Vec<f64> = (0..n).map(|_| rng.gen_range(zlo..zhi)).collect();
            let mut g = Grid::new(l, zlo, zhi, support);
            g.build(&x, &z);
            let s_eff = if l < 2.0 * support { 0.5 * l } else { support };
            for a in 0..n {
                let mut got = Vec::new();
                g.for_each_neighbour(a, &x, &z, |b, _, _, _| got.push(b));
                got.sort();
                if l >= 2.0 * support {
                    prop_assert_eq!(&got, &brute(a, &x, &z, l, support));
                } else {
                    // short domains: every brute-force neighbour within L/2 is found
                    let want = brute(a, &x, &z, l, s_eff);
                    for b in want { prop_assert!(got.contains(&b)); }
                }
            }
        }
    }
}

/// Per-particle neighbour lists of one evaluation: index, r_ab and
/// F_ab = (1/r) dW/dr, built once from the cell grid and reused by every
/// pass (the candidate test is branch-free; the kernel is evaluated once
/// per pair).
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    /// Slots per particle.
    pub cap: usize,
    /// Neighbours of particle a: slots a·cap .. a·cap + count[a].
    pub count: Vec<u32>,
    /// Neighbour index b.
    pub idx: Vec<u32>,
    /// x_a − x_b (m), minimum image.
    pub dx: Vec<f64>,
    /// z_a − z_b (m).
    pub dz: Vec<f64>,
    /// F_ab (1/m⁴).
    pub f: Vec<f64>,
}

impl NeighbourList {
    /// Neighbour slots of particle a.
    #[inline(always)]
    pub fn range(&self, a: usize) -> std::ops::Range<usize> {
        let s = a * self.cap;
        s..s + self.count[a] as usize
    }

    /// Recompute r_ab and F_ab of the listed pairs for moved particles
    /// (pairs beyond the support get F = 0 exactly).
    pub fn refresh<K: crate::kernel::Kernel>(&mut self, k: &K, grid: &Grid, x: &[f64], z: &[f64]) {
        use rayon::prelude::*;
        let cap = self.cap;
        let count = &self.count;
        let idx = &self.idx;
        self.dx
            .par_chunks_mut(cap)
            .zip(self.dz.par_chunks_mut(cap))
            .zip(self.f.par_chunks_mut(cap))
            .enumerate()
            .with_min_len(256)
            .for_each(|(a, ((ddx, ddz), ff))| {
                let m = count[a] as usize;
                let (xa, za) = (x[a], z[a]);
                let ib = &idx[a * cap..a * cap + m];
                for j in 0..m {
                    let b = ib[j] as usize;
                    let dx = grid.dx(xa, x[b]);
                    let dz = za - z[b];
                    ddx[j] = dx;
                    ddz[j] = dz;
                    ff[j] = k.f((dx * dx + dz * dz).sqrt());
                }
            });
    }

    /// Build from the grid (which must be built for these positions), with
    /// all pairs closer than the grid's search radius (support + skin).
    /// `cap_hint` slots per particle; grows (and rebuilds) on overflow.
    pub fn build<K: crate::kernel::Kernel>(
        &mut self,
        k: &K,
        grid: &Grid,
        x: &[f64],
        z: &[f64],
        cap_hint: usize,
    ) {
        use rayon::prelude::*;
        let n = x.len();
        if self.cap < cap_hint {
            self.cap = cap_hint;
        }
        loop {
            let cap = self.cap;
            self.count.resize(n, 0);
            self.idx.resize(n * cap, 0);
            self.dx.resize(n * cap, 0.0);
            self.dz.resize(n * cap, 0.0);
            self.f.resize(n * cap, 0.0);
            let overflow = std::sync::atomic::AtomicBool::new(false);
            self.count
                .par_iter_mut()
                .zip(self.idx.par_chunks_mut(cap))
                .zip(self.dx.par_chunks_mut(cap))
                .zip(self.dz.par_chunks_mut(cap))
                .zip(self.f.par_chunks_mut(cap))
                .enumerate()
                .with_min_len(256)
                .for_each(|(a, ((((cnt, idx), ddx), ddz), ff))| {
                    let m = grid.candidates(a, x, z, idx, ddx, ddz);
                    if m > cap {
                        overflow.store(true, std::sync::atomic::Ordering::Relaxed);
                        *cnt = 0;
                        return;
                    }
                    for j in 0..m {
                        let r = (ddx[j] * ddx[j] + ddz[j] * ddz[j]).sqrt();
                        ff[j] = k.f(r);
                    }
                    *cnt = m as u32;
                });
            if !overflow.load(std::sync::atomic::Ordering::Relaxed) {
                return;
            }
            self.cap = self.cap * 3 / 2 + 8;
        }
    }
}

impl Grid {
    /// Write the neighbours of a (within the support, b ≠ a) into the
    /// slices, in the fixed cell order; returns their number, or
    /// `slots.len() + 1` if they do not fit.
    #[inline(always)]
    fn candidates(
        &self,
        a: usize,
        x: &[f64],
        z: &[f64],
        idx: &mut [u32],
        ddx: &mut [f64],
        ddz: &mut [f64],
    ) -> usize {
        let cap = idx.len();
        let (xa, za) = (x[a], z[a]);
        let (ix, iz) = self.cell_coords(xa, za);
        let (cols, nc) = self.cols[ix];
        let z_lo = iz.saturating_sub(REACH);
        let z_hi = (iz + REACH).min(self.ncz - 1);
        let s2 = self.support2;
        let mut m = 0usize;
        for row in z_lo..=z_hi {
            for &(col, shift) in &cols[..nc] {
                let c = row * self.ncx + col;
                let (s, e) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
                if e - s > cap - m.min(cap) {
                    // slow path near overflow: exact check per candidate
                    for k in s..e {
                        let b = self.sorted[k] as usize;
                        let dx = if shift.is_nan() {
                            self.dx(xa, x[b])
                        } else {
                            xa - (x[b] + shift)
                        };
                        let dz = za - z[b];
                        let r2 = dx * dx + dz * dz;
                        if r2 < s2 && r2 > 0.0 && b != a {
                            if m == cap {
                                return cap + 1;
                            }
                            idx[m] = b as u32;
                            ddx[m] = dx;
                            ddz[m] = dz;
                            m += 1;
                        }
                    }
                    continue;
                }
                // fast path: branch-free append (room for e - s more)
                if self.identity && !shift.is_nan() {
                    let xs = &x[s..e];
                    let zs = &z[s..e];
                    for (o, (&xb, &zb)) in xs.iter().zip(zs).enumerate() {
                        let b = s + o;
                        let dx = xa - (xb + shift);
                        let dz = za - zb;
                        let r2 = dx * dx + dz * dz;
                        idx[m] = b as u32;
                        ddx[m] = dx;
                        ddz[m] = dz;
                        m += (r2 < s2 && r2 > 0.0 && b != a) as usize;
                    }
                } else {
                    for &b in &self.sorted[s..e] {
                        let bi = b as usize;
                        let dx = if shift.is_nan() {
                            self.dx(xa, x[bi])
                        } else {
                            xa - (x[bi] + shift)
                        };
                        let dz = za - z[bi];
                        let r2 = dx * dx + dz * dz;
                        idx[m] = b;
                        ddx[m] = dx;
                        ddz[m] = dz;
                        m += (r2 < s2 && r2 > 0.0 && bi != a) as usize;
                    }
                }
            }
        }
        m
    }
}

#[cfg(test)]
mod list_tests {
    use super::*;
    use crate::kernel::{Kernel, WendlandC2};
    use rand::{Rng, SeedableRng};

    #[test]
    fn list_equals_grid_walk_and_grows() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let l = 0.1;
        let n = 2000;
        let x: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..l)).collect();
        let z: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..0.05)).collect();
        let k = WendlandC2::new(0.004);
        let mut g = Grid::new(l, -0.01, 0.06, k.support());
        g.build(&x, &z);
        let mut nl = NeighbourList::default();
        nl.build(&k, &g, &x, &z, 4); // far too small: must grow
        for a in 0..n {
            let mut want = Vec::new();
            g.for_each_neighbour(a, &x, &z, |b, dx, _, r| want.push((b, dx, k.f(r))));
            let got: Vec<(usize, f64, f64)> = nl
                .range(a)
                .map(|j| (nl.idx[j] as usize, nl.dx[j], nl.f[j]))
                .collect();
            assert_eq!(got, want);
        }
    }
}
