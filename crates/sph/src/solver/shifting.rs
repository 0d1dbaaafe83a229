//! Fickian particle shifting (docs/sph.md §4).

use super::*;

impl Solver {
    /// Fickian shifting δr_a = −A h |u_a| dt ∇C_a (Skillen et al. 2013 /
    /// DualSPHysics), |δr| ≤ 0.1 d_p, no vertical shift within 2h of the top
    /// fluid particle (kernel-truncated surface band); u, w, ρ corrected by
    /// their gradients so that the density follows the shifted volume.
    pub(super) fn shift(&mut self, dt: f64) {
        let p = &mut self.parts;
        let f = &self.fields;
        let prm = &self.prm;
        let n = p.len();
        let kind = &p.kind;
        // the top fluid particle (a maximum: the same whatever the order)
        let ztop = p.z[..n]
            .par_chunks(CHUNK)
            .enumerate()
            .map(|(c, z)| {
                let mut top = f64::MIN;
                for (i, &zi) in z.iter().enumerate() {
                    if kind[c * CHUNK + i] == Kind::Fluid {
                        top = top.max(zi);
                    }
                }
                top
            })
            .collect::<Vec<_>>()
            .into_iter()
            .fold(f64::MIN, f64::max);
        let band = ztop - prm.support;
        let dmax = 0.1 * prm.dp;
        let arrays: [&mut [f64]; 5] = [&mut p.x, &mut p.z, &mut p.u, &mut p.w, &mut p.rho];
        par_chunks(arrays, n, CHUNK).for_each(|(lo, [x, z, u, w, rho])| {
            for i in 0..x.len() {
                let a = lo + i;
                if kind[a] != Kind::Fluid {
                    continue;
                }
                let speed = (u[i] * u[i] + w[i] * w[i]).sqrt();
                let c = -prm.shifting * prm.h * speed * dt;
                let fa = &f.a[a];
                let mut sx = c * fa.grad_c[0];
                let mut sz = if z[i] > band { 0.0 } else { c * fa.grad_c[1] };
                let m = (sx * sx + sz * sz).sqrt();
                if m > dmax {
                    sx *= dmax / m;
                    sz *= dmax / m;
                }
                let g = fa.grad;
                x[i] = wrap(x[i] + sx, prm.length);
                z[i] += sz;
                u[i] += sx * g[0] + sz * g[1];
                w[i] += sx * g[2] + sz * g[3];
                rho[i] += sx * fa.grad_rho[0] + sz * fa.grad_rho[1];
            }
        });
    }
}
