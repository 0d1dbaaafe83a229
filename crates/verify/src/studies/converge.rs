//! The refinement study (`roughbed converge`, docs/validation.md §3): every
//! scheme at every spacing from the same start and window; a report with
//! the error table, the observed orders, the gate (the default scheme's
//! errors decrease) and the targets of [`crate::targets`], the figure of
//! E_u and E_τ against d_p, and `summary.json`.

use std::path::Path;

use physics::Case;
use plot::Series;
use serde::Serialize;

use crate::error::{write, HarnessError};
use crate::figures::{convergence_svg, save_svg, ConvergencePlot};
use crate::measure::{Reference, RunMetrics, RunResult};
use crate::metrics;
use crate::plan::{ReferenceSpec, Study, StudyPlan};
use crate::report::{markdown_table, Check, Report};
use crate::run::{Progress, Run, Window};
use crate::schemes::Scheme;
use crate::targets::{converge_checks, CostRow};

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

/// Outcome of [`converge`]: the rows, the report (written to
/// `out_dir/report.md`) and the error table the command prints.
#[derive(Debug, Clone)]
pub struct ConvergeOutcome {
    /// One row per scheme and spacing, schemes in the given order, spacings
    /// coarsest first.
    pub rows: Vec<ConvergeRow>,
    /// The report.
    pub report: Report,
    /// Column headers of the error table.
    pub headers: Vec<&'static str>,
    /// Cells of the error table.
    pub table: Vec<Vec<String>>,
}

impl ConvergeOutcome {
    /// The error table as Markdown.
    pub fn table_markdown(&self) -> String {
        markdown_table(&self.headers, &self.table)
    }

    /// One line per failed gate.
    pub fn reasons(&self) -> Vec<String> {
        self.report.reasons()
    }
}

/// Refinement study: run every scheme at every spacing, write report.md,
/// summary.json and convergence.svg into `out_dir` (and one directory of
/// run files per row). The study is [`plan`] → [`crate::schedule::run_all`] →
/// [`collect`], the path `roughbed plan converge` takes through separate
/// processes ([`crate::plan`]).
pub fn converge(
    case: &Case,
    spacings: &[f64],
    schemes: &[Scheme],
    start_scale: f64,
    out_dir: &Path,
    threads: Option<usize>,
    progress: &mut Progress,
) -> Result<ConvergeOutcome, HarnessError> {
    let (plan, reference) = plan(case, spacings, schemes, start_scale)?;
    let runs = plan.run_here(&reference, out_dir, threads, progress)?;
    let labels: Vec<String> = schemes.iter().map(|s| s.label.clone()).collect();
    collect(case, spacings, &labels, start_scale, out_dir, &runs)
}

/// The plan of [`converge`]: every scheme at every spacing (scheme by
/// scheme), the finest spacing first in the execution order, and the 1-D
/// reference it was planned with.
pub fn plan(
    case: &Case,
    spacings: &[f64],
    schemes: &[Scheme],
    start_scale: f64,
) -> Result<(StudyPlan, Reference), HarnessError> {
    let spec = ReferenceSpec {
        case: case.clone(),
        start_scale,
        t_min: case.sph.t_end,
    };
    let reference = spec.solve()?;
    let window = Window::after_relaxation(case, &reference);
    let mut runs = Vec::new();
    for scheme in schemes {
        for &dp in spacings {
            let mut sets: Vec<String> = scheme.overrides.clone();
            sets.push(format!("sph.particle_spacing={dp}"));
            let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
            runs.push(Run::of_study(
                format!("{} d_p={dp}", scheme.label),
                &case.with_overrides(&refs)?,
                start_scale,
                window,
                Some(&format!("{}-{}", scheme.label, dp * 1000.0)),
            ));
        }
    }
    // finest spacing first: the runs differ in cost by ~8x per halving
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.sort_by(|&a, &b| {
        runs[a]
            .case
            .sph
            .particle_spacing
            .total_cmp(&runs[b].case.sph.particle_spacing)
    });
    let study = Study::Converge {
        case: case.clone(),
        spacings: spacings.to_vec(),
        schemes: schemes.iter().map(|s| s.label.clone()).collect(),
        start_scale,
    };
    Ok((StudyPlan::new(study, spec, runs, order), reference))
}

/// The rows of a refinement study from its runs in plan order (scheme by
/// scheme, `spacings` within each).
pub fn rows(
    spacings: &[f64],
    schemes: &[String],
    runs: &[RunResult],
) -> Result<Vec<ConvergeRow>, HarnessError> {
    if runs.len() != spacings.len() * schemes.len() || runs.is_empty() {
        return Err(HarnessError::NoRuns("converge"));
    }
    Ok(runs
        .iter()
        .enumerate()
        .map(|(i, r)| ConvergeRow {
            scheme: schemes[i / spacings.len()].clone(),
            dp: r.case.sph.particle_spacing,
            wall_seconds: r.output.stats.wall_seconds,
            steps: r.output.stats.total_steps,
            dt: r.output.stats.t / r.output.stats.total_steps.max(1) as f64,
            t_end: r.output.stats.t,
            metrics: r.metrics.clone(),
        })
        .collect())
}

/// The report of [`converge`] from its runs in plan order: writes
/// report.md, summary.json and convergence.svg into `out_dir`.
pub fn collect(
    case: &Case,
    spacings: &[f64],
    schemes: &[String],
    start_scale: f64,
    out_dir: &Path,
    runs: &[RunResult],
) -> Result<ConvergeOutcome, HarnessError> {
    let rows = rows(spacings, schemes, runs)?;
    let mut report = Report::new(format!("roughbed converge — {}", case.name));
    report.setting("start", format!("{start_scale} × steady 1-D profile"));
    let headers = vec![
        "scheme",
        "d_p (m)",
        "E_u",
        "E_u whole column",
        "largest |dev| (at z)",
        "top-bin dev (at z)",
        "E_u vs transient",
        "E_u vs own-closure transient",
        "E_τ plane total",
        "E_τ model",
        "q/q_1d",
        "trend",
        "pressure share (mid)",
        "ν_num (mid) m²/s",
        "steps",
        "t_end s",
        "µs/step",
        "wall s per physical s",
        "wall s",
    ];
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let m = &r.metrics;
            vec![
                r.scheme.clone(),
                format!("{}", r.dp),
                format!("{:.4}", m.e_u),
                format!("{:.4}", m.e_u_column),
                super::largest_deviation(m),
                super::top_bin_deviation(m),
                format!("{:.4}", m.e_u_transient),
                format!("{:.4}", m.e_u_closure),
                format!("{:.4}", m.e_tau_total),
                format!("{:.4}", m.e_tau_model),
                format!("{:.4}", m.q_ratio),
                format!("{:.2e}", m.trend),
                format!("{:.3}", m.pressure_share_mid),
                format!("{:.2e}", m.nu_numerical_mid),
                r.steps.to_string(),
                format!("{:.1}", r.t_end),
                format!("{:.0}", 1e6 * r.wall_seconds / r.steps.max(1) as f64),
                format!("{:.1}", r.wall_seconds / r.t_end),
                format!("{:.1}", r.wall_seconds),
            ]
        })
        .collect();
    report.table("Errors under refinement", &headers, &table);
    let cost_rows: Vec<CostRow> = rows
        .iter()
        .map(|r| CostRow {
            scheme: &r.scheme,
            dp: r.dp,
            metrics: &r.metrics,
            cost: r.wall_seconds / r.t_end,
        })
        .collect();
    for c in converge_checks(&cost_rows) {
        report.check(c);
    }
    let mut series = Vec::new();
    for label in schemes {
        let mine: Vec<_> = rows.iter().filter(|r| &r.scheme == label).collect();
        let dp: Vec<f64> = mine.iter().map(|r| r.dp).collect();
        let eu: Vec<f64> = mine.iter().map(|r| r.metrics.e_u).collect();
        let et: Vec<f64> = mine.iter().map(|r| r.metrics.e_tau_total).collect();
        if dp.len() >= 2 {
            for (what, e) in [("E_u", &eu), ("E_τ", &et)] {
                let order = metrics::observed_order(&dp, e)
                    .map(|o| o.order)
                    .unwrap_or(f64::NAN);
                report.metric(
                    format!("observed order of {what} ({})", label),
                    format!("{order:.2}"),
                );
                let check = Check::condition(
                    format!("{what} decreases under refinement ({})", label),
                    metrics::decreasing(e),
                    format!(
                        "{:?}",
                        e.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>()
                    ),
                );
                // the gate: only the case's own (default) scheme must
                // converge; the others (the paper's plain form above all)
                // are reported as targets (docs/validation.md §3)
                report.check(if label == "default" {
                    check
                } else {
                    check.target()
                });
            }
        }
        series.push(Series::line(format!("E_u {}", label), dp.clone(), eu));
        series.push(Series::line(format!("E_τ {}", label), dp, et));
    }
    let svg = convergence_svg(&ConvergencePlot {
        title: format!("{}: SPH error vs particle spacing", case.name),
        series,
        reference_slopes: vec![1.0, 2.0],
    })?;
    save_svg(&out_dir.join("convergence.svg"), &svg)?;
    report.image("E_u and E_τ vs d_p", "convergence.svg");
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
    Ok(ConvergeOutcome {
        rows,
        report,
        headers,
        table,
    })
}
