//! The solver state and one Monaghan predictor–corrector step.
//!
//! ```text
//! step n → n+1 (SPEC §3):
//!   cell sort + permute;  R^n = rates(φ^n);  dt = limits(φ^n, R^n)
//!   predictor  φ^{n+½} = φ^n + dt/2 R(φ^n)
//!   corrector  φ^{n+½} = φ^n + dt/2 R(φ^{n+½})
//!   φ^{n+1} = 2 φ^{n+½} − φ^n
//!   shifting (optional), walls fixed
//! ```
//! Samples (averages, plane flux, history) are taken on φ^n right after the
//! first evaluation of a step, so they reuse its fields.

use physics::{Case, KernelKind, PressureGradient};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::averaging::{BinAccumulator, PlaneAccumulator, Sample, WindowAccumulator};
use crate::forces::{self, Fields, Params};
use crate::kernel::{CubicSpline, Kernel, WendlandC2};
use crate::neighbours::{Grid, NeighbourList};
use crate::particles::{Kind, Lattice, Particles};
use crate::timestep::{self, DtLimit};

/// Solver state (everything a checkpoint must hold is in `parts`, `t`,
/// `step`; the rest is recomputed).
pub struct Solver {
    /// Resolved parameters.
    pub prm: Params,
    /// Kernel choice.
    pub kernel: KernelKind,
    /// Initial lattice geometry.
    pub lattice: Lattice,
    /// Particles.
    pub parts: Particles,
    /// Simulated time (s).
    pub t: f64,
    /// Steps done.
    pub step: u64,
    /// Last time step (s) and its binding limit.
    pub dt: f64,
    /// Binding limit of the last step.
    pub limit: DtLimit,
    /// Fields of the last evaluation.
    pub fields: Fields,
    /// Stage timings.
    pub timings: Timings,
    /// Thread pool for the parallel passes (`None` = rayon's global pool).
    pub pool: Option<std::sync::Arc<rayon::ThreadPool>>,
    grid: Grid,
    nl: NeighbourList,
    cap_hint: usize,
    saved: [Vec<f64>; 5],
    order: Vec<u32>,
    scratch: Vec<f64>,
}

/// Verlet skin of the neighbour lists, as a fraction of the support 2h:
/// the list built at the start of a step is reused (with fresh distances)
/// by the corrector unless particles may have moved closer than this.
pub const SKIN: f64 = 0.05;

/// Wall time spent per stage (s), accumulated over steps.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    /// Cell sort, permute and grid builds.
    pub neighbours: f64,
    /// Wall pass (Adami extrapolation / views).
    pub wall: f64,
    /// Pass A (continuity, δ-SPH, gradients, closure).
    pub pass_a: f64,
    /// Pass B (momentum).
    pub pass_b: f64,
    /// Integration, shifting, time step, samples.
    pub update: f64,
}

/// Diagnostics of one state.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StateDiag {
    /// q = Σ m u/ρ / L (m²/s): discharge per unit width.
    pub q: f64,
    /// Σ ½ m |u|² / L (J/m²).
    pub kinetic_energy: f64,
    /// max |u| (m/s).
    pub u_max: f64,
    /// max |ρ − ρ_H(z)| / ρ0 (-).
    pub density_spread: f64,
    /// Mean fluid particle height (m).
    pub z_mean: f64,
}

impl Solver {
    /// Initial state from a case and an initial velocity profile u0(z).
    pub fn new(case: &Case, u0: &dyn Fn(f64) -> f64) -> Solver {
        let (parts, lattice) = Particles::lattice(case, u0);
        Solver::from_parts(case, parts, lattice, 0.0, 0)
    }

    /// Solver around a given particle state.
    pub fn from_parts(
        case: &Case,
        parts: Particles,
        lattice: Lattice,
        t: f64,
        step: u64,
    ) -> Solver {
        let prm = Params::of(case);
        let support = 2.0 * prm.h * (1.0 + SKIN);
        let hh = prm.depth - prm.bed;
        let z_lo = prm.bed - (lattice.wall_layers as f64 + 1.0) * prm.dp;
        let grid = Grid::new(prm.length, z_lo, prm.depth + hh + support, support);
        Solver {
            prm,
            kernel: case.sph.kernel,
            lattice,
            parts,
            t,
            step,
            dt: 0.0,
            limit: DtLimit::Cfl,
            fields: Fields::default(),
            pool: None,
            timings: Timings::default(),
            grid,
            nl: NeighbourList::default(),
            cap_hint: {
                let s = 2.0 * prm.h * (1.0 + SKIN);
                (1.5 * std::f64::consts::PI * s * s / (lattice.dx * lattice.dz.min(lattice.dx)))
                    .ceil() as usize
                    + 8
            },
            saved: Default::default(),
            order: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// Run the parallel passes on a private pool of `threads` workers.
    pub fn set_threads(&mut self, threads: usize) {
        self.pool = Some(std::sync::Arc::new(
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads.max(1))
                .build()
                .expect("a rayon thread pool"),
        ));
    }

    /// Number of fluid particles.
    pub fn n_fluid(&self) -> usize {
        self.parts
            .kind
            .iter()
            .filter(|k| **k == Kind::Fluid)
            .count()
    }

    /// Cell sort and permute all particle arrays (locality).
    fn sort(&mut self) {
        self.grid.build(&self.parts.x, &self.parts.z);
        self.order.clear();
        self.order.extend_from_slice(&self.grid.sorted);
        self.parts.permute(&self.order, &mut self.scratch);
    }

    /// Evaluate every field for the current positions (rebuilds the grid).
    pub fn evaluate(&mut self) {
        self.evaluate_with(true);
    }

    /// Evaluate; `rebuild = false` reuses the neighbour list (fresh distances).
    fn evaluate_with(&mut self, rebuild: bool) {
        match self.pool.clone() {
            Some(pool) => pool.install(|| self.evaluate_here(rebuild)),
            None => self.evaluate_here(rebuild),
        }
    }

    fn evaluate_here(&mut self, rebuild: bool) {
        match self.kernel {
            KernelKind::Cubic => self.evaluate_k(CubicSpline::new(self.prm.h), rebuild),
            KernelKind::Wendland => self.evaluate_k(WendlandC2::new(self.prm.h), rebuild),
        }
    }

    fn evaluate_k<K: Kernel>(&mut self, k: K, rebuild: bool) {
        let tn = Instant::now();
        if rebuild {
            self.grid.build(&self.parts.x, &self.parts.z);
            self.nl
                .build(&k, &self.grid, &self.parts.x, &self.parts.z, self.cap_hint);
        } else {
            self.nl
                .refresh(&k, &self.grid, &self.parts.x, &self.parts.z);
        }
        let f = &mut self.fields;
        let t0 = Instant::now();
        self.timings.neighbours += (t0 - tn).as_secs_f64();
        forces::pass_wall(k, &self.prm, &self.nl, &self.parts, &mut f.view);
        let t1 = Instant::now();
        forces::pass_a(
            &self.prm,
            &self.nl,
            &self.parts,
            &f.view,
            &mut f.a,
            &mut f.stress,
            &mut f.lmat,
        );
        let t2 = Instant::now();
        forces::pass_b(
            &self.prm,
            &self.nl,
            &self.parts,
            &f.view,
            &f.stress,
            &f.lmat,
            &mut f.acc,
        );
        let t3 = Instant::now();
        self.timings.wall += (t1 - t0).as_secs_f64();
        self.timings.pass_a += (t2 - t1).as_secs_f64();
        self.timings.pass_b += (t3 - t2).as_secs_f64();
    }

    /// One predictor–corrector step. `sample` is called on φ^n after the
    /// first evaluation (fields valid), before anything moves.
    pub fn step(&mut self, sample: &mut dyn FnMut(&Solver)) {
        let t0 = Instant::now();
        self.sort();
        self.timings.neighbours += t0.elapsed().as_secs_f64();
        self.evaluate();
        let t1 = Instant::now();
        sample(self);
        let (dt, limit) = timestep::dt(&self.prm, &self.parts, &self.fields);
        self.dt = dt;
        self.limit = limit;
        let n = self.parts.len();
        let p = &mut self.parts;
        for (s, v) in self.saved.iter_mut().zip([&p.x, &p.z, &p.u, &p.w, &p.rho]) {
            s.clear();
            s.extend_from_slice(v);
        }
        let half = 0.5 * dt;
        let l = self.prm.length;
        // predictor
        // can a pair have come closer than the skin during the half step?
        let (mut vmax, mut amax): (f64, f64) = (0.0, 0.0);
        for a in 0..n {
            if self.parts.kind[a] == Kind::Fluid {
                let p = &self.parts;
                vmax = vmax.max(p.u[a].abs().max(p.w[a].abs()));
                let ac = self.fields.acc[a];
                amax = amax.max(ac[0].abs().max(ac[1].abs()));
            }
        }
        let travel = 2.0 * std::f64::consts::SQRT_2 * (vmax + amax * half) * half;
        let reuse = travel < 0.5 * SKIN * 2.0 * self.prm.h;
        self.advance(half, false);
        self.timings.update += t1.elapsed().as_secs_f64();
        self.evaluate_with(!reuse);
        let t2 = Instant::now();
        // corrector, then φ^{n+1} = 2 φ^{n+½} − φ^n
        self.advance(half, true);
        let p = &mut self.parts;
        let [x0, z0, u0, w0, r0] = &self.saved;
        for a in 0..n {
            if p.kind[a] == Kind::Fluid {
                p.x[a] = (2.0 * p.x[a] - x0[a]).rem_euclid(l);
                p.z[a] = 2.0 * p.z[a] - z0[a];
                p.u[a] = 2.0 * p.u[a] - u0[a];
                p.w[a] = 2.0 * p.w[a] - w0[a];
            }
            p.rho[a] = 2.0 * p.rho[a] - r0[a];
        }
        if self.prm.shifting > 0.0 {
            self.shift(dt);
        }
        self.t += dt;
        self.step += 1;
        self.timings.update += t2.elapsed().as_secs_f64();
    }

    /// φ = φ^n + τ R(current fields); `corrector` uses the velocity at
    /// which the rates were evaluated for the positions.
    fn advance(&mut self, tau: f64, corrector: bool) {
        let p = &mut self.parts;
        let f = &self.fields;
        let [x0, z0, u0, w0, r0] = &self.saved;
        let l = self.prm.length;
        let dbc = self.prm.wall == physics::WallKind::Dbc;
        for a in 0..p.len() {
            match p.kind[a] {
                Kind::Fluid => {
                    let (uv, wv) = if corrector {
                        (p.u[a], p.w[a])
                    } else {
                        (u0[a], w0[a])
                    };
                    // the corrector leaves x unwrapped: 2x − x0 is wrapped after it
                    let x = x0[a] + tau * uv;
                    p.x[a] = if corrector { x } else { x.rem_euclid(l) };
                    p.z[a] = z0[a] + tau * wv;
                    p.u[a] = u0[a] + tau * f.acc[a][0];
                    p.w[a] = w0[a] + tau * f.acc[a][1];
                    p.rho[a] = r0[a] + tau * f.a[a].drho;
                }
                Kind::Wall if dbc => p.rho[a] = r0[a] + tau * f.a[a].drho,
                Kind::Wall => {}
            }
        }
    }

    /// Fickian shifting δr_a = −A h |u_a| dt ∇C_a (Skillen et al. 2013 /
    /// DualSPHysics), |δr| ≤ 0.1 d_p, no vertical shift within 2h of the top
    /// fluid particle (kernel-truncated surface band); u, w, ρ corrected by
    /// their gradients so that the density follows the shifted volume.
    fn shift(&mut self, dt: f64) {
        let p = &mut self.parts;
        let f = &self.fields;
        let prm = &self.prm;
        let mut ztop = f64::MIN;
        for a in 0..p.len() {
            if p.kind[a] == Kind::Fluid {
                ztop = ztop.max(p.z[a]);
            }
        }
        let band = ztop - 2.0 * prm.h;
        let dmax = 0.1 * prm.dp;
        for a in 0..p.len() {
            if p.kind[a] != Kind::Fluid {
                continue;
            }
            let speed = (p.u[a] * p.u[a] + p.w[a] * p.w[a]).sqrt();
            let c = -prm.shifting * prm.h * speed * dt;
            let fa = &f.a[a];
            let mut sx = c * fa.grad_c[0];
            let mut sz = if p.z[a] > band { 0.0 } else { c * fa.grad_c[1] };
            let m = (sx * sx + sz * sz).sqrt();
            if m > dmax {
                sx *= dmax / m;
                sz *= dmax / m;
            }
            let g = fa.grad;
            p.x[a] = (p.x[a] + sx).rem_euclid(prm.length);
            p.z[a] += sz;
            p.u[a] += sx * g[0] + sz * g[1];
            p.w[a] += sx * g[2] + sz * g[3];
            p.rho[a] += sx * fa.grad_rho[0] + sz * fa.grad_rho[1];
        }
    }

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
            p: f.view[a].p,
            tau_model: rho * f.stress[a][1],
            tau_visc: rho * self.prm.nu0 * f.a[a].grad[1],
            drag: self.prm.drag.acceleration(p.z[a], p.u[a]),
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
        let p = &self.parts;
        let f = &self.fields;
        let nl = &self.nl;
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
            for j in nl.range(a) {
                let b = nl.idx[j] as usize;
                let zb = p.z[b];
                if zb >= za {
                    continue;
                }
                // planes with zb < z_k <= za
                let k_lo = (((zb - z0) / dz).floor() + 1.0).max(0.0) as usize;
                let k_hi = ((za - z0) / dz).floor();
                if k_hi < 0.0 {
                    continue;
                }
                let k_hi = (k_hi as usize).min(nz - 1);
                if k_lo > k_hi {
                    continue;
                }
                let lm = if self.prm.kgc {
                    Some(&f.lmat[..])
                } else {
                    None
                };
                let pf = forces::pair_force(
                    &self.prm, p, &f.view, &f.stress, lm, a, b, nl.dx[j], nl.dz[j], nl.f[j],
                );
                let c = -ma * il;
                let t = if turbulent { pf.turbulent[0] } else { 0.0 };
                for s in &mut planes.sums[k_lo..=k_hi] {
                    s[0] += c * pf.pressure[0];
                    s[1] += c * pf.laminar[0];
                    s[2] += c * t;
                }
            }
        }
        planes.samples += 1;
    }

    /// Is this a pressure scheme that is blind to the hydrostatic pressure?
    pub fn split(&self) -> bool {
        self.prm.pg == PressureGradient::HydrostaticSplit
    }
}
