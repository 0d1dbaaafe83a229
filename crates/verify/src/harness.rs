//! The cross-check harness (docs/validation.md §1): run the 1-D column model and the SPH
//! model of the same case, time-average the SPH flow and measure how far it
//! is from the 1-D reference and the linear shear law.
//!
//! Entry points: [`cross_check`] (one SPH run against the reference),
//! [`verify`] (the main job: default scheme, `paper` scheme and SPS, with a
//! report and figures), [`converge`] (refinement study), [`sweep`] (closure
//! benchmarking). Nothing here knows about the command line; progress is
//! reported through a callback.
//!
//! Agreement is earned, not inherited: every SPH run starts from
//! `start_scale` × the 1-D profile (0.7 by default), and averaging begins no
//! earlier than the time the 1-D spin-up model needs to relax from that
//! start to within 1 % in discharge.

use std::path::{Path, PathBuf};
use std::time::Instant;

use physics::Case;
use serde::Serialize;

use crate::metrics::{self, BinnedError, Interpolator, MetricError};
use crate::plots::{self, Curve, Levels, PlotError};
use crate::report::{Check, Report};

/// Harness failure (not a tolerance miss: those are [`Check`]s).
#[derive(Debug, thiserror::Error)]
pub enum HarnessError {
    /// Bad case overrides made by the harness.
    #[error(transparent)]
    Case(#[from] physics::CaseError),
    /// The column model failed.
    #[error("1-D column model failed")]
    Column(#[from] column::ColumnError),
    /// The SPH model failed.
    #[error("SPH run `{label}` failed")]
    Sph {
        /// Which run.
        label: String,
        /// Why.
        #[source]
        source: sph::SphError,
    },
    /// A metric could not be computed.
    #[error("cannot compute {what}")]
    Metric {
        /// Which metric.
        what: String,
        /// Why.
        #[source]
        source: MetricError,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// Output failed.
    #[error("cannot write {path}: {message}")]
    Io {
        /// File.
        path: String,
        /// OS message.
        message: String,
    },
}

fn metric<T>(what: &str, r: Result<T, MetricError>) -> Result<T, HarnessError> {
    r.map_err(|source| HarnessError::Metric {
        what: what.into(),
        source,
    })
}

fn write(path: &Path, text: &str) -> Result<(), HarnessError> {
    physics::io::atomic_write(path, text.as_bytes()).map_err(|e| HarnessError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Overrides that select the paper's plain SPH formulation: cubic spline,
/// h = 1.3 d_p, symmetric pressure gradient, no shifting (docs/sph.md, docs/validation.md §2).
pub const PAPER_SCHEME: &[&str] = &[
    "sph.kernel=cubic",
    "sph.smoothing_ratio=1.3",
    "sph.pressure_gradient=paper",
    "sph.shifting=0",
    "sph.kernel_correction=off",
];

/// Overrides that select the paper's numerics in full: its plain SPH
/// formulation ([`PAPER_SCHEME`]) with its speed of sound c0 = 16 m/s and
/// Monaghan's predictor–corrector, the scheme roughbed ran before the
/// weakly compressible criterion set c0 (docs/validation.md §6).
pub const PAPER_C16_SCHEME: &[&str] = &[
    "sph.kernel=cubic",
    "sph.smoothing_ratio=1.3",
    "sph.pressure_gradient=paper",
    "sph.shifting=0",
    "sph.kernel_correction=off",
    "sph.sound_speed=16",
    "sph.integrator=predictor-corrector",
];

/// Particle spacing of `--quick` runs (m).
pub const QUICK_SPACING: f64 = 0.004;

/// Averaging window of `--quick` runs (s).
pub const QUICK_WINDOW: f64 = 4.0;

/// The CI-sized version of a case: d_p = 4 mm and a 4 s averaging window
/// (the window still starts after the 1-D relaxation time, see [`timing`]).
pub fn quick_case(case: &Case) -> Result<Case, HarnessError> {
    let window = (case.sph.t_end - case.sph.average_from).min(QUICK_WINDOW);
    Ok(case.with_overrides(&[
        &format!("sph.particle_spacing={QUICK_SPACING}"),
        &format!("sph.t_end={}", case.sph.average_from + window),
    ])?)
}

/// Settings of one SPH cross-check run.
#[derive(Debug, Clone)]
pub struct RunPlan {
    /// Short label ("mixing length", "paper scheme", "SPS").
    pub label: String,
    /// Case of this run (scheme and closure overrides applied).
    pub case: Case,
    /// Start: `start_scale` × the 1-D profile of the reference case.
    pub start_scale: f64,
    /// Averaging starts here (s).
    pub average_from: f64,
    /// End time (s).
    pub t_end: f64,
    /// Worker threads (None = all).
    pub threads: Option<usize>,
    /// Directory for this run's CSV/JSON (None = no files).
    pub out_dir: Option<PathBuf>,
}

/// Metrics of one SPH run against the 1-D reference and the linear law.
#[derive(Debug, Clone, Serialize)]
pub struct RunMetrics {
    /// E_u = ‖u_sph − u_1d‖/‖u_1d‖ over bins with 0 < z < H − 2h.
    pub e_u: f64,
    /// E_u against the 1-D *transient* from the same start at the same
    /// time-averaging window (separates "not yet steady" from "wrong").
    pub e_u_transient: f64,
    /// E_τ of the plane-flux total vs ρgS0(H − z), drag top < z < H − 2h.
    pub e_tau_total: f64,
    /// E_τ of the bin-averaged total stress (model + viscous + resolved).
    pub e_tau_bins: f64,
    /// E_τ of the modelled turbulent stress alone.
    pub e_tau_model: f64,
    /// Share of the plane-flux total carried by pressure pairs at mid-depth (-).
    pub pressure_share_mid: f64,
    /// Mean pressure-pair stress at mid-depth (Pa).
    pub pressure_stress_mid: f64,
    /// Mean implied numerical viscosity at mid-depth (m²/s).
    pub nu_numerical_mid: f64,
    /// Mean 1-D eddy viscosity at mid-depth (m²/s), for scale.
    pub nu_t_mid: f64,
    /// Mean modelled stress at mid-depth (Pa).
    pub model_stress_mid: f64,
    /// ⟨q⟩ over the averaging window / q_1d (-).
    pub q_ratio: f64,
    /// Relative discharge trend over the averaging window (-).
    pub trend: f64,
    /// |trend| below `verify.steadiness`.
    pub steady: bool,
    /// The averaging window was long enough to judge steadiness: at least
    /// `column::min_steadiness_window` and 10 samples (docs/usage.md §2.1).
    pub steadiness_judged: bool,
    /// Bins used by E_u.
    pub bins: usize,
}

/// One finished SPH run with its metrics.
#[derive(Debug, Clone, Serialize)]
pub struct RunResult {
    /// Label.
    pub label: String,
    /// Case used.
    #[serde(skip)]
    pub case: Case,
    /// Start scale.
    pub start_scale: f64,
    /// Averaging start (s).
    pub average_from: f64,
    /// SPH output.
    pub output: sph::RunOutput,
    /// Metrics.
    pub metrics: RunMetrics,
}

/// The 1-D reference of a case: steady solution and spin-up from the start.
#[derive(Debug, Clone)]
pub struct Reference {
    /// Steady 1-D solution.
    pub steady: column::Steady,
    /// Spin-up from `start_scale` × steady.
    pub spinup: column::Spinup,
    /// Start scale.
    pub start_scale: f64,
    /// Time for the 1-D model to relax to within 1 % in discharge (s).
    pub relaxation_time: f64,
}

impl Reference {
    /// Solve the steady column and the spin-up from `start_scale` × steady,
    /// run for at least `t_min` seconds.
    pub fn new(case: &Case, start_scale: f64, t_min: f64) -> Result<Reference, HarnessError> {
        let steady = column::solve_steady(case)?;
        let spinup = column::spinup(
            case,
            column::Start::Scaled(start_scale),
            column::SpinupOptions {
                tolerance: 0.01,
                t_min,
                ..Default::default()
            },
        )?;
        let relaxation_time = spinup.t_steady;
        Ok(Reference {
            steady,
            spinup,
            start_scale,
            relaxation_time,
        })
    }

    fn interpolator(&self) -> Result<Interpolator, HarnessError> {
        metric(
            "1-D profile",
            Interpolator::new(&self.steady.profile.z, &self.steady.profile.u),
        )
    }
}

/// Mid-depth band used for stress shares: the middle half of the region
/// between the drag-zone top and H − 2h (m).
pub fn mid_band(case: &Case) -> (f64, f64) {
    let lo = case.drag_top();
    let hi = case.surface_band();
    let w = hi - lo;
    (lo + 0.25 * w, lo + 0.75 * w)
}

fn band_mean(z: &[f64], v: &[f64], lo: f64, hi: f64) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (&zi, &vi) in z.iter().zip(v) {
        if zi > lo && zi < hi && vi.is_finite() {
            s += vi;
            n += 1;
        }
    }
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// Progress callback of the harness: run label and SPH progress. `Send`, so
/// that runs can report from worker threads (see [`run_plans`]).
pub type Progress<'a> = dyn FnMut(&str, &sph::Progress) + Send + 'a;

/// Run several plans against one reference and return their results in plan
/// order. With more than one plan the runs go side by side: `threads`
/// workers (default: all cores) are shared out, one run per worker and
/// `threads / runs` threads per run when there are more workers than runs.
/// SPH results do not depend on the thread count, so this changes the wall
/// time only (on the 2-core CI machine ≈ 1.5–2× less than running the
/// small d_p = 4 mm cases one after another on 2 threads each, which
/// scale poorly). `order` is the execution order (longest first balances
/// the workers); the first error in plan order is returned.
pub fn run_plans(
    plans: &[RunPlan],
    order: &[usize],
    reference: &Reference,
    threads: Option<usize>,
    progress: &mut Progress,
) -> Result<Vec<RunResult>, HarnessError> {
    let total = threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let workers = total.min(plans.len()).max(1);
    if workers == 1 {
        return plans
            .iter()
            .map(|p| cross_check(p, reference, progress))
            .collect();
    }
    let per_run = (total / plans.len()).max(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<Result<RunResult, HarnessError>>>> =
        plans.iter().map(|_| std::sync::Mutex::new(None)).collect();
    // each run's thread budget; a worker that finds the queue empty hands
    // its threads to the run that started last (the one with the most work
    // left), so no core idles while a run is left (results do not depend
    // on the thread count)
    let budgets: Vec<std::sync::Arc<std::sync::atomic::AtomicUsize>> = plans
        .iter()
        .map(|_| std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(per_run)))
        .collect();
    let running = std::sync::Mutex::new(Vec::<usize>::new());
    let shared = std::sync::Mutex::new(progress);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                let mut mine = per_run;
                loop {
                    let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(&i) = order.get(k) else {
                        let run = running.lock().unwrap_or_else(|e| e.into_inner());
                        if let Some(&j) = run.last() {
                            budgets[j].fetch_add(mine, std::sync::atomic::Ordering::Relaxed);
                        }
                        break;
                    };
                    budgets[i].store(mine, std::sync::atomic::Ordering::Relaxed);
                    running.lock().unwrap_or_else(|e| e.into_inner()).push(i);
                    let plan = RunPlan {
                        threads: Some(mine),
                        ..plans[i].clone()
                    };
                    let r = run_one(
                        &plan,
                        reference,
                        &mut |l, p| {
                            let mut f = shared.lock().unwrap_or_else(|e| e.into_inner());
                            f(l, p)
                        },
                        Some(budgets[i].clone()),
                    );
                    running
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .retain(|&j| j != i);
                    // threads handed to this run come back to its worker
                    mine = budgets[i].load(std::sync::atomic::Ordering::Relaxed).max(1);
                    *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                }
            });
        }
    });
    slots
        .into_iter()
        .enumerate()
        .map(|(i, s)| {
            s.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .unwrap_or_else(|| panic!("plan {i} missing from the execution order"))
        })
        .collect()
}

/// Run one SPH case and measure it against the reference.
pub fn cross_check(
    plan: &RunPlan,
    reference: &Reference,
    progress: &mut Progress,
) -> Result<RunResult, HarnessError> {
    run_one(plan, reference, progress, None)
}

/// [`cross_check`] with a thread budget the run follows (see
/// [`sph::RunOptions::thread_budget`]).
fn run_one(
    plan: &RunPlan,
    reference: &Reference,
    progress: &mut Progress,
    thread_budget: Option<std::sync::Arc<std::sync::atomic::AtomicUsize>>,
) -> Result<RunResult, HarnessError> {
    plan.case.check_sph()?;
    let mut case = plan.case.clone();
    case.sph.average_from = plan.average_from;
    case.sph.t_end = plan.t_end;
    case.sph.init = physics::Init::Column;
    let p = &reference.steady.profile;
    let table: Vec<(f64, f64)> =
        p.z.iter()
            .zip(&p.u)
            .map(|(&z, &u)| (z, plan.start_scale * u))
            .collect();
    let opts = sph::RunOptions {
        init_profile: Some(table),
        t_end: plan.t_end,
        threads: plan.threads,
        thread_budget,
        ..Default::default()
    };
    let label = plan.label.clone();
    let output = sph::run(&case, &opts, &mut |pr| progress(&label, pr)).map_err(|source| {
        HarnessError::Sph {
            label: plan.label.clone(),
            source,
        }
    })?;
    let metrics = measure(&case, reference, &output, plan.average_from)?;
    if let Some(dir) = &plan.out_dir {
        write(&dir.join("profile.csv"), &output.profile.to_csv())?;
        write(&dir.join("planeflux.csv"), &output.plane_flux.to_csv())?;
        write(&dir.join("history.csv"), &sph::history_csv(&output.history))?;
        let summary = serde_json::json!({
            "label": plan.label,
            "metrics": metrics,
            "stats": output.stats,
            "trend": output.trend,
            "steady": output.steady,
            "q_mean": output.q_mean,
            "start_scale": plan.start_scale,
            "average_from": plan.average_from,
            "t_end": plan.t_end,
            "case": case,
        });
        write(
            &dir.join("summary.json"),
            &serde_json::to_string_pretty(&summary).expect("serialisable"),
        )?;
    }
    Ok(RunResult {
        label: plan.label.clone(),
        case,
        start_scale: plan.start_scale,
        average_from: plan.average_from,
        output,
        metrics,
    })
}

/// Mean particle height of each bin (m), the bin centre where a bin is empty.
pub fn sample_heights(p: &sph::BinProfile) -> Vec<f64> {
    p.z.iter()
        .zip(&p.z_mean)
        .map(|(&c, &m)| if m.is_finite() { m } else { c })
        .collect()
}

/// Metrics of an SPH output (docs/validation.md §1).
pub fn measure(
    case: &Case,
    reference: &Reference,
    out: &sph::RunOutput,
    average_from: f64,
) -> Result<RunMetrics, HarnessError> {
    let surface_band = case.surface_band();
    let drag_top = case.drag_top();
    let u1 = reference.interpolator()?;
    let pr = &out.profile;
    // Compare each bin at the mean height of its particle samples, not at
    // the bin centre: particle rows need not sit at bin centres (3.87 mm
    // rows in 4 mm bins), and in the near-bed shear the offset alone would
    // bias E_u by several per cent.
    let zs = sample_heights(pr);
    let e_u: BinnedError = metric(
        "E_u",
        metrics::e_u(&zs, &pr.u, &|z| u1.eval(z), surface_band),
    )?;
    // The 1-D transient from the same start, averaged over the same window.
    let t_end = out.stats.t;
    let n_avg = 8;
    let transient: Vec<f64> = {
        let profiles: Vec<column::Profile> = (0..n_avg)
            .map(|k| {
                let t = average_from + (k as f64 + 0.5) / n_avg as f64 * (t_end - average_from);
                reference.spinup.profile_at(t)
            })
            .collect();
        zs.iter()
            .map(|&z| profiles.iter().map(|p| p.velocity_at(z)).sum::<f64>() / n_avg as f64)
            .collect()
    };
    let e_u_transient = metric(
        "E_u (transient)",
        metrics::binned_relative_l2(
            &zs,
            &pr.u,
            &|z| {
                let i = zs.partition_point(|&x| x < z).min(zs.len() - 1);
                transient[i]
            },
            0.0,
            surface_band,
        ),
    )?
    .value;
    let lin = |z: f64| case.linear_shear_stress(z);
    let pf = &out.plane_flux;
    let e_tau_total = metric(
        "E_tau (plane flux)",
        metrics::e_tau(&pf.z, &pf.total, &lin, drag_top, surface_band),
    )?
    .value;
    let e_tau_bins = metric(
        "E_tau (bins)",
        metrics::e_tau(&zs, &pr.tau_total, &lin, drag_top, surface_band),
    )?
    .value;
    let e_tau_model = metric(
        "E_tau (model)",
        metrics::e_tau(&zs, &pr.tau_model, &lin, drag_top, surface_band),
    )?
    .value;
    let (lo, hi) = mid_band(case);
    let pressure_share_mid = metric(
        "pressure share",
        metrics::share(&pf.z, &pf.pressure, &pf.total, lo, hi),
    )?
    .value;
    let sp = &reference.steady.profile;
    Ok(RunMetrics {
        e_u: e_u.value,
        e_u_transient,
        e_tau_total,
        e_tau_bins,
        e_tau_model,
        pressure_share_mid,
        pressure_stress_mid: band_mean(&pf.z, &pf.pressure, lo, hi),
        nu_numerical_mid: band_mean(&pf.z, &pf.nu_numerical, lo, hi),
        nu_t_mid: band_mean(&sp.z, &sp.nut, lo, hi),
        model_stress_mid: band_mean(&zs, &pr.tau_model, lo, hi),
        q_ratio: out.q_mean / reference.steady.summary.q,
        trend: out.trend,
        steady: out.steady,
        steadiness_judged: {
            let t: Vec<f64> = out
                .history
                .iter()
                .filter(|h| h.t >= case.sph.average_from)
                .map(|h| h.t)
                .collect();
            let window = match (t.first(), t.last()) {
                (Some(a), Some(b)) => b - a,
                _ => 0.0,
            };
            t.len() >= 10
                && window >= column::min_steadiness_window(case, &reference.steady.summary)
        },
        bins: e_u.bins,
    })
}

/// Options of [`verify`].
#[derive(Debug, Clone)]
pub struct VerifyOptions {
    /// CI-sized run (d_p = 4 mm).
    pub quick: bool,
    /// Start scale of the SPH runs (× the 1-D profile).
    pub start_scale: f64,
    /// Output directory (report.md, SVGs, one subdirectory per run).
    pub out_dir: PathBuf,
    /// Worker threads (None = all).
    pub threads: Option<usize>,
    /// Also run the paper scheme.
    pub paper: bool,
    /// Also run SPS.
    pub sps: bool,
}

/// Outcome of [`verify`].
#[derive(Debug, Clone)]
pub struct VerifyOutcome {
    /// The report (written to `out_dir/report.md`).
    pub report: Report,
    /// Runs in order: default scheme, paper scheme, SPS (as requested).
    pub runs: Vec<RunResult>,
    /// 1-D reference.
    pub reference: Reference,
    /// The case as run (quick overrides applied).
    pub case: Case,
    /// Wall time of everything (s).
    pub wall_seconds: f64,
}

impl VerifyOutcome {
    /// One line per failed gate.
    pub fn reasons(&self) -> Vec<String> {
        self.report.reasons()
    }
}

/// Resolve the timing of a cross-check: averaging starts no earlier than the
/// 1-D relaxation time from the start, and lasts at least the case's window.
pub fn timing(case: &Case, reference: &Reference) -> (f64, f64) {
    let window = case.sph.t_end - case.sph.average_from;
    let average_from = case.sph.average_from.max(reference.relaxation_time);
    (average_from, average_from + window)
}

/// The main job (docs/validation.md §1, docs/usage.md §3): 1-D reference, SPH with the mixing-length
/// closure (default scheme), the paper's plain scheme, and SPS, all for
/// the same physical time; report and figures in `opts.out_dir`.
pub fn verify(
    case: &Case,
    opts: &VerifyOptions,
    progress: &mut Progress,
) -> Result<VerifyOutcome, HarnessError> {
    let t0 = Instant::now();
    let case = if opts.quick {
        quick_case(case)?
    } else {
        case.clone()
    };
    let reference = Reference::new(&case, opts.start_scale, case.sph.t_end)?;
    let (average_from, t_end) = timing(&case, &reference);
    let mut plans = vec![RunPlan {
        label: "mixing length (default scheme)".into(),
        case: case.clone(),
        start_scale: opts.start_scale,
        average_from,
        t_end,
        threads: opts.threads,
        out_dir: Some(opts.out_dir.join("sph-default")),
    }];
    if opts.paper {
        plans.push(RunPlan {
            label: "mixing length (paper scheme)".into(),
            case: case.with_overrides(PAPER_SCHEME)?,
            out_dir: Some(opts.out_dir.join("sph-paper")),
            ..plans[0].clone()
        });
    }
    if opts.sps {
        plans.push(RunPlan {
            label: "SPS-Smagorinsky (default scheme)".into(),
            case: case.with_overrides(&["turbulence.model=sps"])?,
            out_dir: Some(opts.out_dir.join("sph-sps")),
            ..plans[0].clone()
        });
    }
    // the SPS run is the slowest, the paper scheme the fastest: start the
    // SPS run first so that the workers finish together
    let mut order: Vec<usize> = (0..plans.len()).collect();
    order.sort_by_key(|&i| match plans[i].case.turbulence.model {
        physics::TurbulenceModel::Sps => 0,
        _ => 1 + usize::from(i > 0),
    });
    let runs = run_plans(&plans, &order, &reference, opts.threads, progress)?;
    let wall_seconds = t0.elapsed().as_secs_f64();
    let report = build_report(&case, opts, &reference, &runs, wall_seconds)?;
    report
        .write(&opts.out_dir.join("report.md"))
        .map_err(|e| HarnessError::Io {
            path: opts.out_dir.join("report.md").display().to_string(),
            message: e.to_string(),
        })?;
    let summary = serde_json::json!({
        "case": case.name,
        "passed": report.passed(),
        "failures": report.reasons(),
        "relaxation_time": reference.relaxation_time,
        "start_scale": opts.start_scale,
        "q_1d": reference.steady.summary.q,
        "runs": runs.iter().map(|r| serde_json::json!({
            "label": r.label, "metrics": r.metrics, "stats": r.output.stats,
        })).collect::<Vec<_>>(),
        "wall_seconds": wall_seconds,
    });
    write(
        &opts.out_dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary).expect("serialisable"),
    )?;
    Ok(VerifyOutcome {
        report,
        runs,
        reference,
        case,
        wall_seconds,
    })
}

fn f4(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "n/a".into()
    }
}

fn sci(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3e}")
    } else {
        "n/a".into()
    }
}

/// Gates and targets of a default-scheme run.
pub fn checks(case: &Case, m: &RunMetrics) -> Vec<Check> {
    let v = &case.verify;
    let dp = case.sph.particle_spacing;
    let target_u = if dp >= 0.004 - 1e-12 { 0.05 } else { 0.03 };
    vec![
        Check::at_most("E_u (mixing length, default scheme)", m.e_u, v.e_u),
        Check::at_most("E_τ plane-flux total", m.e_tau_total, v.e_tau),
        Check::at_most(
            "|discharge trend| over averaging window",
            m.trend.abs(),
            v.steadiness,
        )
        .with_detail("a flow still accelerating or decaying is not converged"),
        Check::at_most("E_u target (docs/validation.md §1)", m.e_u, target_u).target(),
        Check::at_most(
            "pressure-pair share of mid-depth shear (target at 2 mm)",
            m.pressure_share_mid,
            0.10,
        )
        .target(),
    ]
}

fn build_report(
    case: &Case,
    opts: &VerifyOptions,
    reference: &Reference,
    runs: &[RunResult],
    wall_seconds: f64,
) -> Result<Report, HarnessError> {
    let s = &reference.steady.summary;
    let mut r = Report::new(format!("roughbed verify — {}", case.name));
    let first = &runs[0];
    r.setting("case", case.to_string())
        .setting(
            "mode",
            if opts.quick {
                "quick (CI)"
            } else {
                "full (paper resolution)"
            },
        )
        .setting("d_p", format!("{} m", case.sph.particle_spacing))
        .setting("default scheme", case.scheme_summary())
        .setting(
            "start",
            format!("{} × the steady 1-D profile", opts.start_scale),
        )
        .setting(
            "1-D relaxation time from that start (1 % in q)",
            format!("{:.2} s", reference.relaxation_time),
        )
        .setting(
            "averaging window",
            format!(
                "{:.2} s .. {:.2} s",
                first.average_from, first.output.stats.t
            ),
        )
        .setting(
            "1-D q, U, u_surface",
            format!(
                "{:.5} m²/s, {:.4} m/s, {:.4} m/s",
                s.q, s.u_mean, s.u_surface
            ),
        )
        .setting("wall time (all runs)", format!("{wall_seconds:.1} s"));
    for c in checks(case, &first.metrics) {
        r.check(c);
    }
    let headers = [
        "run",
        "E_u",
        "E_u vs 1-D transient",
        "E_τ plane total",
        "E_τ bins total",
        "E_τ model",
        "q/q_1d",
        "trend",
        "steady",
        "pressure share (mid)",
        "ν_num (mid) m²/s",
        "ν_t 1-D (mid) m²/s",
        "steps",
        "wall s",
        "particle-steps/s",
    ];
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|x| {
            let m = &x.metrics;
            let st = &x.output.stats;
            vec![
                x.label.clone(),
                f4(m.e_u),
                f4(m.e_u_transient),
                f4(m.e_tau_total),
                f4(m.e_tau_bins),
                f4(m.e_tau_model),
                f4(m.q_ratio),
                sci(m.trend),
                if !m.steadiness_judged {
                    "not judged (window too short)".into()
                } else if m.steady {
                    "yes".into()
                } else {
                    "no".into()
                },
                f4(m.pressure_share_mid),
                sci(m.nu_numerical_mid),
                sci(m.nu_t_mid),
                st.total_steps.to_string(),
                format!("{:.1}", st.wall_seconds),
                sci(st.particle_steps_per_second),
            ]
        })
        .collect();
    r.table("Runs", &headers, &rows);
    if let Some(ml) = runs
        .iter()
        .find(|x| x.case.turbulence.model == physics::TurbulenceModel::MixingLength)
    {
        if let Some(sps) = runs
            .iter()
            .find(|x| x.case.turbulence.model == physics::TurbulenceModel::Sps)
        {
            let ratio = sps.metrics.model_stress_mid / ml.metrics.model_stress_mid;
            r.section(
                "SPS-Smagorinsky comparison",
                format!(
                    "Same start, same physical time. Mid-depth modelled stress: SPS {:.4} Pa vs \
                     mixing length {:.4} Pa (ratio {:.3}). C_s Δ = {:.1e} m is far below l_m ≈ 4–9 mm, \
                     so the SPS closure carries almost no stress; its flow is {} (trend {:.2e}) and the \
                     pressure pairs carry {:.0} % of its mid-depth plane flux. An SPS profile that looks \
                     reasonable here is held back by the scheme's numerical viscosity or not yet steady \
                     — the 1-D SPS steady state has a surface velocity an order of magnitude larger.",
                    sps.metrics.model_stress_mid,
                    ml.metrics.model_stress_mid,
                    ratio,
                    case.turbulence.smagorinsky * case.sph.particle_spacing,
                    if sps.metrics.steady { "steady" } else { "not steady" },
                    sps.metrics.trend,
                    100.0 * sps.metrics.pressure_share_mid,
                ),
            );
        }
    }
    let names = write_figures(case, &opts.out_dir, reference, runs)?;
    for (file, caption) in names {
        r.image(caption, file);
    }
    Ok(r)
}

/// Write the report figures (a)–(g); returns (file, caption) pairs.
pub fn write_figures(
    case: &Case,
    dir: &Path,
    reference: &Reference,
    runs: &[RunResult],
) -> Result<Vec<(String, String)>, HarnessError> {
    let lv = Levels::from_case(case);
    let p = &reference.steady.profile;
    let sub = format!("{}, d_p = {} m", case.name, case.sph.particle_spacing);
    let one_d = |label: &str, v: &[f64]| Curve::new(label, p.z.clone(), v.to_vec());
    let sph_curve = |r: &RunResult, v: &[f64], what: &str| {
        Curve::new(
            format!("SPH {} {what}", r.label),
            sample_heights(&r.output.profile),
            v.to_vec(),
        )
    };
    let mut out = Vec::new();
    let mut put = |name: &str, caption: &str, svg: String| -> Result<(), HarnessError> {
        plots::save_svg(&dir.join(name), &svg)?;
        out.push((name.to_string(), caption.to_string()));
        Ok(())
    };
    let vel = plots::ProfileFigure {
        subtitle: sub.clone(),
        reference: vec![one_d("1-D column (mixing length)", &p.u)],
        sph: runs
            .iter()
            .map(|r| sph_curve(r, &r.output.profile.u, "⟨u⟩"))
            .collect(),
    };
    put(
        "a_velocity.svg",
        "(a) velocity profile",
        plots::velocity_svg(&vel, &lv)?,
    )?;
    put(
        "b_velocity_log.svg",
        "(b) velocity on a log axis (paper Fig 4a)",
        plots::velocity_log_svg(&vel, &lv)?,
    )?;
    let lin = |z: f64| case.linear_shear_stress(z);
    let linear_law = Curve::sample("linear law ρgS0(H − z)", lv.bed, lv.surface, 60, &lin);
    let first = &runs[0];
    let fp = &first.output.profile;
    let stress = plots::StressFigure {
        subtitle: format!("{sub}, {}", first.label),
        linear_law: Some(linear_law.clone()),
        reference: vec![
            one_d("1-D turbulent τ", &p.tau_turb),
            one_d("1-D viscous τ", &p.tau_visc),
        ],
        sph: vec![
            sph_curve(first, &fp.tau_model, "modelled τ_xz"),
            sph_curve(first, &fp.tau_visc, "viscous"),
            sph_curve(first, &fp.tau_reynolds, "resolved −ρ⟨u′w′⟩"),
            sph_curve(first, &fp.tau_total, "total"),
        ],
    };
    put(
        "c_stress.svg",
        "(c) shear stress vs the linear law (Figs 2b, 4b)",
        plots::stress_svg(&stress, &lv)?,
    )?;
    let drag = plots::ProfileFigure {
        subtitle: sub.clone(),
        reference: vec![one_d("1-D drag acceleration", &p.drag)],
        sph: runs
            .iter()
            .map(|r| sph_curve(r, &r.output.profile.drag, "drag"))
            .collect(),
    };
    put(
        "d_drag.svg",
        "(d) drag acceleration in the drag zone (Fig 2c)",
        plots::drag_svg(&drag, &lv)?,
    )?;
    let lm = plots::ProfileFigure {
        subtitle: sub.clone(),
        reference: vec![
            one_d("Nezu–Rodi l_m", &p.lm),
            Curve::new(
                "SPS C_s Δ",
                vec![lv.bed, lv.surface],
                vec![case.turbulence.smagorinsky * case.sph.particle_spacing; 2],
            ),
        ],
        sph: Vec::new(),
    };
    put(
        "e_mixing_length.svg",
        "(e) mixing length (Fig 3)",
        plots::mixing_length_svg(&lm, &lv)?,
    )?;
    let dis = plots::DischargeFigure {
        subtitle: sub.clone(),
        runs: runs
            .iter()
            .map(|r| {
                plots::TimeSeries::new(
                    format!("SPH {}", r.label),
                    r.output.history.iter().map(|h| h.t).collect(),
                    r.output.history.iter().map(|h| h.q).collect(),
                )
            })
            .chain(std::iter::once(plots::TimeSeries::new(
                "1-D spin-up from the same start",
                reference.spinup.history.iter().map(|h| h.t).collect(),
                reference.spinup.history.iter().map(|h| h.q).collect(),
            )))
            .collect(),
        reference_q: Some(reference.steady.summary.q),
        average_from: Some(first.average_from),
    };
    put(
        "f_discharge.svg",
        "(f) discharge q(t): steadiness",
        plots::discharge_svg(&dis)?,
    )?;
    for r in runs {
        let pf = &r.output.plane_flux;
        let c = |name: &str, v: &[f64]| Curve::new(name, pf.z.clone(), v.to_vec());
        let fig = plots::PlaneFluxFigure {
            subtitle: format!("{sub}, {}", r.label),
            linear_law: Some(linear_law.clone()),
            reference_total: Some(one_d("1-D total τ", &p.tau_total)),
            components: vec![
                c("pressure pairs (numerical)", &pf.pressure),
                c("laminar pairs", &pf.laminar),
                c("turbulent-model pairs", &pf.turbulent),
                c("resolved −ρ⟨u′w′⟩", &pf.reynolds),
            ],
            total: Some(c("plane-flux total", &pf.total)),
        };
        let slug: String = r
            .label
            .chars()
            .map(|ch| {
                if ch.is_ascii_alphanumeric() {
                    ch.to_ascii_lowercase()
                } else {
                    '_'
                }
            })
            .collect();
        put(
            &format!("g_plane_flux_{slug}.svg"),
            &format!("(g) plane-flux stress decomposition — {}", r.label),
            plots::plane_flux_svg(&fig, &lv)?,
        )?;
    }
    Ok(out)
}

/// One row of a refinement study.
#[derive(Debug, Clone, Serialize)]
pub struct ConvergeRow {
    /// Scheme label.
    pub scheme: String,
    /// d_p (m).
    pub dp: f64,
    /// Metrics.
    pub metrics: RunMetrics,
    /// Wall time (s).
    pub wall_seconds: f64,
    /// Steps.
    pub steps: u64,
    /// Mean time step (s).
    pub dt: f64,
    /// Physical end time (s).
    pub t_end: f64,
}

/// A scheme for [`converge`]: label and case overrides.
#[derive(Debug, Clone)]
pub struct Scheme {
    /// Label.
    pub label: String,
    /// Overrides applied to the case.
    pub overrides: Vec<String>,
}

impl Scheme {
    /// The case's own (default) scheme.
    pub fn default_scheme() -> Scheme {
        Scheme {
            label: "default".into(),
            overrides: Vec::new(),
        }
    }
    /// The paper's plain scheme.
    pub fn paper() -> Scheme {
        Scheme {
            label: "paper".into(),
            overrides: PAPER_SCHEME.iter().map(|s| s.to_string()).collect(),
        }
    }
    /// The paper's plain scheme with its c0 = 16 m/s and the
    /// predictor–corrector ([`PAPER_C16_SCHEME`]).
    pub fn paper_c16() -> Scheme {
        Scheme {
            label: "paper-c16".into(),
            overrides: PAPER_C16_SCHEME.iter().map(|s| s.to_string()).collect(),
        }
    }
    /// The default scheme with the paper's c0 = 16 m/s and the
    /// predictor–corrector (the default scheme before docs/validation.md §6).
    pub fn default_c16() -> Scheme {
        Scheme {
            label: "default-c16".into(),
            overrides: vec![
                "sph.sound_speed=16".into(),
                "sph.integrator=predictor-corrector".into(),
            ],
        }
    }
}

/// Refinement study: every scheme at every spacing.
pub fn converge(
    case: &Case,
    spacings: &[f64],
    schemes: &[Scheme],
    start_scale: f64,
    out_dir: &Path,
    threads: Option<usize>,
    progress: &mut Progress,
) -> Result<Vec<ConvergeRow>, HarnessError> {
    let reference = Reference::new(case, start_scale, case.sph.t_end)?;
    let (average_from, t_end) = timing(case, &reference);
    let mut plans = Vec::new();
    let mut labels = Vec::new();
    for scheme in schemes {
        for &dp in spacings {
            labels.push(scheme.label.clone());
            let mut sets: Vec<String> = scheme.overrides.clone();
            sets.push(format!("sph.particle_spacing={dp}"));
            let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
            plans.push(RunPlan {
                label: format!("{} d_p={dp}", scheme.label),
                case: case.with_overrides(&refs)?,
                start_scale,
                average_from,
                t_end,
                threads,
                out_dir: Some(out_dir.join(format!("{}-{}", scheme.label, dp * 1000.0))),
            });
        }
    }
    // finest spacing first: the runs differ in cost by ~8x per halving
    let mut order: Vec<usize> = (0..plans.len()).collect();
    order.sort_by(|&a, &b| {
        plans[a]
            .case
            .sph
            .particle_spacing
            .total_cmp(&plans[b].case.sph.particle_spacing)
    });
    let runs = run_plans(&plans, &order, &reference, threads, progress)?;
    let rows = runs
        .into_iter()
        .zip(labels)
        .map(|(r, scheme)| ConvergeRow {
            scheme,
            dp: r.case.sph.particle_spacing,
            wall_seconds: r.output.stats.wall_seconds,
            steps: r.output.stats.total_steps,
            dt: r.output.stats.t / r.output.stats.total_steps.max(1) as f64,
            t_end: r.output.stats.t,
            metrics: r.metrics,
        })
        .collect();
    Ok(rows)
}

/// One closure of a [`sweep`].
#[derive(Debug, Clone, Serialize)]
pub struct SweepRow {
    /// Closure label.
    pub closure: String,
    /// 1-D q (m²/s).
    pub q: f64,
    /// 1-D U (m/s).
    pub u_mean: f64,
    /// 1-D surface velocity (m/s).
    pub u_surface: f64,
    /// E_u of the 1-D profile vs the mixing-length 1-D reference.
    pub e_u_1d: f64,
    /// 1-D solve time (s).
    pub seconds_1d: f64,
    /// SPH metrics against the mixing-length reference (with `--sph`).
    pub sph: Option<RunMetrics>,
    /// SPH wall time (s).
    pub seconds_sph: Option<f64>,
}

/// Closure benchmarking: mixing length, SPS with each C_s, laminar; 1-D
/// always, SPH optionally (`sph_runs`), all against the mixing-length 1-D
/// reference.
pub fn sweep(
    case: &Case,
    smagorinsky: &[f64],
    sph_runs: bool,
    start_scale: f64,
    threads: Option<usize>,
    progress: &mut Progress,
) -> Result<Vec<SweepRow>, HarnessError> {
    let ml = case.with_overrides(&["turbulence.model=mixing-length"])?;
    let reference = Reference::new(&ml, start_scale, ml.sph.t_end)?;
    let u1 = reference.interpolator()?;
    let (average_from, t_end) = timing(&ml, &reference);
    let mut closures: Vec<(String, Case)> = vec![("mixing length".into(), ml.clone())];
    for &cs in smagorinsky {
        closures.push((
            format!("SPS C_s = {cs}"),
            case.with_overrides(&[
                "turbulence.model=sps",
                &format!("turbulence.smagorinsky={cs}"),
            ])?,
        ));
    }
    closures.push((
        "laminar".into(),
        case.with_overrides(&["turbulence.model=laminar"])?,
    ));
    let mut rows = Vec::new();
    let mut plans = Vec::new();
    for (label, c) in closures {
        let t = Instant::now();
        let st = column::solve_steady(&c)?;
        let seconds_1d = t.elapsed().as_secs_f64();
        let p = &st.profile;
        let e = metric(
            "E_u (1-D)",
            metrics::e_u(&p.z, &p.u, &|z| u1.eval(z), c.surface_band()),
        )?;
        plans.push(RunPlan {
            label: label.clone(),
            case: c,
            start_scale,
            average_from,
            t_end,
            threads,
            out_dir: None,
        });
        rows.push(SweepRow {
            closure: label,
            q: st.summary.q,
            u_mean: st.summary.u_mean,
            u_surface: st.summary.u_surface,
            e_u_1d: e.value,
            seconds_1d,
            sph: None,
            seconds_sph: None,
        });
    }
    if sph_runs {
        let order: Vec<usize> = (0..plans.len()).collect();
        let runs = run_plans(&plans, &order, &reference, threads, progress)?;
        for (row, r) in rows.iter_mut().zip(runs) {
            row.seconds_sph = Some(r.output.stats.wall_seconds);
            row.sph = Some(r.metrics);
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn laminar() -> Case {
        let text = physics::BUNDLED_CASES
            .iter()
            .find(|(n, _)| *n == "laminar")
            .expect("bundled laminar case")
            .1;
        Case::from_toml(text, "laminar", &[]).unwrap()
    }

    /// Side-by-side runs give the same results, in plan order, as one after
    /// the other (the SPH result does not depend on the thread count).
    #[test]
    fn side_by_side_runs_equal_sequential_runs_in_plan_order() {
        let case = laminar();
        let reference = Reference::new(&case, 1.0, 0.0).unwrap();
        let plans: Vec<RunPlan> = ["0.0005", "0.001"]
            .iter()
            .map(|dp| RunPlan {
                label: format!("d_p {dp}"),
                case: case
                    .with_overrides(&[&format!("sph.particle_spacing={dp}")])
                    .unwrap(),
                start_scale: 1.0,
                average_from: 0.02,
                t_end: 0.04,
                threads: None,
                out_dir: None,
            })
            .collect();
        let one = run_plans(&plans, &[0, 1], &reference, Some(1), &mut |_, _| {}).unwrap();
        let two = run_plans(&plans, &[1, 0], &reference, Some(2), &mut |_, _| {}).unwrap();
        assert!(one[0].output.stats.total_steps > 10);
        for (a, b) in one.iter().zip(&two) {
            assert_eq!(a.label, b.label);
            assert_eq!(a.output.history, b.output.history);
            assert_eq!(a.output.profile.u, b.output.profile.u);
        }
        assert_eq!(two[0].case.sph.particle_spacing, 0.0005);
    }
}
