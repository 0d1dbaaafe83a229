//! What the driver reads from a state: diagnostics, samples for the bin
//! averages and the plane-flux accumulators.

use super::*;

impl Solver {
    /// q, kinetic energy, max |u|, density spread of the current state.
    pub fn diagnostics(&self) -> StateDiag {
        let p = &self.parts;
        let mut d = StateDiag::default();
        for a in 0..p.len() {
            if p.kind[a] != Kind::Fluid {
                continue;
            }
            let v2 = p.u[a] * p.u[a] + p.w[a] * p.w[a];
            d.q += p.mass[a] * p.u[a] / p.rho[a];
            d.kinetic_energy += 0.5 * p.mass[a] * v2;
            d.u_max = d.u_max.max(v2.sqrt());
            let dev = (p.rho[a] - self.prm.hydrostatic_density(p.z[a])).abs() / self.prm.rho0;
            d.density_spread = d.density_spread.max(dev);
        }
        let nf = self.n_fluid().max(1) as f64;
        d.z_mean = (0..p.len())
            .filter(|&a| p.kind[a] == Kind::Fluid)
            .map(|a| p.z[a])
            .sum::<f64>()
            / nf;
        d.q /= self.prm.length;
        d.kinetic_energy /= self.prm.length;
        d
    }

    /// Per-particle sample for the averages (fields must be current).
    pub fn sample_particle(&self, a: usize) -> Sample {
        let p = &self.parts;
        let f = &self.fields;
        let rho = p.rho[a];
        Sample {
            u: p.u[a],
            w: p.w[a],
            rho,
            p: f.p[a],
            tau_model: rho * f.stress[a][1],
            tau_visc: rho * self.prm.nu0 * f.a[a].grad[1],
            drag: f.drag[a],
            k: p.k.get(a).copied().unwrap_or(f64::NAN),
            eps: p.eps.get(a).copied().unwrap_or(f64::NAN),
            nut: match self.prm.closure {
                physics::Closure::KEpsilon(ke) => ke.eddy_viscosity(p.k[a], p.eps[a]),
                c => c.eddy_viscosity_of(p.z[a], f.a[a].grad),
            },
        }
    }

    /// Add the current state to the bin and window averages.
    pub fn accumulate(&self, bins: &mut BinAccumulator, windows: &mut WindowAccumulator) {
        let p = &self.parts;
        let by_id = p.by_id();
        for &a in &by_id {
            if p.kind[a] != Kind::Fluid {
                continue;
            }
            let s = self.sample_particle(a);
            bins.add(p.z[a], &s);
            windows.add(self.t, bins.bin(p.z[a]), bins.len(), s.u);
        }
        bins.time_samples += 1;
    }

    /// Add the plane-flux stress of the current state (fields must be
    /// current): for every pair with a above and b below plane z_k,
    /// τ_k += −m_a f_ab,x / L by kind.
    pub fn accumulate_planes(&self, planes: &mut PlaneAccumulator) {
        self.ops.planes(self, planes)
    }

    pub(super) fn planes_k<K: Kernel>(&self, k: K, planes: &mut PlaneAccumulator) {
        let p = &self.parts;
        let f = &self.fields;
        let nz = planes.z.len();
        let z0 = planes.z[0];
        let dz = if nz > 1 {
            planes.z[1] - planes.z[0]
        } else {
            1.0
        };
        let il = 1.0 / self.prm.length;
        let turbulent = !matches!(self.prm.closure, physics::Closure::Laminar);
        for &a in &p.by_id() {
            if p.kind[a] != Kind::Fluid {
                continue;
            }
            let za = p.z[a];
            let ma = p.mass[a];
            forces::for_each_pair(k, &self.grid, f, a, |b, dxb, dzb, r2, fk| {
                let zb = p.z[b];
                if zb >= za {
                    return;
                }
                // planes with zb < z_k <= za
                let k_lo = (((zb - z0) / dz).floor() + 1.0).max(0.0) as usize;
                let k_hi = ((za - z0) / dz).floor();
                if k_hi < 0.0 {
                    return;
                }
                let k_hi = (k_hi as usize).min(nz - 1);
                if k_lo > k_hi {
                    return;
                }
                let pf = forces::pair_force(&self.prm, f, a, b, dxb, dzb, r2, fk);
                let c = -ma * il;
                let t = if turbulent { pf.turbulent[0] } else { 0.0 };
                for s in &mut planes.sums[k_lo..=k_hi] {
                    s[0] += c * pf.pressure[0];
                    s[1] += c * pf.laminar[0];
                    s[2] += c * t;
                }
            });
        }
        planes.samples += 1;
    }
}
