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
use crate::particles::{Kind, Particles};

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

/// The three limits (s).
pub fn limits(prm: &Params, p: &Particles, f: &Fields) -> [f64; 3] {
    let (mut umax, mut amax, mut nut): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for a in 0..p.len() {
        if p.kind[a] != Kind::Fluid {
            continue;
        }
        umax = umax.max((p.u[a] * p.u[a] + p.w[a] * p.w[a]).sqrt());
        let ac = f.acc[a];
        amax = amax.max((ac[0] * ac[0] + ac[1] * ac[1]).sqrt());
        let g = f.a[a].grad;
        let sxz = 0.5 * (g[1] + g[2]);
        let s = (2.0 * (g[0] * g[0] + g[3] * g[3] + 2.0 * sxz * sxz)).sqrt();
        let l = prm.closure.length(p.z[a]);
        nut = nut.max(l * l * s);
    }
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
