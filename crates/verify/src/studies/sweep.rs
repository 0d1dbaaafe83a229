//! The closure sweep (`roughbed sweep`): the closure benchmark table of
//! docs/validation.md — mixing length with the case's z_m and variants,
//! SPS with each C_s, laminar and k-ε, in 1-D always and in SPH optionally,
//! the 1-D design outputs against the mixing-length 1-D
//! reference; a report with one table and one figure, and `summary.json`.

use std::path::Path;
use std::time::Instant;

use physics::Case;
use plot::num::fmt_num;
use plot::{Series, Style};
use serde::Serialize;

use crate::error::{metric, write, HarnessError};
use crate::figures::{save_svg, velocity_ratio_svg, Levels, ProfileFigure};
use crate::measure::{Reference, RunMetrics, RunResult};
use crate::metrics;
use crate::plan::{ReferenceSpec, Study, StudyPlan};
use crate::report::{markdown_table, Report};
use crate::run::{Progress, Run, Window};

/// Shift of the default mixing-length variants from the case's z_m (m):
/// `roughbed sweep` without `--zero-references` adds z_m ± 2 mm
/// (docs/usage.md §1.5).
pub const ZERO_REFERENCE_SHIFT: f64 = 0.002;

/// The closure parameters of a [`sweep`]: mixing-length zero references
/// besides the case's and Smagorinsky constants.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameters {
    /// z_m (m) of the mixing-length variants (the case's z_m is always the
    /// first row, the reference).
    pub zero_references: Vec<f64>,
    /// C_s of the SPS rows.
    pub smagorinsky: Vec<f64>,
}

/// The mixing-length case of `case` with zero reference `zm` (m): an
/// error naming the key where z_m is not valid for the case's bed.
pub fn mixing_length_with(case: &Case, zm: f64) -> Result<Case, physics::CaseError> {
    case.with_overrides(&[
        "turbulence.model=mixing-length",
        &format!("turbulence.zero_reference={zm}"),
    ])
}

/// The default mixing-length variants: the case's z_m ± [`ZERO_REFERENCE_SHIFT`],
/// each kept where it is a valid z_m for the case (inside the bed and
/// below the drag-zone top, docs/usage.md §1.1).
pub fn default_zero_references(case: &Case) -> Vec<f64> {
    let zm = case.turbulence.zero_reference;
    [zm - ZERO_REFERENCE_SHIFT, zm + ZERO_REFERENCE_SHIFT]
        .into_iter()
        // to the nanometre, so that -0.0035 - 0.002 reads -0.0055
        .map(|z| (z * 1e9).round() / 1e9)
        .filter(|&z| mixing_length_with(case, z).is_ok())
        .collect()
}

/// Relative departure of a 1-D design output from the mixing-length
/// reference row: x / x_ref − 1 (-).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Departures {
    /// Of q.
    pub q: f64,
    /// Of U.
    pub u_mean: f64,
    /// Of the Darcy friction factor f.
    pub f: f64,
    /// Of Manning's n.
    pub manning: f64,
    /// Of u(H).
    pub u_surface: f64,
}

/// x / reference − 1.
pub fn departure(x: f64, reference: f64) -> f64 {
    x / reference - 1.0
}

impl Departures {
    /// The departures of `s` from `reference` (column summaries).
    pub fn of(s: &column::Summary, reference: &column::Summary) -> Departures {
        Departures {
            q: departure(s.q, reference.q),
            u_mean: departure(s.u_mean, reference.u_mean),
            f: departure(s.f, reference.f),
            manning: departure(s.manning, reference.manning),
            u_surface: departure(s.u_surface, reference.u_surface),
        }
    }
}

/// One closure of a [`sweep`]: a row of the closure benchmark table
/// (docs/validation.md, "Closure benchmark").
#[derive(Debug, Clone, Serialize)]
pub struct SweepRow {
    /// Closure label.
    pub closure: String,
    /// The closure (`turbulence.model`).
    pub model: physics::TurbulenceModel,
    /// z_m (m) of a mixing-length row, C_s of an SPS row, else None.
    pub parameter: Option<f64>,
    /// 1-D q (m²/s).
    pub q: f64,
    /// 1-D U (m/s).
    pub u_mean: f64,
    /// 1-D Darcy friction factor f = 8 (u*_datum / U)² (-).
    pub f: f64,
    /// 1-D Manning n (s/m^⅓).
    pub manning: f64,
    /// 1-D surface velocity (m/s).
    pub u_surface: f64,
    /// The 1-D outputs relative to the mixing-length reference row (the
    /// first row, the case's z_m).
    pub departure: Departures,
    /// E_u of the 1-D profile vs the mixing-length 1-D reference.
    pub e_u_1d: f64,
    /// The same over the whole water column 0 < z < H.
    pub e_u_1d_column: f64,
    /// 1-D solve time (s).
    pub seconds_1d: f64,
    /// SPH metrics (with `--sph`): `e_u` against the
    /// mixing-length reference, `e_u_closure` against the 1-D transient of
    /// the row's own closure.
    pub sph: Option<RunMetrics>,
    /// SPH wall time (s).
    pub seconds_sph: Option<f64>,
    /// SPH wall seconds per simulated second (-).
    pub cost_sph: Option<f64>,
    /// ν_num / ν_t at mid-depth: the numerical viscosity of the SPH run
    /// against the mixing-length 1-D eddy viscosity (`nu_numerical_mid /
    /// nu_t_mid` of the metrics, docs/validation.md §1) (-).
    pub nu_share: Option<f64>,
    /// Regime warnings of the 1-D solve (k-ε wall function).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// The 1-D profile (not in summary.json).
    #[serde(skip)]
    pub profile: column::Profile,
}

/// The plan of [`sweep`]: the closures — mixing length with the case's z_m
/// and with each of `parameters.zero_references`, SPS with each C_s,
/// laminar, k-ε — each an SPH run with `sph_runs`, all measured
/// against the mixing-length 1-D reference (returned with the plan).
pub fn plan(
    case: &Case,
    parameters: &Parameters,
    sph_runs: bool,
    start_scale: f64,
) -> Result<(StudyPlan, Reference), HarnessError> {
    let ml = case.with_overrides(&["turbulence.model=mixing-length"])?;
    let spec = ReferenceSpec {
        case: ml.clone(),
        start_scale,
        t_min: ml.sph.t_end,
    };
    let reference = spec.solve()?;
    let window = Window::after_relaxation(&ml, &reference);
    let ml_label = |zm: f64| format!("mixing length z_m = {} m", fmt_num(zm));
    let mut closures: Vec<(String, Case)> =
        vec![(ml_label(ml.turbulence.zero_reference), ml.clone())];
    for &zm in &parameters.zero_references {
        closures.push((ml_label(zm), mixing_length_with(case, zm)?));
    }
    for &cs in &parameters.smagorinsky {
        closures.push((
            format!("SPS C_s = {cs}"),
            case.with_overrides(&[
                "turbulence.model=sps",
                &format!("turbulence.smagorinsky={cs}"),
            ])?,
        ));
    }
    for (label, model) in [("laminar", "laminar"), ("k-ε", "k-epsilon")] {
        closures.push((
            label.into(),
            case.with_overrides(&[&format!("turbulence.model={model}")])?,
        ));
    }
    let runs: Vec<Run> = if sph_runs {
        closures
            .iter()
            .map(|(label, c)| Run::of_study(label.clone(), c, start_scale, window, None))
            .collect()
    } else {
        Vec::new()
    };
    let order = (0..runs.len()).collect();
    let study = Study::Sweep {
        case: case.clone(),
        closures,
        sph: sph_runs,
        start_scale,
    };
    Ok((StudyPlan::new(study, spec, runs, order), reference))
}

/// The rows of the closure sweep: the 1-D solve of each closure (here, it
/// takes milliseconds) against the mixing-length reference, the departures
/// from the first row (the mixing length with the case's z_m), with the
/// metrics of its SPH run in `runs` (one per closure SPH solves, in order)
/// with `sph_runs`.
pub fn rows(
    closures: &[(String, Case)],
    sph_runs: bool,
    reference: &Reference,
    runs: &[RunResult],
) -> Result<Vec<SweepRow>, HarnessError> {
    let u1 = reference.interpolator()?;
    let mut rows: Vec<SweepRow> = Vec::new();
    let mut ml_summary: Option<column::Summary> = None;
    for (label, c) in closures {
        let t = Instant::now();
        let st = column::solve_steady(c)?;
        let seconds_1d = t.elapsed().as_secs_f64();
        let p = &st.profile;
        let e = metric(
            "E_u (1-D)",
            metrics::e_u(&p.z, &p.u, &|z| u1.eval(z), c.surface_band()),
        )?;
        let col = metric(
            "E_u (1-D, whole column)",
            metrics::column_deviation(&p.z, &p.u, &|z| u1.eval(z), c.flow.depth),
        )?;
        let run = if sph_runs {
            Some(
                runs.iter()
                    .find(|r| &r.label == label)
                    .ok_or(HarnessError::NoRuns("sweep"))?,
            )
        } else {
            None
        };
        let ml = ml_summary.get_or_insert_with(|| st.summary.clone());
        let model = c.turbulence.model;
        rows.push(SweepRow {
            closure: label.clone(),
            model,
            parameter: match model {
                physics::TurbulenceModel::MixingLength => Some(c.turbulence.zero_reference),
                physics::TurbulenceModel::Sps => Some(c.turbulence.smagorinsky),
                _ => None,
            },
            q: st.summary.q,
            u_mean: st.summary.u_mean,
            f: st.summary.f,
            manning: st.summary.manning,
            u_surface: st.summary.u_surface,
            departure: Departures::of(&st.summary, ml),
            e_u_1d: e.value,
            e_u_1d_column: col.e_u.value,
            seconds_1d,
            sph: run.map(|r| r.metrics.clone()),
            seconds_sph: run.map(|r| r.output.stats.wall_seconds),
            cost_sph: run.map(|r| r.output.stats.wall_seconds / r.output.stats.t),
            nu_share: run.map(|r| r.metrics.nu_numerical_mid / r.metrics.nu_t_mid),
            warnings: column::keps::regime_warnings(c, &st),
            profile: st.profile,
        });
    }
    Ok(rows)
}

/// Outcome of [`sweep`]: the rows, the report (written to
/// `out_dir/report.md`) and the table the command prints.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    /// One row per closure.
    pub rows: Vec<SweepRow>,
    /// The report.
    pub report: Report,
    /// Column headers of the table.
    pub headers: Vec<&'static str>,
    /// Cells of the table.
    pub table: Vec<Vec<String>>,
}

impl SweepOutcome {
    /// The table as Markdown.
    pub fn table_markdown(&self) -> String {
        markdown_table(&self.headers, &self.table)
    }
}

/// An SPH cell: "-" without SPH runs.
fn sph_cell(row: &SweepRow, v: impl Fn(&SweepRow) -> Option<String>) -> String {
    v(row).unwrap_or_else(|| "-".into())
}

fn num(v: Option<f64>, p: usize) -> Option<String> {
    v.filter(|x| x.is_finite()).map(|x| format!("{x:.p$}"))
}

fn percent(d: f64) -> String {
    format!("{:+.1} %", 100.0 * d)
}

/// Columns of the closure benchmark table: the 1-D design outputs and
/// their departures from the mixing-length reference always, the SPH
/// verification, cost and numerical-viscosity share with `sph_runs`.
pub fn headers(sph_runs: bool) -> Vec<&'static str> {
    let mut h = vec![
        "closure",
        "q (m²/s)",
        "Δq",
        "U (m/s)",
        "ΔU",
        "f",
        "Δf",
        "n (s/m^⅓)",
        "Δn",
        "u_surface (m/s)",
        "Δu_surface",
        "E_u 1-D vs ML",
    ];
    if sph_runs {
        h.extend([
            "E_u SPH vs own 1-D",
            "E_u SPH vs ML 1-D",
            "SPH steady",
            "SPH wall s / phys s",
            "ν_num/ν_t mid",
        ]);
    }
    h
}

/// The cells of one row under [`headers`].
pub fn cells(r: &SweepRow, sph_runs: bool) -> Vec<String> {
    let d = &r.departure;
    let mut v = vec![
        r.closure.clone(),
        format!("{:.5}", r.q),
        percent(d.q),
        format!("{:.4}", r.u_mean),
        percent(d.u_mean),
        fmt_num(r.f),
        percent(d.f),
        fmt_num(r.manning),
        percent(d.manning),
        format!("{:.4}", r.u_surface),
        percent(d.u_surface),
        format!("{:.4}", r.e_u_1d),
    ];
    if sph_runs {
        v.extend([
            sph_cell(r, |r| num(r.sph.as_ref().map(|m| m.e_u_closure), 4)),
            sph_cell(r, |r| num(r.sph.as_ref().map(|m| m.e_u), 4)),
            sph_cell(r, |r| {
                r.sph.as_ref().map(|m| {
                    match (m.steadiness_judged, m.steady) {
                        (false, _) => "not judged",
                        (true, true) => "yes",
                        (true, false) => "no",
                    }
                    .to_string()
                })
            }),
            sph_cell(r, |r| num(r.cost_sph, 1)),
            sph_cell(r, |r| num(r.nu_share, 3)),
        ]);
    }
    v
}

/// The closure figure: the 1-D velocity profile of every row over its own
/// depth-mean velocity, u(z)/U, on one axis (the magnitudes are in the
/// table; SPH is not drawn). The mixing-length rows are lines, the
/// variants dashed.
pub fn profiles_figure(case: &Case, rows: &[SweepRow]) -> ProfileFigure {
    ProfileFigure {
        subtitle: case.name.clone(),
        reference: rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let s = Series::line(
                    format!("{} (U = {} m/s)", r.closure, fmt_num(r.u_mean)),
                    r.profile.u.iter().map(|u| u / r.u_mean).collect(),
                    r.profile.z.clone(),
                );
                if i > 0 && r.model == physics::TurbulenceModel::MixingLength {
                    s.with_style(Style::Dashed)
                } else {
                    s
                }
            })
            .collect(),
        sph: Vec::new(),
    }
}

/// Closure benchmarking with its report: writes report.md, summary.json
/// and the figure into `out_dir`. The study is [`plan`] → [`crate::schedule::run_all`] →
/// [`collect`], the path `roughbed plan sweep` takes through separate
/// processes ([`crate::plan`]).
pub fn sweep(
    case: &Case,
    parameters: &Parameters,
    sph_runs: bool,
    start_scale: f64,
    out_dir: &Path,
    threads: Option<usize>,
    progress: &mut Progress,
) -> Result<SweepOutcome, HarnessError> {
    let (plan, reference) = plan(case, parameters, sph_runs, start_scale)?;
    let Study::Sweep { closures, .. } = &plan.study else {
        unreachable!("plan() makes a sweep plan")
    };
    let runs = plan.run_here(&reference, out_dir, threads, progress)?;
    collect(case, closures, sph_runs, out_dir, &reference, &runs)
}

/// File of the closure figure in the sweep's directory.
pub const FIGURE: &str = "closure_profiles.svg";

/// The report of [`sweep`] from its runs (one per closure SPH solves with
/// `sph_runs`): writes report.md, summary.json and the figure into `out_dir`.
pub fn collect(
    case: &Case,
    closures: &[(String, Case)],
    sph_runs: bool,
    out_dir: &Path,
    reference: &Reference,
    runs: &[RunResult],
) -> Result<SweepOutcome, HarnessError> {
    let rows = rows(closures, sph_runs, reference, runs)?;
    let headers = headers(sph_runs);
    let table: Vec<Vec<String>> = rows.iter().map(|r| cells(r, sph_runs)).collect();
    let mut report = Report::new(format!("roughbed sweep — {}", case.name));
    report.table("Closure benchmark", &headers, &table);
    let mut notes = String::from(
        "Δx = x / x_ref − 1 against the first row, the mixing length with the case's z_m \
         (the 1-D reference). f is the Darcy friction factor 8 (u*_datum/U)², n Manning's n \
         (docs/usage.md §1.2). E_u 1-D vs ML: the row's 1-D profile against the reference, \
         0 < z < H − 2h.",
    );
    notes.push_str(&format!(
        " The SPS rows filter at Δ = d_p = {} m (docs/physics.md §2): their 1-D outputs \
         change with `sph.particle_spacing`.",
        fmt_num(case.sph.particle_spacing)
    ));
    if sph_runs {
        notes.push_str(
            " SPH columns: E_u against the 1-D transient of the row's own closure from the \
             same start over the same window (the verification), E_u against the \
             mixing-length 1-D steady profile (the modelling result), steadiness of the \
             discharge (\"not judged\" when the window is too short, docs/usage.md §2.1), \
             wall seconds per simulated second, and the numerical viscosity of the pressure \
             pairs over the mixing-length 1-D eddy viscosity at mid-depth \
             (docs/validation.md §1). The k-ε run starts from its own steady state \
             scaled (u s, k s², ε s³, docs/validation.md §8a). Every metric of each run is in summary.json.",
        );
    }
    for r in rows.iter().filter(|r| !r.warnings.is_empty()) {
        for w in &r.warnings {
            notes.push_str(&format!("\n\n- {}: {w}", r.closure));
        }
    }
    report.section("Notes", notes);
    // 1-D profiles only: no H − 2h line
    let levels = Levels {
        surface_layer: None,
        ..Levels::from_case(case)
    };
    let svg = velocity_ratio_svg(&profiles_figure(case, &rows), &levels)?;
    save_svg(&out_dir.join(FIGURE), &svg)?;
    report.image("1-D velocity profiles u(z)/U of every closure", FIGURE);
    let md = out_dir.join("report.md");
    report.write(&md).map_err(|source| HarnessError::Io {
        path: md.display().to_string(),
        source,
    })?;
    write(
        &out_dir.join("summary.json"),
        &serde_json::to_string_pretty(&serde_json::json!({
            "units": super::summary_units(),
            "rows": rows,
        }))
        .expect("serialisable"),
    )?;
    Ok(SweepOutcome {
        rows,
        report,
        headers,
        table,
    })
}
