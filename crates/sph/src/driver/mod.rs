//! The run driver (docs/architecture.md): [`run`] sets a case up (fresh
//! or from a checkpoint), advances the [`Solver`] to the end time and does
//! what happens around the steps — sampling the history and the averages
//! every `sph.sample_every`, checkpoints every `sph.checkpoint_every`, VTK
//! snapshots, the blow-up check, progress reports, the stop flag and the
//! thread budget — then assembles the [`RunOutput`]. The physics of one
//! step is the solver's (docs/sph.md).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use physics::Case;
use serde::{Deserialize, Serialize};

use crate::averaging::{interp, BinAccumulator, PlaneAccumulator, WindowAccumulator};
use crate::particles::{self, Kind};
use crate::WindowProfile;
use crate::{checkpoint, vtk, BinProfile, DtLimit, HistoryRow, PlaneFlux, Solver, SphError};

/// Options of a run (the physics is in the case).
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Initial velocity table (z (m), u (m/s)), linear interpolation, already
    /// scaled; `None` starts at rest (an error if the case says `init = column`).
    pub init_profile: Option<Vec<(f64, f64)>>,
    /// Initial k-ε table (z (m), k (m²/s²), ε (m²/s³)), linear
    /// interpolation, for the k-ε closure (e.g. the column's k-ε fields);
    /// `None` = the local equilibrium of the initial profile
    /// (`turbulence::Model::seed`). Ignored by the other closures.
    pub init_turbulence: Option<Vec<(f64, f64, f64)>>,
    /// End time (s); `None` = `case.sph.t_end`.
    pub t_end: Option<f64>,
    /// Directory for `checkpoint.bin` (written every `sph.checkpoint_every`
    /// s, at the end and on interrupt); `None` = no checkpoints.
    pub checkpoint_dir: Option<PathBuf>,
    /// Resume from `checkpoint_dir`.
    pub resume: bool,
    /// Polled every step; when set the run stops, checkpoints, and returns
    /// the averages so far with `interrupted = true`.
    pub stop: Option<Arc<AtomicBool>>,
    /// VTK snapshot interval (s), positive; `None` = no snapshots.
    pub vtk_every: Option<f64>,
    /// VTK directory (default: `checkpoint_dir`).
    pub vtk_dir: Option<PathBuf>,
    /// Worker threads, at least 1 (`None` = rayon's global pool).
    pub threads: Option<usize>,
    /// When set, the run reads this about five times per wall second and
    /// resizes its pool to that many workers (at least 1): a harness hands
    /// the cores of finished runs to the ones still going. Results do not
    /// depend on the thread count.
    pub thread_budget: Option<Arc<std::sync::atomic::AtomicUsize>>,
    /// Blow-up limit on max |ρ − ρ_H(z)|/ρ0 (-); `None` =
    /// [`DEFAULT_DENSITY_LIMIT`].
    pub density_limit: Option<f64>,
    /// Drift-window length (s); `None` = a quarter of the averaging
    /// interval (at least `sph.sample_every`).
    pub window: Option<f64>,
}

/// Default blow-up limit on max |ρ − ρ_H(z)|/ρ0 (-): 5 % off hydrostatic.
pub const DEFAULT_DENSITY_LIMIT: f64 = 0.05;

/// Progress report (called about 5 times per wall second).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Progress {
    /// Simulated time (s).
    pub t: f64,
    /// End time (s).
    pub t_end: f64,
    /// Steps done.
    pub step: u64,
    /// Wall time (s).
    pub wall_seconds: f64,
    /// Particle-steps per wall second.
    pub particle_steps_per_second: f64,
    /// Current discharge per width (m²/s).
    pub q: f64,
}

/// Run statistics.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunStats {
    /// Steps in this invocation.
    pub steps: u64,
    /// Steps in total (incl. before a resume).
    pub total_steps: u64,
    /// Wall time (s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub wall_seconds: f64,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Wall particles.
    pub wall_particles: usize,
    /// Particle-steps per wall second (all particles).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub particle_steps_per_second: f64,
    /// Last binding time-step limit.
    pub dt_limit: DtLimit,
    /// Last time step (s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub dt: f64,
    /// Final simulated time (s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub t: f64,
}

/// Result of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunOutput {
    /// Time-averaged profile.
    pub profile: BinProfile,
    /// Time-averaged plane flux.
    pub plane_flux: PlaneFlux,
    /// Per-window ⟨u⟩ profiles (drift).
    pub windows: Vec<WindowProfile>,
    /// Time history (every `sample_every`).
    pub history: Vec<HistoryRow>,
    /// Relative discharge trend over the averaging window: slope × window /
    /// mean (-); NaN with fewer than 3 samples.
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub trend: f64,
    /// |trend| < case.verify.steadiness.
    pub steady: bool,
    /// Mean q over the averaging window (m²/s).
    #[serde(deserialize_with = "physics::json::nan_f64")]
    pub q_mean: f64,
    /// Statistics.
    pub stats: RunStats,
    /// Stopped by the stop flag.
    pub interrupted: bool,
}

/// Relative trend of q over rows with t ≥ t0: slope of a least-squares
/// line × (t_last − t_first) / mean q, and the mean.
pub fn trend(history: &[HistoryRow], t0: f64) -> (f64, f64) {
    let r: Vec<&HistoryRow> = history.iter().filter(|h| h.t >= t0).collect();
    if r.len() < 3 {
        return (f64::NAN, f64::NAN);
    }
    let t: Vec<f64> = r.iter().map(|h| h.t).collect();
    let q: Vec<f64> = r.iter().map(|h| h.q).collect();
    let qm = q.iter().sum::<f64>() / q.len() as f64;
    let slope = physics::numeric::fit_line(&t, &q).map_or(f64::NAN, |(s, _)| s);
    let span = r[r.len() - 1].t - r[0].t;
    (slope * span / qm, qm)
}

/// The state of a run between steps: the solver and what is accumulated
/// from it (what a checkpoint stores).
struct Loop {
    solver: Solver,
    bins: BinAccumulator,
    windows: WindowAccumulator,
    planes: PlaneAccumulator,
    history: Vec<HistoryRow>,
    k_sample: u64,
}

/// The options of a run checked, with the case's defaults filled in.
struct Settings {
    t_end: f64,
    window: f64,
    density_limit: f64,
    /// At least 1.
    threads: Option<usize>,
    /// Positive.
    vtk_every: Option<f64>,
}

impl Settings {
    fn of(case: &Case, opts: &RunOptions) -> Result<Settings, SphError> {
        let positive = |name: &str, v: Option<f64>| match v {
            Some(x) if !(x.is_finite() && x > 0.0) => Err(SphError::Options(format!(
                "RunOptions::{name} = {x}: must be a positive number of seconds or None"
            ))),
            _ => Ok(v),
        };
        let t_end = positive("t_end", opts.t_end)?.unwrap_or(case.sph.t_end);
        case.check_sph()
            .map_err(|e| SphError::Options(format!("case not runnable by SPH: {e}")))?;
        if opts.resume && opts.checkpoint_dir.is_none() {
            return Err(SphError::Options(
                "resume needs a checkpoint directory".into(),
            ));
        }
        let s = &case.sph;
        let window = positive("window", opts.window)?
            .unwrap_or_else(|| ((s.t_end - s.average_from) / 4.0).max(s.sample_every));
        let density_limit = match opts.density_limit {
            Some(d) if !(d.is_finite() && d > 0.0) => {
                return Err(SphError::Options(format!(
                    "RunOptions::density_limit = {d}: must be a positive fraction or None"
                )))
            }
            d => d.unwrap_or(DEFAULT_DENSITY_LIMIT),
        };
        if opts.threads == Some(0) {
            return Err(SphError::Options(
                "RunOptions::threads = 0: must be at least 1 or None".into(),
            ));
        }
        Ok(Settings {
            t_end,
            window,
            density_limit,
            threads: opts.threads,
            vtk_every: positive("vtk_every", opts.vtk_every)?,
        })
    }
}

/// An output written every `every` seconds of simulated time: the k-th is
/// due once t ≥ k · every, and one due output is written however many
/// multiples a step crossed.
struct Cadence {
    every: f64,
    next: u64,
}

impl Cadence {
    /// The next output is the first multiple of `every` after `t`, or the
    /// one at t = 0 itself when `at_zero` and the run starts there.
    fn after(t: f64, every: f64, at_zero: bool) -> Cadence {
        let next = if at_zero && t == 0.0 {
            0
        } else {
            (t / every).floor() as u64 + 1
        };
        Cadence { every, next }
    }

    /// The number of the output due at `t`, if one is.
    fn due(&mut self, t: f64) -> Option<u64> {
        if t < self.next as f64 * self.every {
            return None;
        }
        let k = self.next;
        while self.next as f64 * self.every <= t {
            self.next += 1;
        }
        Some(k)
    }
}

impl Loop {
    /// The state stored in the checkpoint in `dir`.
    fn resume(case: &Case, dir: &std::path::Path) -> Result<Loop, SphError> {
        let snap = checkpoint::read(dir, case)?;
        let lattice = particles::Lattice::of(case);
        let mut solver = Solver::from_parts(case, snap.parts, lattice, snap.t, snap.step);
        solver.dt = snap.dt;
        Ok(Loop {
            solver,
            bins: snap.bins,
            windows: snap.windows,
            planes: snap.planes,
            history: snap.history,
            k_sample: snap.k_sample,
        })
    }

    /// The initial state: the lattice moving with `opts.init_profile` (at
    /// rest without one), nothing accumulated.
    fn fresh(case: &Case, opts: &RunOptions, window: f64) -> Result<Loop, SphError> {
        let table = match (&opts.init_profile, case.sph.init) {
            (Some(t), _) => t.clone(),
            (None, physics::Init::Column) => {
                return Err(SphError::Options(
                    "the case says sph.init = \"column\" but no initial profile was given \
                     (the CLI computes it with the column model; library callers pass \
                     RunOptions::init_profile)"
                        .into(),
                ))
            }
            (None, physics::Init::Rest) => Vec::new(),
        };
        let zs: Vec<f64> = table.iter().map(|p| p.0).collect();
        let us: Vec<f64> = table.iter().map(|p| p.1).collect();
        let u0 = |z: f64| {
            if zs.is_empty() {
                0.0
            } else {
                interp(&zs, &us, z)
            }
        };
        let turb = opts.init_turbulence.as_ref().map(|t| {
            let z: Vec<f64> = t.iter().map(|p| p.0).collect();
            let k: Vec<f64> = t.iter().map(|p| p.1).collect();
            let e: Vec<f64> = t.iter().map(|p| p.2).collect();
            (z, k, e)
        });
        let turb0 = turb
            .as_ref()
            .map(|(z, k, e)| move |x: f64| (interp(z, k, x), interp(z, e, x)));
        let solver = Solver::new_with(
            case,
            &u0,
            turb0.as_ref().map(|f| f as &dyn Fn(f64) -> (f64, f64)),
        );
        let bins = BinAccumulator::new(case.bed.level, case.flow.depth, case.sph.particle_spacing);
        let planes = PlaneAccumulator::new(&bins);
        Ok(Loop {
            solver,
            bins,
            windows: WindowAccumulator::new(case.sph.average_from, window),
            planes,
            history: Vec::new(),
            k_sample: 0,
        })
    }

    /// One solver step. At every multiple of `sample_every` the solver
    /// passes through (inside the step, at a synchronised state) a history
    /// row is taken, and from `avg_from` on the bins, windows and planes
    /// accumulate.
    fn step(&mut self, sample_every: f64, avg_from: f64) {
        let Loop {
            solver,
            bins,
            windows,
            planes,
            history,
            k_sample,
        } = self;
        let mut take = |sv: &Solver| {
            if sv.t + 1e-12 >= *k_sample as f64 * sample_every {
                let d = sv.diagnostics();
                history.push(HistoryRow {
                    t: sv.t,
                    q: d.q,
                    kinetic_energy: d.kinetic_energy,
                    u_max: d.u_max,
                    density_spread: d.density_spread,
                    dt: sv.dt,
                    z_mean: d.z_mean,
                });
                if sv.t + 1e-12 >= avg_from {
                    sv.accumulate(bins, windows);
                    sv.accumulate_planes(planes);
                }
                while (*k_sample as f64) * sample_every <= sv.t + 1e-12 {
                    *k_sample += 1;
                }
            }
        };
        solver.step(&mut take);
    }

    fn snapshot(&self) -> checkpoint::Snapshot {
        checkpoint::Snapshot {
            t: self.solver.t,
            step: self.solver.step,
            k_sample: self.k_sample,
            dt: self.solver.dt,
            parts: self.solver.parts.clone(),
            bins: self.bins.clone(),
            windows: self.windows.clone(),
            planes: self.planes.clone(),
            history: self.history.clone(),
        }
    }

    /// The averages, the drift windows, the trend and the statistics of a
    /// run that did `steps` steps in `wall` seconds.
    fn output(self, case: &Case, steps: u64, wall: f64, interrupted: bool) -> RunOutput {
        let n_total = self.solver.parts.len();
        let n_fluid = self.solver.n_fluid();
        let profile = self.bins.profile();
        let plane_flux = self.planes.result(&profile, self.solver.prm.rho0);
        let (tr, q_mean) = trend(&self.history, case.sph.average_from);
        RunOutput {
            windows: self.windows.profiles(),
            plane_flux,
            profile,
            trend: tr,
            steady: tr.abs() < case.verify.steadiness,
            q_mean,
            stats: RunStats {
                steps,
                total_steps: self.solver.step,
                wall_seconds: wall,
                fluid_particles: n_fluid,
                wall_particles: n_total - n_fluid,
                particle_steps_per_second: steps as f64 * n_total as f64 / wall.max(1e-9),
                dt_limit: self.solver.limit,
                dt: self.solver.dt,
                t: self.solver.t,
            },
            history: self.history,
            interrupted,
        }
    }
}

/// Run the SPH model of `case` (docs/sph.md) and return the averaged profiles,
/// plane flux, history and statistics.
pub fn run(
    case: &Case,
    opts: &RunOptions,
    progress: &mut dyn FnMut(&Progress),
) -> Result<RunOutput, SphError> {
    let set = Settings::of(case, opts)?;
    let pool = match set.threads {
        Some(n) => Some(Arc::new(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| SphError::Options(format!("cannot build thread pool: {e}")))?,
        )),
        None => None,
    };
    let t_end = set.t_end;
    let mut lp = match &opts.checkpoint_dir {
        Some(dir) if opts.resume => Loop::resume(case, dir)?,
        _ => Loop::fresh(case, opts, set.window)?,
    };
    lp.solver.pool = pool;
    // the size of the run's own pool (`None`: rayon's global pool)
    let mut pool_threads = set.threads;
    let n_total = lp.solver.parts.len();
    let start = Instant::now();
    let step0 = lp.solver.step;
    let mut last_report = Instant::now();
    let t0 = lp.solver.t;
    let mut checkpoints = opts
        .checkpoint_dir
        .as_ref()
        .map(|dir| (dir, Cadence::after(t0, case.sph.checkpoint_every, false)));
    let vtk_dir = opts.vtk_dir.as_ref().or(opts.checkpoint_dir.as_ref());
    let mut snapshots = match (vtk_dir, set.vtk_every) {
        (Some(dir), Some(e)) => Some((dir, Cadence::after(t0, e, true))),
        _ => None,
    };
    let mut interrupted = false;
    while lp.solver.t < t_end {
        if let Some(stop) = &opts.stop {
            if stop.load(Ordering::Relaxed) {
                interrupted = true;
                break;
            }
        }
        lp.step(case.sph.sample_every, case.sph.average_from);
        check_blow_up(&lp.solver, set.density_limit)?;
        let t = lp.solver.t;
        if let Some((dir, k)) = snapshots
            .as_mut()
            .and_then(|(dir, c)| c.due(t).map(|k| (dir, k)))
        {
            let path = dir.join(format!("particles_{k:05}.vtp"));
            let text = vtk::polydata(&lp.solver.parts, &lp.solver.fields, t);
            physics::io::atomic_write(&path, text.as_bytes()).map_err(|e| SphError::Io {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
        }
        if let Some((dir, c)) = checkpoints.as_mut() {
            if c.due(t).is_some() {
                checkpoint::write(dir, case, &lp.snapshot())?;
            }
        }
        if last_report.elapsed().as_secs_f64() > 0.2 {
            last_report = Instant::now();
            if let Some(budget) = &opts.thread_budget {
                let want = budget.load(Ordering::Relaxed).max(1);
                if pool_threads != Some(want) {
                    lp.solver.set_threads(want);
                    pool_threads = Some(want);
                }
            }
            let wall = start.elapsed().as_secs_f64();
            progress(&Progress {
                t,
                t_end,
                step: lp.solver.step,
                wall_seconds: wall,
                particle_steps_per_second: (lp.solver.step - step0) as f64 * n_total as f64
                    / wall.max(1e-9),
                q: lp.history.last().map_or(0.0, |h| h.q),
            });
        }
    }
    if let Some(dir) = &opts.checkpoint_dir {
        checkpoint::write(dir, case, &lp.snapshot())?;
    }
    let wall = start.elapsed().as_secs_f64();
    let steps = lp.solver.step - step0;
    Ok(lp.output(case, steps, wall, interrupted))
}

/// Blow-up detection: non-finite values, a particle through the bed or far
/// above the surface, density deviation from hydrostatic beyond `limit`.
pub fn check_blow_up(s: &Solver, limit: f64) -> Result<(), SphError> {
    let p = &s.parts;
    let prm = &s.prm;
    let hh = prm.column_height;
    let scheme_hint = match prm.pressure_gradient {
        physics::PressureGradient::Paper => "",
        _ => {
            ". The difference / hydrostatic-split pressure forms have no restoring \
             force for the particle order (free-surface row, bed): use \
             sph.pressure_gradient = \"paper\" or add sph.shifting"
        }
    };
    let err = |a: usize, what: String, hint: &str| SphError::BlowUp {
        step: s.step,
        time: s.t,
        particle: p.id[a],
        what: format!(
            "{what} (particle at z = {:.5} m; H = {} m)",
            p.z[a], prm.depth
        ),
        hint: format!("{hint}{scheme_hint}"),
    };
    for a in 0..p.len() {
        if p.kind[a] != Kind::Fluid {
            continue;
        }
        let vals = [p.x[a], p.z[a], p.u[a], p.w[a], p.rho[a]];
        if vals.iter().any(|v| !v.is_finite()) {
            return Err(err(
                a,
                format!(
                    "non-finite state (x, z, u, w, rho) = ({}, {}, {}, {}, {})",
                    vals[0], vals[1], vals[2], vals[3], vals[4]
                ),
                "reduce sph.cfl or check the case parameters",
            ));
        }
        if p.z[a] < prm.bed - 0.5 * prm.dp {
            return Err(err(
                a,
                format!(
                    "fluid particle at z = {:.5} m went through the bed (z_b = {} m)",
                    p.z[a], prm.bed
                ),
                "keep sph.density_diffusion on (0.1), use wall = \"adami\", reduce sph.cfl",
            ));
        }
        if p.z[a] > prm.depth + hh {
            return Err(err(
                a,
                format!(
                    "fluid particle at z = {:.5} m, far above the free surface H = {} m",
                    p.z[a], prm.depth
                ),
                "the particle order broke down: try a symmetric pressure gradient \
                 (sph.pressure_gradient = \"paper\") or particle shifting",
            ));
        }
        let dev = (p.rho[a] - prm.hydrostatic_density(p.z[a])).abs() / prm.rho0;
        if dev > limit {
            return Err(err(
                a,
                format!(
                    "density {:.3} kg/m^3 deviates {:.1} % from hydrostatic (limit {:.1} %)",
                    p.rho[a],
                    100.0 * dev,
                    100.0 * limit
                ),
                "pressure noise grew without bound: keep sph.density_diffusion = 0.1, \
                 reduce sph.cfl or raise sph.sound_speed",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
