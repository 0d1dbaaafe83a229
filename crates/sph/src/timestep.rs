//! Time-step limits (Monaghan 1989; DualSPHysics `DtVariable`): each limit
//! named, the smallest binds.
//!
//! ```text
//! dt_cfl   = C h / (c0 + max|u|)          (T.1)
//! dt_force = C sqrt(h / max|Du/Dt|)       (T.2)
//! dt_visc  = 0.125 h² / (ν0 + max ν_t)    (T.3)
//! ```

use serde::{Deserialize, Serialize};

use crate::forces::{Fields, Params};
use crate::particles::{Kind, Particles, CHUNK};
use rayon::prelude::*;

/// Which limit bound the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DtLimit {
    /// Acoustic CFL (T.1).
    Cfl,
    /// Force (T.2).
    Force,
    /// Viscous (T.3).
    Viscous,
}

impl std::fmt::Display for DtLimit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            DtLimit::Cfl => "cfl",
            DtLimit::Force => "force",
            DtLimit::Viscous => "viscous",
        })
    }
}

/// The maxima the limits take over the fluid particles: [max |u|,
/// max |Du/Dt|, max ν_t]; start from [0; 3] and fold with [`max3`].
#[derive(Debug, Clone, Copy)]
pub struct Maxima {
    laminar: bool,
}

impl Maxima {
    /// For these parameters.
    pub fn new(prm: &Params) -> Maxima {
        // laminar: l = 0, so ν_t = 0 (0 · s is 0 or NaN, which max skips)
        Maxima {
            laminar: matches!(prm.closure, physics::Closure::Laminar),
        }
    }

    /// Take fluid particle (u, w, Du/Dt, ∇u, z) into `m`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &self,
        prm: &Params,
        m: &mut [f64; 3],
        u: f64,
        w: f64,
        ac: [f64; 2],
        g: [f64; 4],
        z: f64,
    ) {
        m[0] = m[0].max((u * u + w * w).sqrt());
        m[1] = m[1].max((ac[0] * ac[0] + ac[1] * ac[1]).sqrt());
        if !self.laminar {
            let sxz = 0.5 * (g[1] + g[2]);
            let s = (2.0 * (g[0] * g[0] + g[3] * g[3] + 2.0 * sxz * sxz)).sqrt();
            let l = prm.closure.length(z);
            m[2] = m[2].max(l * l * s);
        }
    }
}

/// Elementwise maximum of two [`Maxima`] results.
pub fn max3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0].max(b[0]), a[1].max(b[1]), a[2].max(b[2])]
}

/// The three limits (s). The maxima are taken in parallel over fixed
/// chunks, then over the chunks in order: the same bits for any thread
/// count (and the same as one loop: a maximum of values ≥ +0 does not
/// depend on the order).
pub fn limits(prm: &Params, p: &Particles, f: &Fields) -> [f64; 3] {
    let n = p.len();
    let mx = Maxima::new(prm);
    let m = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .with_max_len(1)
        .map(|c| {
            let mut m = [0.0f64; 3];
            for a in c * CHUNK..((c + 1) * CHUNK).min(n) {
                if p.kind[a] == Kind::Fluid {
                    mx.add(prm, &mut m, p.u[a], p.w[a], f.acc[a], f.a[a].grad, p.z[a]);
                }
            }
            m
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold([0.0; 3], max3);
    limits_of(prm, m)
}

/// The three limits (s) from the maxima [max |u|, max |Du/Dt|, max ν_t].
pub fn limits_of(prm: &Params, m: [f64; 3]) -> [f64; 3] {
    let [umax, amax, nut] = m;
    let h = prm.h;
    [
        prm.cfl * h / (prm.c0 + umax),
        if amax > 0.0 {
            prm.cfl * (h / amax).sqrt()
        } else {
            f64::INFINITY
        },
        0.125 * h * h / (prm.nu0 + nut),
    ]
}

/// dt = min of the limits, and which one binds.
pub fn dt(prm: &Params, p: &Particles, f: &Fields) -> (f64, DtLimit) {
    binding(limits(prm, p, f))
}

/// The smallest of the limits, and which one it is.
pub fn binding(l: [f64; 3]) -> (f64, DtLimit) {
    let mut best = (l[0], DtLimit::Cfl);
    if l[1] < best.0 {
        best = (l[1], DtLimit::Force);
    }
    if l[2] < best.0 {
        best = (l[2], DtLimit::Viscous);
    }
    best
}
