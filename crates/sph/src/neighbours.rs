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
    /// neighbouring columns of each column (deduplicated when ncx < 3).
    cols: Vec<([usize; 3], usize)>,
}

impl Grid {
    /// Grid over x ∈ [0, L), z ∈ [z_lo, z_hi] with cells of at least `support` (m).
    pub fn new(length: f64, z_lo: f64, z_hi: f64, support: f64) -> Grid {
        let ncx = ((length / support).floor() as usize).max(1);
        let cell_w = length / ncx as f64;
        let ncz = (((z_hi - z_lo) / support).ceil() as usize).max(1);
        let cols = (0..ncx)
            .map(|ix| {
                let mut c = [0usize; 3];
                let mut n = 0;
                for d in [ncx - 1, 0, 1] {
                    let j = (ix + d) % ncx;
                    if !c[..n].contains(&j) {
                        c[n] = j;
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
            cell_h: support,
            z0: z_lo,
            support2: support * support,
            cell_start: vec![0; ncx * ncz + 1],
            sorted: Vec::new(),
            cell_of: Vec::new(),
            cols,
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
        let z_lo = iz.saturating_sub(1);
        let z_hi = (iz + 1).min(self.ncz - 1);
        for row in z_lo..=z_hi {
            for &col in &cols[..nc] {
                let c = row * self.ncx + col;
                let (s, e) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
                for &b in &self.sorted[s..e] {
                    let b = b as usize;
                    if b == a {
                        continue;
                    }
                    let dx = self.dx(xa, x[b]);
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
