//! Cell-linked list, periodic in x (minimum image), rebuilt every
//! evaluation by a counting sort of the particles by cell: O(N). The solver
//! permutes the particle arrays into that order before each evaluation, so
//! a cell is a contiguous index range, and so is each row of a particle's
//! stencil: cells are support/2 wide and rows are stored column after
//! column, so the ±2 columns of one row are one index range (two at the
//! periodic seam). The force passes loop over these ranges directly
//! ([`Grid::stencil`]): no neighbour lists are stored, and the loops read
//! contiguous memory the compiler vectorises (docs/performance.md).

use rayon::prelude::*;

/// The column runs (first, last, x shift) of one column's stencil.
type Runs = [(usize, usize, f64); 2 * REACH + 1];

#[cfg(test)]
/// Most segments of one stencil: 2·REACH + 1 rows of at most 2·REACH + 1
/// runs (columns one by one on very short domains).
pub const SEGMENTS: usize = (2 * REACH + 1) * (2 * REACH + 1);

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
    /// Scratch of the scatter in [`Grid::build`].
    next: Vec<u32>,
    /// (column, row) of every particle in index order, valid when the
    /// order is the identity ([`Grid::stencil_of`]).
    cells: Vec<[u32; 2]>,
    /// Neighbouring columns of each column with the x shift that maps
    /// their particles next to it (deduplicated, shift NaN = use the
    /// minimum image, when there are too few columns).
    cols: Vec<([(usize, f64); 2 * REACH + 1], usize)>,
    /// Per column: the stencil's columns as at most two runs of adjacent
    /// columns (first, last, x shift), when there are enough columns for
    /// runs to be disjoint (`safe`); otherwise one run per column with a
    /// NaN shift (minimum image per candidate).
    runs: Vec<(Runs, usize)>,
    /// Sorted order is the identity (cells are contiguous index ranges).
    identity: bool,
}

/// One contiguous candidate range of a particle's stencil: indices
/// `start..end`, whose x positions are seen shifted by `shift` (m), or
/// through the minimum image where `shift` is NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// First index.
    pub start: usize,
    /// One past the last index.
    pub end: usize,
    /// x shift (m) of the candidates, NaN = minimum image.
    pub shift: f64,
}

/// The stencil of one particle (see [`Grid::stencil`]): rows
/// `row_lo..=row_hi`, each with the same column runs.
#[derive(Debug, Clone, Copy)]
pub struct Stencil<'g> {
    grid: &'g Grid,
    runs: &'g [(usize, usize, f64)],
    /// First row.
    pub row_lo: usize,
    /// Last row.
    pub row_hi: usize,
    own_row: usize,
    clip: usize,
}

impl Stencil<'_> {
    /// The stencil without its rows below `row` (which hold no particle
    /// with z ≥ the z that [`Grid::row`] gave `row`).
    #[inline(always)]
    pub fn from_row(self, row: usize) -> Self {
        Stencil {
            row_lo: self.row_lo.max(row),
            ..self
        }
    }

    /// Number of runs per row.
    #[inline(always)]
    pub fn runs(&self) -> usize {
        self.runs.len()
    }

    /// The candidate range of run `r` of row `row` (possibly empty).
    #[inline(always)]
    pub fn segment(&self, row: usize, r: usize) -> Segment {
        let (c0, c1, shift) = self.runs[r];
        let base = row * self.grid.ncx;
        let mut start = self.grid.cell_start[base + c0] as usize;
        let end = self.grid.cell_start[base + c1 + 1] as usize;
        if row == self.own_row {
            start = start.max(self.clip);
        }
        Segment { start, end, shift }
    }

    /// The non-empty segments in order, with their number (tests).
    #[cfg(test)]
    fn collect(self) -> ([Segment; SEGMENTS], usize) {
        let mut out = [Segment {
            start: 0,
            end: 0,
            shift: 0.0,
        }; SEGMENTS];
        let mut n = 0;
        for row in self.row_lo..=self.row_hi {
            for r in 0..self.runs() {
                let sg = self.segment(row, r);
                if sg.end > sg.start {
                    out[n] = sg;
                    n += 1;
                }
            }
        }
        (out, n)
    }
}

/// Cells are support/REACH wide; the search covers ±REACH cells.
const REACH: usize = 2;

/// The deduplicated columns ix−REACH..=ix+REACH with the x shift that maps
/// their particles next to column ix (NaN = minimum image, too few columns).
fn cols_of(
    ix: usize,
    ncx: usize,
    length: f64,
    safe: bool,
) -> ([(usize, f64); 2 * REACH + 1], usize) {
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
}

impl Grid {
    /// Grid over x ∈ [0, L), z ∈ [z_lo, z_hi] with cells of at least
    /// `support` (m), the search radius.
    pub fn new(length: f64, z_lo: f64, z_hi: f64, support: f64) -> Grid {
        let cell = support / REACH as f64;
        let ncx = ((length / cell).floor() as usize).max(1);
        let cell_w = length / ncx as f64;
        let ncz = (((z_hi - z_lo) / cell).ceil() as usize).max(1);
        let safe = ncx > 2 * REACH;
        let cols = (0..ncx).map(|ix| cols_of(ix, ncx, length, safe)).collect();
        let runs = (0..ncx)
            .map(|ix| {
                let mut r = [(0usize, 0usize, f64::NAN); 2 * REACH + 1];
                if !safe {
                    let (c, n) = cols_of(ix, ncx, length, safe);
                    for (k, e) in c[..n].iter().enumerate() {
                        r[k] = (e.0, e.0, f64::NAN);
                    }
                    return (r, n);
                }
                let (lo, hi) = (ix as isize - REACH as isize, ix as isize + REACH as isize);
                let mut n = 0;
                if lo < 0 {
                    r[n] = ((lo + ncx as isize) as usize, ncx - 1, -length);
                    n += 1;
                }
                r[n] = (lo.max(0) as usize, (hi as usize).min(ncx - 1), 0.0);
                n += 1;
                if hi >= ncx as isize {
                    r[n] = (0, (hi - ncx as isize) as usize, length);
                    n += 1;
                }
                (r, n)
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
            next: Vec::new(),
            cells: Vec::new(),
            cols,
            runs,
            identity: false,
        }
    }

    #[inline(always)]
    fn cell_coords(&self, x: f64, z: f64) -> (usize, usize) {
        let ix = ((x / self.cell_w) as isize).clamp(0, self.ncx as isize - 1) as usize;
        // truncation, not floor: the two differ only below 0, which the
        // clamp maps to row 0 either way (and floor is a call without SSE4.1)
        let iz = (((z - self.z0) / self.cell_h) as isize).clamp(0, self.ncz as isize - 1) as usize;
        (ix, iz)
    }

    /// Counting sort of the particles by cell (O(N)): the cells of the
    /// particles in parallel (fixed chunks), then the count and the stable
    /// scatter (skipped when the cells are already in order, the sorted
    /// order then being the identity). The result is the unique stable
    /// order, whatever the threads.
    pub fn build(&mut self, x: &[f64], z: &[f64]) {
        let n = x.len();
        let mut cell_of = std::mem::take(&mut self.cell_of);
        cell_of.resize(n, 0);
        let mut cells = std::mem::take(&mut self.cells);
        cells.resize(n, [0, 0]);
        let len = crate::particles::CHUNK;
        let g = &*self;
        // per chunk: are its cells non-decreasing?
        let ordered: Vec<bool> = cell_of
            .par_chunks_mut(len)
            .zip(cells.par_chunks_mut(len))
            .enumerate()
            .map(|(c, (out, xz))| {
                let lo = c * len;
                for (i, (o, xz)) in out.iter_mut().zip(xz.iter_mut()).enumerate() {
                    let (ix, iz) = g.cell_coords(x[lo + i], z[lo + i]);
                    *o = (iz * g.ncx + ix) as u32;
                    *xz = [ix as u32, iz as u32];
                }
                out.windows(2).all(|w| w[0] <= w[1])
            })
            .collect();
        self.cells = cells;
        self.identity = ordered.iter().all(|&o| o)
            && (len..n).step_by(len).all(|i| cell_of[i - 1] <= cell_of[i]);
        self.cell_start.iter_mut().for_each(|c| *c = 0);
        for &c in &cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..self.ncx * self.ncz {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.resize(n, 0);
        if self.identity {
            for (i, s) in self.sorted.iter_mut().enumerate() {
                *s = i as u32;
            }
        } else {
            let mut next = std::mem::take(&mut self.next);
            next.clear();
            next.extend_from_slice(&self.cell_start);
            for (i, &c) in cell_of.iter().enumerate() {
                let k = &mut next[c as usize];
                self.sorted[*k as usize] = i as u32;
                *k += 1;
            }
            self.next = next;
        }
        self.cell_of = cell_of;
    }

    /// The grid after the particles were permuted into its sorted order:
    /// the cells keep their ranges, the order becomes the identity (what a
    /// second [`Grid::build`] on the permuted positions would give, without
    /// recomputing the cells).
    pub fn permuted(&mut self) {
        // (cell_of is scratch space of `build`, not read elsewhere)
        for (i, s) in self.sorted.iter_mut().enumerate() {
            *s = i as u32;
        }
        // the cells of the new order: each cell's index range, in parallel
        // over fixed chunks of indices
        let (cs, ncx) = (&self.cell_start, self.ncx);
        self.cells
            .par_chunks_mut(crate::particles::CHUNK)
            .enumerate()
            .for_each(|(k, out)| {
                let lo = k * crate::particles::CHUNK;
                // the cell of index lo: the last c with cell_start[c] <= lo
                let mut c = cs.partition_point(|&s| s as usize <= lo) - 1;
                for (i, o) in out.iter_mut().enumerate() {
                    while cs[c + 1] as usize <= lo + i {
                        c += 1;
                    }
                    *o = [(c % ncx) as u32, (c / ncx) as u32];
                }
            });
        self.identity = true;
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

    /// Is the sorted order the identity (the particle arrays are in cell
    /// order, as [`Grid::stencil`] needs)?
    pub fn is_identity(&self) -> bool {
        self.identity
    }

    /// Number of particles the grid was built for.
    pub fn len(&self) -> usize {
        self.sorted.len()
    }

    /// Built for no particles?
    pub fn is_empty(&self) -> bool {
        self.sorted.is_empty()
    }

    /// Search radius (m).
    pub fn support(&self) -> f64 {
        self.support2.sqrt()
    }

    /// Search radius squared (m²).
    #[inline(always)]
    pub fn support2(&self) -> f64 {
        self.support2
    }

    /// Periodic length of the grid (m).
    pub fn period(&self) -> f64 {
        self.length
    }

    /// The stencil of a particle at (xa, za): its rows and column runs,
    /// whose candidate ranges [`Stencil::segment`] gives; valid when the
    /// particle arrays are in cell order ([`Grid::is_identity`]).
    /// `forward_of`: Some(a) for the forward half of particle a's stencil
    /// (the candidates b > a: the rows above a's row in full, a's own row
    /// from a + 1 on). Every pair of stencil neighbours is in exactly one of
    /// the two particles' forward halves (the stencil is symmetric and cell
    /// order puts higher rows at higher indices), which is what a
    /// pair-symmetric pass visits once.
    #[inline(always)]
    pub fn stencil(&self, xa: f64, za: f64, forward_of: Option<usize>) -> Stencil<'_> {
        let (ix, iz) = self.cell_coords(xa, za);
        self.stencil_in(ix, iz, forward_of)
    }

    /// [`Grid::stencil`] of particle a at (xa, za), from the cell the grid
    /// stored for it (the particle arrays in cell order, the positions
    /// those of the build: the same stencil without recomputing the cell).
    #[inline(always)]
    pub fn stencil_of(&self, a: usize, xa: f64, za: f64, forward_of: Option<usize>) -> Stencil<'_> {
        debug_assert!(self.identity, "stencil_of needs the cell order");
        let [ix, iz] = self.cells[a];
        let (ix, iz) = (ix as usize, iz as usize);
        debug_assert_eq!((ix, iz), self.cell_coords(xa, za), "moved since the build");
        let _ = (xa, za);
        self.stencil_in(ix, iz, forward_of)
    }

    /// The stencil of cell (ix, iz) ([`Grid::stencil`]).
    #[inline(always)]
    fn stencil_in(&self, ix: usize, iz: usize, forward_of: Option<usize>) -> Stencil<'_> {
        let (runs, nr) = &self.runs[ix];
        let (row_lo, clip) = match forward_of {
            Some(a) => (iz, a + 1),
            None => (iz.saturating_sub(REACH), 0),
        };
        Stencil {
            grid: self,
            runs: &runs[..*nr],
            row_lo,
            row_hi: (iz + REACH).min(self.ncz - 1),
            own_row: iz,
            clip,
        }
    }

    /// The cell row of height z: a particle at z ≥ z' is in a row ≥ row(z').
    pub fn row(&self, z: f64) -> usize {
        self.cell_coords(0.0, z).1
    }

    /// The contiguous candidate ranges of the stencil of a particle at
    /// (xa, za), in a fixed order (rows bottom to top, runs left to right),
    /// empty ones left out. Returns the segments and their number (tests:
    /// the passes walk [`Grid::stencil`] in place).
    #[cfg(test)]
    pub fn segments(&self, xa: f64, za: f64) -> ([Segment; SEGMENTS], usize) {
        self.stencil(xa, za, None).collect()
    }

    /// The forward half of particle a's stencil (see [`Grid::stencil`];
    /// tests).
    #[cfg(test)]
    pub fn forward_segments(&self, a: usize, xa: f64, za: f64) -> ([Segment; SEGMENTS], usize) {
        self.stencil(xa, za, Some(a)).collect()
    }

    /// One past the last index any forward half of the particles up to
    /// index a (in cell order, at (xa, za)) reaches: the end of the top
    /// row of a's stencil.
    pub fn forward_end(&self, xa: f64, za: f64) -> usize {
        let (_, iz) = self.cell_coords(xa, za);
        let z_hi = (iz + REACH).min(self.ncz - 1);
        self.cell_start[(z_hi + 1) * self.ncx] as usize
    }

    /// Number of cell rows.
    pub fn rows(&self) -> usize {
        self.ncz
    }

    /// Number of cell columns.
    pub fn columns(&self) -> usize {
        self.ncx
    }

    /// Number of columns of a stencil row (at most 2·REACH + 1).
    pub fn span(&self) -> usize {
        self.ncx.min(2 * REACH + 1)
    }

    /// Rows of cells a stencil reaches above its own.
    pub fn reach(&self) -> usize {
        REACH
    }

    /// The first index of cell row r (r ≤ [`Grid::rows`]; the particle count
    /// for r = rows), in cell order.
    pub fn row_start(&self, r: usize) -> usize {
        self.cell_start[r.min(self.ncz) * self.ncx] as usize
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
            // the forward halves hold every stencil pair exactly once
            let (xs, zs): (Vec<f64>, Vec<f64>) = g.sorted.iter().map(|&i| (x[i as usize], z[i as usize])).unzip();
            let mut gs = Grid::new(l, zlo, zhi, support);
            gs.build(&xs, &zs);
            prop_assert!(gs.is_identity());
            let mut pairs = std::collections::BTreeMap::new();
            for a in 0..n {
                let (segs, ns) = gs.forward_segments(a, xs[a], zs[a]);
                for sg in &segs[..ns] {
                    prop_assert!(sg.end <= gs.forward_end(xs[a], zs[a]));
                    for b in sg.start..sg.end {
                        prop_assert!(b > a);
                        *pairs.entry((a, b)).or_insert(0) += 1;
                    }
                }
            }
            let mut full = std::collections::BTreeMap::new();
            for a in 0..n {
                let (segs, ns) = gs.segments(xs[a], zs[a]);
                for sg in &segs[..ns] {
                    for b in sg.start..sg.end {
                        if b != a {
                            *full.entry((a.min(b), a.max(b))).or_insert(0) += 1;
                        }
                    }
                }
            }
            // every unordered stencil pair: twice in the full stencils, once forward
            prop_assert!(pairs.values().all(|&c| c == 1));
            prop_assert!(full.values().all(|&c| c == 2));
            prop_assert_eq!(pairs.keys().collect::<Vec<_>>(), full.keys().collect::<Vec<_>>());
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
