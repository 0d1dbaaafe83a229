//! Pass B: the momentum equation (B.1), pair-symmetric over stripes.

use super::*;

/// Stripe length of pass B before balancing: the number of stripes is
/// n / this, fixed by the particle count alone (never by the thread count).
pub(super) fn stripe_len(n: usize) -> usize {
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
    let split = prm.pressure_gradient == PressureGradient::HydrostaticSplit;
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
            if prm.pressure_gradient == PressureGradient::Difference {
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
                    prm.g * (prm.split_fraction * prm.rho0 / pt.rho[a] - 1.0)
                } else {
                    -prm.g
                };
                // the drag of pass D (run by pass A on these positions and velocities)
                o[0] += prm.g * prm.slope + f.drag[a];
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
