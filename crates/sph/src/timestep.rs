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

/// The three limits (s). The maxima are taken in parallel over fixed
/// chunks, then over the chunks in order: the same bits for any thread
/// count (and the same as one loop: a maximum of values ≥ +0 does not
/// depend on the order).
pub fn limits(prm: &Params, p: &Particles, f: &Fields) -> [f64; 3] {
    let n = p.len();
    // laminar: l = 0, so ν_t = 0 (0 · s is 0 or NaN, which max skips)
    let laminar = matches!(prm.closure, physics::Closure::Laminar);
    let max3 = |a: [f64; 3], b: [f64; 3]| [a[0].max(b[0]), a[1].max(b[1]), a[2].max(b[2])];
    let [umax, amax, nut] = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .with_max_len(1)
        .map(|c| {
            let mut m = [0.0f64; 3];
            for a in c * CHUNK..((c + 1) * CHUNK).min(n) {
                if p.kind[a] != Kind::Fluid {
                    continue;
                }
                m[0] = m[0].max((p.u[a] * p.u[a] + p.w[a] * p.w[a]).sqrt());
                let ac = f.acc[a];
                m[1] = m[1].max((ac[0] * ac[0] + ac[1] * ac[1]).sqrt());
                if !laminar {
                    let g = f.a[a].grad;
                    let sxz = 0.5 * (g[1] + g[2]);
                    let s = (2.0 * (g[0] * g[0] + g[3] * g[3] + 2.0 * sxz * sxz)).sqrt();
                    let l = prm.closure.length(p.z[a]);
                    m[2] = m[2].max(l * l * s);
                }
            }
            m
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold([0.0; 3], max3);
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
    let l = limits(prm, p, f);
    let mut best = (l[0], DtLimit::Cfl);
    if l[1] < best.0 {
        best = (l[1], DtLimit::Force);
    }
    if l[2] < best.0 {
        best = (l[2], DtLimit::Viscous);
    }
    best
}
