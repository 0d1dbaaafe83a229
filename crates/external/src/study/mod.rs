//! The external verification (docs/usage.md §3.3): another code's snapshots
//! through roughbed's bins, time averages, drift windows and steadiness
//! test, measured by `verify::measure` against the case's 1-D reference
//! and gated by `verify::targets`, with the report, summary.json, the
//! run's CSV files and the figures in one directory.
//!
//! The snapshots are checked against the case first ([`crate::checks`]):
//! a bed, surface, length, spacing or unit that does not fit is an error
//! or a warning that names it, and a run of another depth fails a gate.

use std::path::PathBuf;

use physics::{Case, TurbulenceModel};
use sph::averaging::{BinAccumulator, Sample, WindowAccumulator};
use sph::{HistoryRow, PlaneFlux, RunOutput, RunStats};
use verify::error::HarnessError;
use verify::measure::{measure, sample_heights, Reference, RunResult};
use verify::report::Report;

use crate::checks::{self, Findings, Geometry};
use crate::frames::{Fluid, Frame, Layout, LayoutError, Units};
use crate::readers::{open, Format};
use crate::snapshot::ReadError;

mod files;
mod report;

pub use files::profile_csv;
use files::write_files;
use report::build_report;
pub use report::checks_of;

/// Options of [`verify_external`].
#[derive(Debug, Clone)]
pub struct ExternalOptions {
    /// The snapshots: a `.pvd`, a directory, a file.
    pub path: PathBuf,
    /// Their format.
    pub format: Format,
    /// Start of the time averaging (s); default the case's `sph.average_from`.
    pub average_from: Option<f64>,
    /// Which particles are fluid.
    pub fluid: Fluid,
    /// The length unit of the snapshots.
    pub units: Units,
    /// The run's start as a multiple of the steady 1-D profile, when known:
    /// the reference is then the 1-D transient from it over the same
    /// window; unknown, the steady state.
    pub start_scale: Option<f64>,
    /// Output directory.
    pub out_dir: PathBuf,
}

/// Why an external verification could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ExternalError {
    /// A snapshot file could not be read (bad input).
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The snapshots do not fit together or the case (bad input).
    #[error(transparent)]
    Layout(#[from] LayoutError),
    /// The snapshots cannot be verified against the case (bad input):
    /// the message names the cause.
    #[error("{0}")]
    Inconsistent(String),
    /// The reference, a metric or an output failed.
    #[error(transparent)]
    Harness(#[from] HarnessError),
}

impl ExternalError {
    /// Bad or inconsistent input (exit status 2), as opposed to a failure
    /// of the harness.
    pub fn is_input(&self) -> bool {
        !matches!(self, ExternalError::Harness(HarnessError::Io { .. }))
    }
}

/// The outcome of [`verify_external`].
#[derive(Debug, Clone)]
pub struct ExternalOutcome {
    /// The report (written to `out_dir/report.md`).
    pub report: Report,
    /// The external run as a roughbed run result (its profile, windows,
    /// history and metrics).
    pub run: RunResult,
    /// The 1-D reference.
    pub reference: Reference,
    /// The case as verified (averaging window set from the snapshots).
    pub case: Case,
    /// Warnings found on the way (also in the report).
    pub warnings: Vec<String>,
    /// Snapshots read, and of them in the averaging window.
    pub snapshots: (usize, usize),
}

impl ExternalOutcome {
    /// One line per failed gate.
    pub fn reasons(&self) -> Vec<String> {
        self.report.reasons()
    }
}

/// The closure's name as the reports use it.
pub use verify::report::closure_label as closure_name;

/// Read every snapshot into a frame, in time order.
fn read_frames(opts: &ExternalOptions) -> Result<(Vec<Frame>, Layout, Vec<String>), ExternalError> {
    let series = open(&opts.path, opts.format)?;
    if series.entries.is_empty() {
        return Err(ExternalError::Inconsistent(format!(
            "{}: no snapshots found",
            opts.path.display()
        )));
    }
    let mut layout: Option<Layout> = None;
    let mut frames = Vec::with_capacity(series.entries.len());
    for (i, e) in series.entries.iter().enumerate() {
        let s = series.load(i)?;
        let l = match &layout {
            Some(l) => l,
            None => layout.insert(Layout::detect(&s, opts.units, opts.fluid.clone())?),
        };
        frames.push(l.frame(&s, e.time)?);
    }
    frames.sort_by(|a, b| a.t.total_cmp(&b.t));
    for w in frames.windows(2) {
        if w[0].t == w[1].t {
            return Err(ExternalError::Inconsistent(format!(
                "two snapshots at t = {} s: {} and {}",
                w[0].t,
                w[0].source.display(),
                w[1].source.display()
            )));
        }
    }
    let layout = layout.expect("at least one entry");
    let mut notes = series.notes.clone();
    notes.push(format!(
        "{} snapshots, {} format, vertical axis {}, unit {}, fluid: {}",
        frames.len(),
        format_name(series.format),
        ["x", "y", "z"][layout.vertical],
        layout.units.name(),
        layout.fluid_rule
    ));
    Ok((frames, layout, notes))
}

/// The format's name for reports.
pub fn format_name(f: Format) -> &'static str {
    match f {
        Format::Auto => "auto",
        Format::Vtk => "VTK",
        Format::Csv => "CSV",
        Format::Sphysics2d => "SPHysics2D",
        Format::Pysph => "PySPH",
    }
}

/// Area per particle (m² per unit width) for the discharge: m/ρ where the
/// snapshots carry mass and density and their median is within a factor 2
/// of d_p² (a 2-D mass); d_p² otherwise (the lattice area).
fn particle_area(f: &Frame, dp: f64) -> (Vec<f64>, bool) {
    if let (Some(m), Some(r)) = (&f.mass, &f.rho) {
        let mut a: Vec<f64> = m.iter().zip(r).map(|(m, r)| m / r).collect();
        let mut sorted = a.clone();
        sorted.sort_by(f64::total_cmp);
        let med = sorted[sorted.len() / 2];
        if med.is_finite() && med > 0.5 * dp * dp && med < 2.0 * dp * dp {
            for x in &mut a {
                if !x.is_finite() {
                    *x = dp * dp;
                }
            }
            return (a, true);
        }
    }
    (vec![dp * dp; f.x.len()], false)
}

/// Verify another code's snapshots against `case` (docs/usage.md §3.3).
pub fn verify_external(
    case: &Case,
    opts: &ExternalOptions,
) -> Result<ExternalOutcome, ExternalError> {
    let (frames, layout, mut notes) = read_frames(opts)?;
    let t_last = frames.last().expect("frames").t;
    let average_from = opts.average_from.unwrap_or(case.sph.average_from);
    if !(average_from.is_finite() && average_from >= 0.0) {
        return Err(ExternalError::Inconsistent(format!(
            "--average-from {average_from}: must be a time ≥ 0 s"
        )));
    }
    let in_window: Vec<&Frame> = frames
        .iter()
        .filter(|f| f.t + 1e-12 >= average_from)
        .collect();
    if in_window.len() < 3 {
        return Err(ExternalError::Inconsistent(format!(
            "{} snapshot(s) at or after the averaging start {average_from} s (the series runs \
             {} s .. {t_last} s): at least 3 are needed for the average and the steadiness \
             trend; pass --average-from T within the series",
            in_window.len(),
            frames[0].t
        )));
    }
    // the case as this run was made: its window and end
    let case = case
        .with_overrides(&[
            &format!("sph.average_from={average_from:?}"),
            &format!("sph.t_end={t_last:?}"),
        ])
        .map_err(HarnessError::from)?;
    let dp = case.sph.particle_spacing;

    // the snapshots against the case, before any comparison
    let geometry = Geometry::measure(&in_window, &case);
    let mut findings: Findings = checks::check(&case, &geometry, layout.units, in_window.len());
    if let Some(e) = findings.errors.first() {
        return Err(ExternalError::Inconsistent(e.clone()));
    }

    // the same accumulators as `sph::run`
    let mut bins = BinAccumulator::new(case.bed.level, case.flow.depth, dp);
    let window = ((t_last - average_from) / 4.0).max(f64::MIN_POSITIVE);
    let mut windows = WindowAccumulator::new(average_from, window);
    let laminar = case.turbulence.model == TurbulenceModel::Laminar;
    let mut history = Vec::with_capacity(frames.len());
    let mut mass_area = true;
    for f in &frames {
        let (area, from_mass) = particle_area(f, dp);
        mass_area &= from_mass;
        let length = case.sph.length;
        let rho0 = case.flow.density;
        let rho_of = |a: usize| f.rho.as_ref().map_or(rho0, |r| r[a]);
        let n = f.x.len();
        history.push(HistoryRow {
            t: f.t,
            q: (0..n).map(|a| f.u[a] * area[a]).sum::<f64>() / length,
            kinetic_energy: (0..n)
                .map(|a| 0.5 * rho_of(a) * area[a] * (f.u[a] * f.u[a] + f.w[a] * f.w[a]))
                .sum::<f64>()
                / length,
            u_max: (0..n).map(|a| f.u[a].hypot(f.w[a])).fold(0.0, f64::max),
            density_spread: f64::NAN,
            dt: f64::NAN,
            z_mean: f.z.iter().sum::<f64>() / n as f64,
        });
        if f.t + 1e-12 < average_from {
            continue;
        }
        for a in 0..n {
            let s = Sample {
                u: f.u[a],
                w: f.w[a],
                rho: rho_of(a),
                p: f.p.as_ref().map_or(f64::NAN, |p| p[a]),
                // a laminar run has no modelled stress; other closures' is
                // not in the snapshots
                tau_model: if laminar { 0.0 } else { f64::NAN },
                tau_visc: f64::NAN,
                drag: f64::NAN,
                k: f64::NAN,
                eps: f64::NAN,
                nut: if laminar { 0.0 } else { f64::NAN },
            };
            bins.add(f.z[a], &s);
            windows.add(f.t, bins.bin(f.z[a]), bins.len(), s.u);
        }
        bins.time_samples += 1;
    }
    notes.push(if mass_area {
        "discharge q = Σ u m/ρ / L (the snapshots' mass and density)".into()
    } else {
        format!("discharge q = Σ u d_p² / L (d_p = {dp} m: the snapshots carry no 2-D mass)")
    });
    let mut profile = bins.profile();
    viscous_stress(&mut profile, &case);
    findings.sampling(&case, &profile, in_window.len());
    let (trend, q_mean) = sph::trend(&history, average_from);
    let output = RunOutput {
        profile,
        plane_flux: PlaneFlux::default(),
        windows: windows.profiles(),
        trend,
        steady: trend.abs() < case.verify.steadiness,
        q_mean,
        stats: RunStats {
            steps: frames.len() as u64,
            total_steps: frames.len() as u64,
            wall_seconds: f64::NAN,
            fluid_particles: frames[0].x.len(),
            wall_particles: 0,
            particle_steps_per_second: f64::NAN,
            dt_limit: sph::DtLimit::Cfl,
            dt: f64::NAN,
            t: t_last,
        },
        history,
        interrupted: false,
    };

    // the reference: the case's own closure, from the run's start if known
    let start = opts.start_scale.unwrap_or(1.0);
    let reference = Reference::new(&case, start, t_last)?;
    let metrics = measure(&case, &reference, &output, average_from)?;
    if !metrics.steadiness_judged {
        findings.warn(format!(
            "the averaging window {average_from} s .. {t_last} s is too short to judge \
             steadiness (at least half the 1-D relaxation time, {:.2} s, and 10 snapshots)",
            0.5 * column::relaxation_time(&case, &reference.steady.summary)
        ));
    } else if !metrics.steady {
        findings.warn(format!(
            "the flow is not steady over the window: discharge trend {:+.2} % (the gate is \
             ±{} %); average later or run longer",
            100.0 * metrics.trend,
            100.0 * case.verify.steadiness
        ));
    }
    let label = format!(
        "{} ({})",
        closure_name(case.turbulence.model),
        opts.path.display()
    );
    let run = RunResult {
        label: label.clone(),
        case: case.clone(),
        start_scale: start,
        average_from,
        output,
        metrics,
    };
    let report = build_report(
        &case,
        opts,
        &reference,
        &run,
        &geometry,
        &findings,
        &notes,
        in_window.len(),
    )?;
    write_files(&opts.out_dir, &case, &reference, &run, &report, &findings)?;
    Ok(ExternalOutcome {
        report,
        run,
        reference,
        case,
        warnings: findings.warnings,
        snapshots: (frames.len(), in_window.len()),
    })
}

/// ρ0 ν0 ∂⟨u⟩/∂z per bin from the bin means (central differences at the
/// mean sample heights, the no-slip bed u(z_b) = 0 below the first bin,
/// one-sided at the top), and the total stress with it where the modelled
/// stress is known (laminar: zero).
fn viscous_stress(p: &mut sph::BinProfile, case: &Case) {
    let zs = sample_heights(p);
    let n = zs.len();
    let mu = case.flow.density * case.flow.viscosity;
    for k in 0..n {
        let (za, ua, zb, ub) = if k == 0 {
            (
                case.bed.level,
                0.0,
                zs.get(1).copied().unwrap_or(zs[0]),
                p.u.get(1).copied().unwrap_or(p.u[0]),
            )
        } else if k + 1 == n {
            (zs[k - 1], p.u[k - 1], zs[k], p.u[k])
        } else {
            (zs[k - 1], p.u[k - 1], zs[k + 1], p.u[k + 1])
        };
        let g = (ub - ua) / (zb - za);
        p.tau_visc[k] = if g.is_finite() { mu * g } else { f64::NAN };
        p.tau_total[k] = p.tau_model[k] + p.tau_visc[k] + p.tau_reynolds[k];
    }
}
