//! The solver state and one time step: the one-evaluation step (default:
//! `mean-drift`; or `symplectic`) or Monaghan's predictor–corrector.
//!
//! ```text
//! step n → n+1 (docs/sph.md):
//!   cell sort + permute;  R^n = rates(φ^n);  dt = limits(φ^n, R^n)
//!   predictor  φ^{n+½} = φ^n + dt/2 R(φ^n)
//!   corrector  φ^{n+½} = φ^n + dt/2 R(φ^{n+½})
//!   φ^{n+1} = 2 φ^{n+½} − φ^n
//!   shifting (optional), walls fixed
//! ```
//! (`sph.integrator = "predictor-corrector"`), or, with `"mean-drift"` (the
//! default) and `"symplectic"`, one force evaluation per step, density
//! first (docs/sph.md §4):
//!
//! ```text
//!   cell sort + permute;  pass W, pass A on φ^n  → Dρ^n, ∇u^n, τ^n
//!   ρ^{n+1} = ρ^n + dt Dρ^n
//!   pass W, pass B with P(ρ^{n+1})               → a^n
//!   x^{n+1} = x^n + dt (u^n + θ dt a^n)         θ = ½ mean-drift, 1 symplectic
//!   u^{n+1} = u^n + dt a^n
//!   dt_{n+1} = limits(u^{n+1}, a^n, ∇u^n)        (kept in `dt`, checkpointed)
//! ```
//! The acoustic pair (ρ, u) takes a symplectic Euler step, so acoustic
//! modes neither grow nor decay by the integrator (stable for ω dt < 2),
//! where forward Euler would amplify them. With θ = ½ the positions move
//! with the mean of the old and new velocity (exact for a constant
//! acceleration); with θ = 1, the symplectic drift, the water column swells
//! steadily over long runs (docs/validation.md §6b).
//!
//! Samples (averages, plane flux, history) are taken on φ^n right after the
//! first evaluation of a step (after pass A for the symplectic step), so
//! they reuse its fields.

use physics::{Case, Integrator, KernelKind};
use rayon::prelude::*;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::averaging::{BinAccumulator, PlaneAccumulator, Sample, WindowAccumulator};
use crate::forces::{self, Fields, Params};
use crate::kernel::{CubicSpline, Kernel, WendlandC2};
use crate::neighbours::Grid;
use crate::particles::{self, par_chunks, Kind, Lattice, Particles, CHUNK};
use crate::timestep::{self, DtLimit};
use crate::turbulence;

/// Solver state (everything a checkpoint must hold is in `parts`, `t`,
/// `step`; the rest is recomputed).
pub struct Solver {
    /// Resolved parameters.
    pub prm: Params,
    /// Kernel choice.
    pub kernel: KernelKind,
    /// Time integrator.
    pub integrator: Integrator,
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
    /// The k-ε transport (docs/sph.md §9), `None` for the other closures.
    pub turbulence: Option<turbulence::Model>,
    turbulence_inputs: turbulence::Inputs,
    grid: Grid,
    saved: [Vec<f64>; 5],
    order: Vec<u32>,
    permute: particles::PermuteScratch,
}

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
        Solver::new_with(case, u0, None)
    }

    /// Initial state from a case, an initial velocity profile u0(z) and,
    /// for the k-ε closure, initial (k, ε)(z) (m²/s², m²/s³); without them
    /// (or for a rest start) k-ε starts from the local equilibrium of u0
    /// ([`turbulence::Model::seed`]). The wall layer takes ε from the wall
    /// function (docs/sph.md §9). Other closures ignore `turb0`.
    pub fn new_with(
        case: &Case,
        u0: &dyn Fn(f64) -> f64,
        turb0: Option<&dyn Fn(f64) -> (f64, f64)>,
    ) -> Solver {
        let (mut parts, lattice) = Particles::lattice(case, u0);
        if let Some(m) = turbulence::Model::of(&Params::of(case)) {
            let dz = 0.5 * lattice.dz;
            let (k, eps) = parts
                .z
                .iter()
                .map(|&z| {
                    let (k, e) = match turb0 {
                        Some(t) => t(z),
                        None => m.seed(z, (u0(z + dz) - u0(z - dz)) / (2.0 * dz)),
                    };
                    let k = k.max(turbulence::K_FLOOR);
                    let e = if m.in_wall_layer(z) {
                        m.wall_epsilon(z, k)
                    } else {
                        e.max(turbulence::EPS_FLOOR)
                    };
                    (k, e)
                })
                .unzip();
            parts.k = k;
            parts.eps = eps;
        }
        Solver::from_parts(case, parts, lattice, 0.0, 0)
    }

    /// Solver around a given particle state (for a k-ε case without k and ε
    /// in `parts`, the rest seed of [`turbulence::Model::seed`]).
    pub fn from_parts(
        case: &Case,
        parts: Particles,
        lattice: Lattice,
        t: f64,
        step: u64,
    ) -> Solver {
        let prm = Params::of(case);
        let mut parts = parts;
        if let Some(m) = turbulence::Model::of(&prm) {
            if parts.k.len() != parts.len() || parts.eps.len() != parts.len() {
                // a k-ε case around particles without k and ε: the rest seed
                (parts.k, parts.eps) = parts.z.iter().map(|&z| m.seed(z, 0.0)).unzip();
            }
        }
        let support = 2.0 * prm.h;
        let hh = prm.depth - prm.bed;
        let z_lo = prm.bed - (lattice.wall_layers as f64 + 1.0) * prm.dp;
        let grid = Grid::new(prm.length, z_lo, prm.depth + hh + support, support);
        Solver {
            turbulence: turbulence::Model::of(&prm),
            turbulence_inputs: Default::default(),
            prm,
            kernel: case.sph.kernel,
            integrator: case.sph.integrator,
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
            saved: Default::default(),
            order: Vec::new(),
            permute: Default::default(),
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

    /// The cell grid of the current particle order.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Number of fluid particles.
    pub fn n_fluid(&self) -> usize {
        self.parts
            .kind
            .iter()
            .filter(|k| **k == Kind::Fluid)
            .count()
    }

    /// Cell sort, permute all particle arrays into cell order (and the
    /// first `keep` saved arrays of the predictor–corrector with them), and
    /// build the grid on that order, so that every cell and every stencil
    /// row is a contiguous index range (docs/performance.md).
    fn sort(&mut self, keep: usize) {
        let t0 = Instant::now();
        self.grid.build(&self.parts.x, &self.parts.z);
        if !self.grid.is_identity() {
            self.order.clear();
            self.order.extend_from_slice(&self.grid.sorted);
            let (parts, order, scratch) = (&mut self.parts, &self.order, &mut self.permute);
            parts.permute_with(order, scratch);
            if keep > 0 {
                rayon::scope(|s| {
                    for v in self.saved.iter_mut().take(keep) {
                        s.spawn(move |_| particles::apply(v, order, &mut Vec::new()));
                    }
                });
            }
            self.grid.permuted();
        }
        debug_assert!(self.grid.is_identity());
        #[cfg(debug_assertions)]
        {
            let mut check = self.grid.clone();
            check.build(&self.parts.x, &self.parts.z);
            debug_assert!(check.is_identity(), "permuted grid differs from a rebuild");
        }
        self.timings.neighbours += t0.elapsed().as_secs_f64();
    }

    /// Sort the particles into cell order and evaluate every field for the
    /// current positions.
    pub fn evaluate(&mut self) {
        self.in_pool(|s| {
            s.sort(0);
            match s.kernel {
                KernelKind::Cubic => s.evaluate_k(CubicSpline::new(s.prm.h)),
                KernelKind::Wendland => s.evaluate_k(WendlandC2::new(s.prm.h)),
            }
        });
    }

    /// Passes W, A and B (the particles must be in cell order).
    fn evaluate_k<K: Kernel>(&mut self, k: K) {
        self.rates_k(k);
        let t2 = Instant::now();
        forces::pass_b(k, &self.prm, &self.grid, &self.parts, &mut self.fields);
        self.timings.pass_b += t2.elapsed().as_secs_f64();
    }

    /// Passes W and A (the particles must be in cell order).
    fn rates_k<K: Kernel>(&mut self, k: K) {
        let t0 = Instant::now();
        let f = &mut self.fields;
        forces::prepare(&self.parts, f);
        forces::pass_wall(k, &self.prm, &self.grid, &self.parts, f);
        let t1 = Instant::now();
        forces::pass_a(k, &self.prm, &self.grid, &self.parts, f);
        let t2 = Instant::now();
        self.timings.wall += (t1 - t0).as_secs_f64();
        self.timings.pass_a += (t2 - t1).as_secs_f64();
    }

    /// One time step with the case's integrator. `sample` is called on φ^n
    /// after the first evaluation (fields valid), before anything moves.
    pub fn step(&mut self, sample: &mut dyn FnMut(&Solver)) {
        match self.integrator {
            Integrator::PredictorCorrector => self.step_pc(sample),
            Integrator::Symplectic | Integrator::MeanDrift => self.step_symplectic(sample),
        }
    }

    /// One symplectic step (module docs): one neighbour list, pass A once,
    /// pass B once; dt was chosen at the end of the previous step (on the
    /// first step of a run, from a full evaluation of φ^0).
    fn step_symplectic(&mut self, sample: &mut dyn FnMut(&Solver)) {
        self.in_pool(|s| {
            s.sort(0);
            match s.kernel {
                KernelKind::Cubic => s.rates_k(CubicSpline::new(s.prm.h)),
                KernelKind::Wendland => s.rates_k(WendlandC2::new(s.prm.h)),
            }
        });
        sample(self);
        self.in_pool(|s| match s.kernel {
            KernelKind::Cubic => s.symplectic_update(CubicSpline::new(s.prm.h)),
            KernelKind::Wendland => s.symplectic_update(WendlandC2::new(s.prm.h)),
        });
    }

    /// Run `f` on the solver's pool (or the global one).
    fn in_pool(&mut self, f: impl FnOnce(&mut Solver) + Send) {
        match self.pool.clone() {
            Some(pool) => pool.install(|| f(self)),
            None => f(self),
        }
    }

    /// ρ^{n+1}, pass W and pass B with P(ρ^{n+1}), u^{n+1}, x^{n+1}, and
    /// the time step of the next step.
    fn symplectic_update<K: Kernel>(&mut self, k: K) {
        let t3 = Instant::now();
        if self.dt <= 0.0 {
            // first step of a run: dt from a full evaluation of φ^0
            forces::pass_b(k, &self.prm, &self.grid, &self.parts, &mut self.fields);
            (self.dt, self.limit) = timestep::dt(&self.prm, &self.parts, &self.fields);
        }
        let dt = self.dt;
        self.advance_turbulence(k, dt);
        let dbc = self.prm.wall == physics::WallKind::Dbc;
        {
            let p = &mut self.parts;
            let (fa, kind) = (&self.fields.a, &p.kind);
            let n = p.rho.len();
            par_chunks([&mut p.rho], n, CHUNK).for_each(|(lo, [rho])| {
                for (i, r) in rho.iter_mut().enumerate() {
                    if kind[lo + i] == Kind::Fluid || dbc {
                        *r += dt * fa[lo + i].drho;
                    }
                }
            });
        }
        let t4 = Instant::now();
        // the new pressure, seen through the same neighbourhoods
        forces::pass_wall(k, &self.prm, &self.grid, &self.parts, &mut self.fields);
        let t5 = Instant::now();
        forces::pass_b(k, &self.prm, &self.grid, &self.parts, &mut self.fields);
        let t6 = Instant::now();
        self.timings.wall += (t5 - t4).as_secs_f64();
        self.timings.pass_b += (t6 - t5).as_secs_f64();
        let l = self.prm.length;
        // weight of the new velocity in the drift: 1 (symplectic), ½ (mean)
        let theta = match self.integrator {
            Integrator::MeanDrift => 0.5,
            _ => 1.0,
        };
        // without shifting, the time step's maxima are taken in the same
        // loop, on the moved particles (with it, after the shift)
        let fused = self.prm.shifting <= 0.0;
        let maxima = {
            let p = &mut self.parts;
            let (fd, kind, prm) = (&self.fields, &p.kind, &self.prm);
            let mx = timestep::Maxima::new(prm);
            let n = p.len();
            par_chunks([&mut p.x, &mut p.z, &mut p.u, &mut p.w], n, CHUNK)
                .map(|(lo, [x, z, u, w])| {
                    let mut m = [0.0f64; 3];
                    for i in 0..x.len() {
                        let a = lo + i;
                        if kind[a] == Kind::Fluid {
                            let ac = fd.acc[a];
                            // x^{n+1} = x^n + dt (u^n + θ dt a^n)
                            x[i] = wrap(x[i] + dt * (u[i] + theta * dt * ac[0]), l);
                            z[i] += dt * (w[i] + theta * dt * ac[1]);
                            u[i] += dt * ac[0];
                            w[i] += dt * ac[1];
                            if fused {
                                mx.add(prm, &mut m, u[i], w[i], ac, fd.a[a].grad, z[i]);
                            }
                        }
                    }
                    m
                })
                .collect::<Vec<_>>()
                .into_iter()
                .fold([0.0; 3], timestep::max3)
        };
        if self.prm.shifting > 0.0 {
            self.shift(dt);
        }
        self.t += dt;
        self.step += 1;
        (self.dt, self.limit) = if fused {
            timestep::binding(timestep::limits_of(&self.prm, maxima))
        } else {
            timestep::dt(&self.prm, &self.parts, &self.fields)
        };
        self.timings.update += (t4 - t3).as_secs_f64() + t6.elapsed().as_secs_f64();
    }

    /// k and ε by dt from the fields of the current evaluation (k-ε only,
    /// docs/sph.md §9; the particles have not moved since it).
    fn advance_turbulence<K: Kernel>(&mut self, k: K, dt: f64) {
        if let Some(m) = &self.turbulence {
            turbulence::advance(
                k,
                m,
                &self.grid,
                &mut self.parts,
                &self.fields,
                dt,
                &mut self.turbulence_inputs,
            );
        }
    }

    /// One predictor–corrector step. `sample` is called on φ^n after the
    /// first evaluation (fields valid), before anything moves.
    fn step_pc(&mut self, sample: &mut dyn FnMut(&Solver)) {
        self.evaluate();
        let t1 = Instant::now();
        sample(self);
        self.in_pool(|s| {
            let (dt, limit) = timestep::dt(&s.prm, &s.parts, &s.fields);
            s.dt = dt;
            s.limit = limit;
            match s.kernel {
                KernelKind::Cubic => s.advance_turbulence(CubicSpline::new(s.prm.h), dt),
                KernelKind::Wendland => s.advance_turbulence(WendlandC2::new(s.prm.h), dt),
            }
            let p = &mut s.parts;
            for (sv, v) in s.saved.iter_mut().zip([&p.x, &p.z, &p.u, &p.w, &p.rho]) {
                sv.clear();
                sv.extend_from_slice(v);
            }
            // predictor
            s.advance(0.5 * dt, false);
        });
        self.timings.update += t1.elapsed().as_secs_f64();
        // re-sort for the corrector's evaluation (φ^n moves along)
        self.in_pool(|s| {
            s.sort(5);
            match s.kernel {
                KernelKind::Cubic => s.evaluate_k(CubicSpline::new(s.prm.h)),
                KernelKind::Wendland => s.evaluate_k(WendlandC2::new(s.prm.h)),
            }
        });
        let t2 = Instant::now();
        self.in_pool(|s| {
            let dt = s.dt;
            // corrector, then φ^{n+1} = 2 φ^{n+½} − φ^n
            s.advance(0.5 * dt, true);
            let n = s.parts.len();
            let l = s.prm.length;
            let p = &mut s.parts;
            let [x0, z0, u0, w0, r0] = &s.saved;
            let kind = &p.kind;
            let arrays: [&mut [f64]; 5] = [&mut p.x, &mut p.z, &mut p.u, &mut p.w, &mut p.rho];
            par_chunks(arrays, n, CHUNK).for_each(|(lo, [x, z, u, w, rho])| {
                for i in 0..x.len() {
                    let a = lo + i;
                    if kind[a] == Kind::Fluid {
                        x[i] = wrap(2.0 * x[i] - x0[a], l);
                        z[i] = 2.0 * z[i] - z0[a];
                        u[i] = 2.0 * u[i] - u0[a];
                        w[i] = 2.0 * w[i] - w0[a];
                    }
                    rho[i] = 2.0 * rho[i] - r0[a];
                }
            });
            if s.prm.shifting > 0.0 {
                s.shift(dt);
            }
        });
        self.t += self.dt;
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
        let n = p.len();
        let kind = &p.kind;
        let arrays: [&mut [f64]; 5] = [&mut p.x, &mut p.z, &mut p.u, &mut p.w, &mut p.rho];
        par_chunks(arrays, n, CHUNK).for_each(|(lo, [x, z, u, w, rho])| {
            for i in 0..x.len() {
                let a = lo + i;
                match kind[a] {
                    Kind::Fluid => {
                        let (uv, wv) = if corrector {
                            (u[i], w[i])
                        } else {
                            (u0[a], w0[a])
                        };
                        // the corrector leaves x unwrapped: 2x − x0 is wrapped after it
                        let xn = x0[a] + tau * uv;
                        x[i] = if corrector { xn } else { wrap(xn, l) };
                        z[i] = z0[a] + tau * wv;
                        u[i] = u0[a] + tau * f.acc[a][0];
                        w[i] = w0[a] + tau * f.acc[a][1];
                        rho[i] = r0[a] + tau * f.a[a].drho;
                    }
                    Kind::Wall if dbc => rho[i] = r0[a] + tau * f.a[a].drho,
                    Kind::Wall => {}
                }
            }
        });
    }

    /// Fickian shifting δr_a = −A h |u_a| dt ∇C_a (Skillen et al. 2013 /
    /// DualSPHysics), |δr| ≤ 0.1 d_p, no vertical shift within 2h of the top
    /// fluid particle (kernel-truncated surface band); u, w, ρ corrected by
    /// their gradients so that the density follows the shifted volume.
    fn shift(&mut self, dt: f64) {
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
        let band = ztop - 2.0 * prm.h;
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
            drag: self.prm.drag.acceleration(p.z[a], p.u[a]),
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
        match self.kernel {
            KernelKind::Cubic => self.planes_k(CubicSpline::new(self.prm.h), planes),
            KernelKind::Wendland => self.planes_k(WendlandC2::new(self.prm.h), planes),
        }
    }

    fn planes_k<K: Kernel>(&self, k: K, planes: &mut PlaneAccumulator) {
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

/// x.rem_euclid(l) (the same bits), without its call for x already in [0, l).
#[inline(always)]
fn wrap(x: f64, l: f64) -> f64 {
    if (0.0..l).contains(&x) {
        x
    } else {
        x.rem_euclid(l)
    }
}
