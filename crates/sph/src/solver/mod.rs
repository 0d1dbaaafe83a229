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
//! steadily over long runs (docs/validation.md §7).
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

mod predictor_corrector;
mod samples;
mod shifting;

/// Solver state (everything a checkpoint must hold is in `parts`, `t`,
/// `step`; the rest is recomputed).
pub struct Solver {
    /// Resolved parameters.
    pub prm: Params,
    /// The steps that depend on the kernel, for the case's kernel
    /// ([`KernelOps`], chosen once in [`Solver::from_parts`]).
    ops: &'static dyn KernelOps,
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

/// The solver's steps that depend on the kernel, compiled once per kernel
/// type: [`kernel_ops`] turns the case's kernel name into one of them when
/// the solver is made, the one place the name is matched; every pass below
/// is generic over [`Kernel`], so each kernel gets its own inlined block
/// loops (docs/architecture.md).
trait KernelOps: Sync {
    /// Passes W, A and B ([`Solver::evaluate_k`]).
    fn evaluate(&self, s: &mut Solver);
    /// Passes W and A ([`Solver::rates_k`]).
    fn rates(&self, s: &mut Solver);
    /// The second half of the one-evaluation step ([`Solver::symplectic_update`]).
    fn symplectic_update(&self, s: &mut Solver);
    /// The k-ε transport over dt ([`Solver::advance_turbulence`]).
    fn advance_turbulence(&self, s: &mut Solver, dt: f64);
    /// The plane-flux stress of the current state ([`Solver::planes_k`]).
    fn planes(&self, s: &Solver, planes: &mut PlaneAccumulator);
}

/// [`KernelOps`] of kernel type K (of smoothing length `prm.h`).
struct Ops<K>(std::marker::PhantomData<K>);

impl<K: Kernel> KernelOps for Ops<K> {
    fn evaluate(&self, s: &mut Solver) {
        s.evaluate_k(K::new(s.prm.h))
    }
    fn rates(&self, s: &mut Solver) {
        s.rates_k(K::new(s.prm.h))
    }
    fn symplectic_update(&self, s: &mut Solver) {
        s.symplectic_update(K::new(s.prm.h))
    }
    fn advance_turbulence(&self, s: &mut Solver, dt: f64) {
        s.advance_turbulence(K::new(s.prm.h), dt)
    }
    fn planes(&self, s: &Solver, planes: &mut PlaneAccumulator) {
        s.planes_k(K::new(s.prm.h), planes)
    }
}

/// The kernel steps of a case's kernel.
fn kernel_ops(kind: KernelKind) -> &'static dyn KernelOps {
    match kind {
        KernelKind::Cubic => &Ops::<CubicSpline>(std::marker::PhantomData),
        KernelKind::Wendland => &Ops::<WendlandC2>(std::marker::PhantomData),
    }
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
                .map(|&z| match turb0 {
                    Some(t) => {
                        let (k, e) = t(z);
                        m.start_values(z, k, e)
                    }
                    None => m.seed(z, (u0(z + dz) - u0(z - dz)) / (2.0 * dz)),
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
        let grid = grid_of(&prm, &lattice);
        Solver {
            turbulence: turbulence::Model::of(&prm),
            turbulence_inputs: Default::default(),
            prm,
            ops: kernel_ops(case.sph.kernel),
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
            s.ops.evaluate(s);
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
            s.ops.rates(s);
        });
        sample(self);
        self.in_pool(|s| s.ops.symplectic_update(s));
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
}

/// The neighbour grid of a run: cells of the kernel support 2h, from one
/// particle row below the wall particles up to H + H' + 2h (room for the
/// free surface to rise before the blow-up check stops the run).
pub fn grid_of(prm: &Params, lattice: &Lattice) -> Grid {
    let z_lo = prm.bed - (lattice.wall_layers as f64 + 1.0) * prm.dp;
    Grid::new(
        prm.length,
        z_lo,
        prm.depth + prm.column_height + prm.support,
        prm.support,
    )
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
