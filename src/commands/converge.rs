//! `roughbed converge`: refinement study (docs/validation.md, docs/usage.md §3.1).

use std::path::PathBuf;

use verify::harness::{self, Scheme};
use verify::metrics;
use verify::plots::{self, ConvergencePlot, ConvergenceSeries};
use verify::report::{markdown_table, Check, Report};

use super::progress::SphBars;
use super::{out_dir, CaseArgs, InputError, ToleranceFailed, Verbosity};

#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  roughbed converge                                   # d_p = 4, 2, 1 mm, default scheme
  roughbed converge --spacings 0.004,0.002 --schemes default,paper
  roughbed converge --schemes default,paper,wendland-only=sph.shifting=0

A scheme is `default`, `paper` (the paper's plain form, default c0 and integrator),
`paper-c16` (the plain form with the paper's c0 = 16 m/s and the predictor-corrector),
`default-c16` (the default scheme with c0 = 16 m/s and the predictor-corrector), or
NAME=KEY=VALUE[;KEY=VALUE...] (case overrides); see docs/validation.md.
Exit status 4 when the errors of the default scheme do not decrease under refinement
(other schemes are reported, not gated).")]
pub struct Args {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Particle spacings (m), coarsest first.
    #[arg(long, value_delimiter = ',', default_values_t = vec![0.004, 0.002, 0.001])]
    pub spacings: Vec<f64>,
    /// Schemes to compare.
    #[arg(long, value_delimiter = ',', default_values_t = vec!["default".to_string()])]
    pub schemes: Vec<String>,
    /// Start scale of the SPH runs (× the steady 1-D profile).
    #[arg(long, default_value_t = 0.85, allow_negative_numbers = true)]
    pub start_scale: f64,
    /// Output directory (default out/converge-<case>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores), shared by the SPH runs, which go side by side
    /// (one per thread; results do not depend on it)
    #[arg(long)]
    pub threads: Option<usize>,
}

fn parse_scheme(s: &str) -> anyhow::Result<Scheme> {
    match s {
        "default" => Ok(Scheme::default_scheme()),
        "paper" => Ok(Scheme::paper()),
        "paper-c16" => Ok(Scheme::paper_c16()),
        "default-c16" => Ok(Scheme::default_c16()),
        _ => {
            let Some((name, sets)) = s.split_once('=') else {
                return Err(InputError(format!(
                    "--schemes: `{s}` is not `default`, `paper`, `paper-c16`, `default-c16` or NAME=KEY=VALUE[;KEY=VALUE]"
                ))
                .into());
            };
            Ok(Scheme {
                label: name.to_string(),
                overrides: sets.split(';').map(str::to_string).collect(),
            })
        }
    }
}

pub fn run(args: Args, v: Verbosity) -> anyhow::Result<()> {
    super::check_threads(args.threads)?;
    super::check_start_scale(args.start_scale)?;
    let case = args.case.load_for_sph()?;
    super::warn_sph_settings(&case, v);
    if args.spacings.is_empty() || args.spacings.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(
            InputError("--spacings: give positive spacings in m, e.g. 0.004,0.002".into()).into(),
        );
    }
    let schemes: Vec<Scheme> = args
        .schemes
        .iter()
        .map(|s| parse_scheme(s))
        .collect::<Result<_, _>>()?;
    for s in &schemes {
        let refs: Vec<&str> = s.overrides.iter().map(String::as_str).collect();
        case.with_overrides(&refs)?;
    }
    let dir = out_dir(args.out.as_deref(), "converge", &case)?;
    let mut bars = SphBars::new(v);
    let rows = harness::converge(
        &case,
        &args.spacings,
        &schemes,
        args.start_scale,
        &dir,
        args.threads,
        &mut |l, p| bars.update(l, p),
    )?;
    bars.finish();
    let mut report = Report::new(format!("roughbed converge — {}", case.name));
    report.setting(
        "start",
        format!("{} × steady 1-D profile", args.start_scale),
    );
    let headers = [
        "scheme",
        "d_p (m)",
        "E_u",
        "E_u vs transient",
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
                format!("{:.4}", m.e_u_transient),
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
    targets(&mut report, &rows);
    let mut series = Vec::new();
    for s in &schemes {
        let mine: Vec<_> = rows.iter().filter(|r| r.scheme == s.label).collect();
        let dp: Vec<f64> = mine.iter().map(|r| r.dp).collect();
        let eu: Vec<f64> = mine.iter().map(|r| r.metrics.e_u).collect();
        let et: Vec<f64> = mine.iter().map(|r| r.metrics.e_tau_total).collect();
        if dp.len() >= 2 {
            for (what, e) in [("E_u", &eu), ("E_τ", &et)] {
                let order = metrics::observed_order(&dp, e)
                    .map(|o| o.order)
                    .unwrap_or(f64::NAN);
                report.metric(
                    format!("observed order of {what} ({})", s.label),
                    format!("{order:.2}"),
                );
                let check = Check::condition(
                    format!("{what} decreases under refinement ({})", s.label),
                    metrics::decreasing(e),
                    format!(
                        "{:?}",
                        e.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>()
                    ),
                );
                // only the case's own (default) scheme must converge; the
                // others (the paper's plain form above all) are reported
                report.check(if s.label == "default" {
                    check
                } else {
                    check.target()
                });
            }
        }
        series.push(ConvergenceSeries {
            label: format!("E_u {}", s.label),
            dp: dp.clone(),
            err: eu,
        });
        series.push(ConvergenceSeries {
            label: format!("E_τ {}", s.label),
            dp,
            err: et,
        });
    }
    let svg = plots::convergence_svg(&ConvergencePlot {
        title: format!("{}: SPH error vs particle spacing", case.name),
        series,
        reference_slopes: vec![1.0, 2.0],
    })?;
    plots::save_svg(&dir.join("convergence.svg"), &svg)?;
    report.image("E_u and E_τ vs d_p", "convergence.svg");
    report.write(&dir.join("report.md"))?;
    super::write_file(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&rows)?.as_bytes(),
    )?;
    if v != Verbosity::Quiet {
        println!("{}", markdown_table(&headers, &table));
        println!("report: {}", dir.join("report.md").display());
    }
    let reasons = report.reasons();
    if reasons.is_empty() {
        Ok(())
    } else {
        for r in &reasons {
            eprintln!("FAIL: {r}");
        }
        Err(ToleranceFailed(format!("{} convergence check(s) failed", reasons.len())).into())
    }
}

/// The targets of docs/validation.md §1 for the default scheme, reported (not gating):
/// E_u ≤ 0.05 at 4 mm and ≤ 0.03 at 2 mm, pressure-pair share of mid-depth
/// shear ≤ 10 % at 2 mm, plane-flux total within 5 % of ρgS0(H − z), and a
/// cost per physical second at most 2× the `paper` scheme's at the same d_p.
fn targets(report: &mut Report, rows: &[harness::ConvergeRow]) {
    let near = |a: f64, b: f64| (a - b).abs() < 1e-9;
    for r in rows.iter().filter(|r| r.scheme == "default") {
        let mm = r.dp * 1e3;
        let m = &r.metrics;
        let bound = if near(r.dp, 0.004) {
            Some(0.05)
        } else if near(r.dp, 0.002) {
            Some(0.03)
        } else {
            None
        };
        if let Some(b) = bound {
            report.check(Check::at_most(format!("E_u at d_p = {mm} mm"), m.e_u, b).target());
        }
        if near(r.dp, 0.002) {
            report.check(
                Check::at_most(
                    format!("pressure-pair share of mid-depth shear at d_p = {mm} mm"),
                    m.pressure_share_mid,
                    0.10,
                )
                .target(),
            );
        }
        report.check(
            Check::at_most(
                format!("E_τ plane-flux total at d_p = {mm} mm"),
                m.e_tau_total,
                0.05,
            )
            .target(),
        );
        if let Some(p) = rows
            .iter()
            .find(|p| p.scheme == "paper" && near(p.dp, r.dp))
        {
            let ratio = (r.wall_seconds / r.t_end) / (p.wall_seconds / p.t_end);
            report.check(
                Check::at_most(
                    format!("cost per physical second / paper scheme's at d_p = {mm} mm"),
                    ratio,
                    2.0,
                )
                .target(),
            );
        }
    }
}
