//! The block loop shared by the passes (and the k-ε transport): the pair
//! geometry of [`LANES`] candidates at a time ([`blocks!`]), the padded-field
//! reads, and the run-time choice of vector lanes ([`dispatch!`], [`entries!`]).

use super::*;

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
pub(super) fn lanes_mut(v: &mut [f64], j: usize) -> &mut [f64; LANES] {
    debug_assert!(j + LANES <= v.len());
    // SAFETY: j + LANES <= v.len() (see above); [f64; LANES] has the
    // alignment of f64.
    unsafe { &mut *(v.as_mut_ptr().add(j) as *mut [f64; LANES]) }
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
