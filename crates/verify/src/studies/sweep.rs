//! The closure sweep (`roughbed sweep`): mixing length, SPS with each C_s
//! and laminar, in 1-D always and in SPH optionally, all measured against
//! the mixing-length 1-D reference; a report with one table and
//! `summary.json`.

use std::path::Path;
use std::time::Instant;

use physics::Case;
use serde::Serialize;

use crate::error::{metric, write, HarnessError};
use crate::measure::{Reference, RunMetrics, RunResult};
use crate::metrics;
use crate::plan::{PlannedRun, ReferenceSpec, Study, StudyPlan};
use crate::report::{markdown_table, Report};
use crate::schedule::{run_plans, timing, Progress};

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
    /// The same over the whole water column 0 < z < H.
    pub e_u_1d_column: f64,
    /// 1-D solve time (s).
    pub seconds_1d: f64,
    /// SPH metrics against the mixing-length reference (with `--sph`).
    pub sph: Option<RunMetrics>,
    /// SPH wall time (s).
    pub seconds_sph: Option<f64>,
}

/// The plan of [`sweep`]: the closures — mixing length, SPS with each C_s,
/// laminar — each an SPH run with `sph_runs`, all measured against the
/// mixing-length 1-D reference (returned with the plan).
pub fn plan(
    case: &Case,
    smagorinsky: &[f64],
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
    let runs: Vec<PlannedRun> = if sph_runs {
        closures
            .iter()
            .map(|(label, c)| PlannedRun {
                label: label.clone(),
                case: c.clone(),
                start_scale,
                average_from,
                t_end,
                out_dir: None,
            })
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
/// takes milliseconds) against the mixing-length reference, with the
/// metrics of its SPH run in `runs` (one per closure, in order) with `sph_runs`.
pub fn rows(
    closures: &[(String, Case)],
    sph_runs: bool,
    reference: &Reference,
    runs: &[RunResult],
) -> Result<Vec<SweepRow>, HarnessError> {
    if sph_runs && runs.len() != closures.len() {
        return Err(HarnessError::NoRuns("sweep"));
    }
    let u1 = reference.interpolator()?;
    let mut rows = Vec::new();
    for (k, (label, c)) in closures.iter().enumerate() {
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
        let run = runs.get(k).filter(|_| sph_runs);
        rows.push(SweepRow {
            closure: label.clone(),
            q: st.summary.q,
            u_mean: st.summary.u_mean,
            u_surface: st.summary.u_surface,
            e_u_1d: e.value,
            e_u_1d_column: col.e_u.value,
            seconds_1d,
            sph: run.map(|r| r.metrics.clone()),
            seconds_sph: run.map(|r| r.output.stats.wall_seconds),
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

fn num(v: Option<f64>, p: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.p$}"),
        _ => "-".into(),
    }
}

/// Closure benchmarking with its report: writes report.md and
/// summary.json into `out_dir`. The study is [`plan`] → [`run_plans`] →
/// [`collect`], the path `roughbed plan sweep` takes through separate
/// processes ([`crate::plan`]).
pub fn sweep(
    case: &Case,
    smagorinsky: &[f64],
    sph_runs: bool,
    start_scale: f64,
    out_dir: &Path,
    threads: Option<usize>,
    progress: &mut Progress,
) -> Result<SweepOutcome, HarnessError> {
    let (plan, reference) = plan(case, smagorinsky, sph_runs, start_scale)?;
    let Study::Sweep { closures, .. } = &plan.study else {
        unreachable!("plan() makes a sweep plan")
    };
    let runs = run_plans(
        &plan.run_plans(out_dir, threads),
        &plan.order,
        &reference,
        threads,
        progress,
    )?;
    collect(case, closures, sph_runs, out_dir, &reference, &runs)
}

/// The report of [`sweep`] from its runs (one per closure with
/// `sph_runs`): writes report.md and summary.json into `out_dir`.
pub fn collect(
    case: &Case,
    closures: &[(String, Case)],
    sph_runs: bool,
    out_dir: &Path,
    reference: &Reference,
    runs: &[RunResult],
) -> Result<SweepOutcome, HarnessError> {
    let rows = rows(closures, sph_runs, reference, runs)?;
    let headers = vec![
        "closure",
        "q (m²/s)",
        "U (m/s)",
        "u_surface (m/s)",
        "E_u 1-D",
        "E_u 1-D whole column",
        "1-D time (ms)",
        "E_u SPH",
        "E_u SPH whole column",
        "E_u SPH vs own-closure 1-D transient",
        "largest |dev| SPH (at z)",
        "q_SPH/q_1d(ML)",
        "SPH steady",
        "SPH time (s)",
    ];
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.closure.clone(),
                format!("{:.5}", r.q),
                format!("{:.4}", r.u_mean),
                format!("{:.4}", r.u_surface),
                format!("{:.4}", r.e_u_1d),
                format!("{:.4}", r.e_u_1d_column),
                format!("{:.3}", 1e3 * r.seconds_1d),
                num(r.sph.as_ref().map(|m| m.e_u), 4),
                num(r.sph.as_ref().map(|m| m.e_u_column), 4),
                num(r.sph.as_ref().map(|m| m.e_u_closure), 4),
                r.sph.as_ref().map_or("-".into(), super::largest_deviation),
                num(r.sph.as_ref().map(|m| m.q_ratio), 4),
                r.sph.as_ref().map_or("-".into(), |m| {
                    if m.steady {
                        "yes".into()
                    } else {
                        "no".into()
                    }
                }),
                num(r.seconds_sph, 1),
            ]
        })
        .collect();
    let mut report = Report::new(format!("roughbed sweep — {}", case.name));
    report.table("Closures", &headers, &table);
    let md = out_dir.join("report.md");
    report.write(&md).map_err(|e| HarnessError::Io {
        path: md.display().to_string(),
        message: e.to_string(),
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
