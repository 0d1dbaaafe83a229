//! The main study (`roughbed verify`, docs/validation.md §1, docs/usage.md
//! §3): the 1-D reference, SPH with the mixing-length closure (default
//! scheme), the paper's plain scheme and SPS, all for the same physical
//! time; the gates and targets of [`crate::targets::verify_checks`], the
//! report, summary.json and the figures (a)–(h).

use std::path::{Path, PathBuf};
use std::time::Instant;

use physics::Case;

use crate::error::{write, HarnessError};
use crate::figures::write_figures;
use crate::measure::{Reference, RunResult};
use crate::plan::{Outcome, ReferenceSpec, Study, StudyPlan};
use crate::report::Report;
use crate::run::{Progress, Run, Window};
use crate::schemes::{quick_case, PAPER_SCHEME};
use crate::targets::verify_checks;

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

/// The main job (docs/validation.md §1, docs/usage.md §3): 1-D reference, SPH with the mixing-length
/// closure (default scheme), the paper's plain scheme, and SPS, all for
/// the same physical time; report and figures in `opts.out_dir`. The
/// study is [`plan`] → [`crate::schedule::run_all`] → [`collect`], the path
/// `roughbed plan verify` takes through separate processes
/// ([`crate::plan`]).
pub fn verify(
    case: &Case,
    opts: &VerifyOptions,
    progress: &mut Progress,
) -> Result<VerifyOutcome, HarnessError> {
    let t0 = Instant::now();
    let (plan, reference) = plan(case, opts)?;
    match plan.run_and_collect(&reference, &opts.out_dir, opts.threads, t0, progress)? {
        Outcome::Verify(o) => Ok(*o),
        _ => unreachable!("plan() makes a verify plan"),
    }
}

/// The plan of [`verify`] (`opts.out_dir` and `opts.threads` are not
/// used): the `--quick` size applied, the runs (default scheme, paper
/// scheme, SPS as requested), and the 1-D reference it was planned with.
pub fn plan(case: &Case, opts: &VerifyOptions) -> Result<(StudyPlan, Reference), HarnessError> {
    let case = if opts.quick {
        quick_case(case)?
    } else {
        case.clone()
    };
    let spec = ReferenceSpec {
        case: case.clone(),
        start_scale: opts.start_scale,
        t_min: case.sph.t_end,
    };
    let reference = spec.solve()?;
    let window = Window::after_relaxation(&case, &reference);
    // the case's own closure names its runs (a k-ε or laminar case too)
    let closure = crate::report::closure_label(case.turbulence.model);
    let run = |label: String, case: &Case, dir: &str| {
        Run::of_study(label, case, opts.start_scale, window, Some(dir))
    };
    let mut runs = vec![run(
        format!("{closure} (default scheme)"),
        &case,
        "sph-default",
    )];
    if opts.paper {
        runs.push(run(
            format!("{closure} (paper scheme)"),
            &case.with_overrides(PAPER_SCHEME)?,
            "sph-paper",
        ));
    }
    if opts.sps {
        runs.push(run(
            "SPS-Smagorinsky (default scheme)".into(),
            &case.with_overrides(&["turbulence.model=sps"])?,
            "sph-sps",
        ));
    }
    // the SPS run is the slowest, the paper scheme the fastest: start the
    // SPS run first so that the workers finish together
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.sort_by_key(|&i| match runs[i].case.turbulence.model {
        physics::TurbulenceModel::Sps => 0,
        _ => 1 + usize::from(i > 0),
    });
    let study = Study::Verify {
        case,
        quick: opts.quick,
        start_scale: opts.start_scale,
    };
    Ok((StudyPlan::new(study, spec, runs, order), reference))
}

/// What the report of [`verify`] is made from.
#[derive(Debug, Clone, Copy)]
pub struct Collected<'a> {
    /// The case as run (`--quick` applied).
    pub case: &'a Case,
    /// `--quick`.
    pub quick: bool,
    /// Start scale of the runs.
    pub start_scale: f64,
    /// Where the report goes.
    pub out_dir: &'a Path,
    /// The 1-D reference.
    pub reference: &'a Reference,
    /// The runs, default scheme first.
    pub runs: &'a [RunResult],
    /// Wall time of an in-process study (s); `None` when the runs went
    /// separately (the report then gives the sum of their wall times).
    pub wall_seconds: Option<f64>,
}

/// The report of [`verify`] from its runs: writes report.md, summary.json
/// and the figures into `out_dir`.
pub fn collect(c: &Collected) -> Result<VerifyOutcome, HarnessError> {
    let Collected {
        case,
        start_scale,
        out_dir,
        reference,
        runs,
        wall_seconds,
        ..
    } = *c;
    if runs.is_empty() {
        return Err(HarnessError::NoRuns("verify"));
    }
    let (wall_seconds, wall_label) = match wall_seconds {
        Some(w) => (w, "wall time (all runs)"),
        None => (
            runs.iter().map(|r| r.output.stats.wall_seconds).sum(),
            "wall time (sum of the runs, run separately)",
        ),
    };
    let report = build_report(c, (wall_label, wall_seconds))?;
    report
        .write(&out_dir.join("report.md"))
        .map_err(|source| HarnessError::Io {
            path: out_dir.join("report.md").display().to_string(),
            source,
        })?;
    let summary = serde_json::json!({
        "case": case.name,
        "passed": report.passed(),
        "failures": report.reasons(),
        "relaxation_time": reference.relaxation_time,
        "start_scale": start_scale,
        "q_1d": reference.steady.summary.q,
        "runs": runs.iter().map(|r| serde_json::json!({
            "label": r.label, "metrics": r.metrics, "stats": r.output.stats,
        })).collect::<Vec<_>>(),
        "wall_seconds": wall_seconds,
        "units": super::summary_units(),
    });
    write(
        &out_dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary).expect("serialisable"),
    )?;
    Ok(VerifyOutcome {
        report,
        runs: runs.to_vec(),
        reference: reference.clone(),
        case: case.clone(),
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

fn build_report(
    c: &Collected,
    (wall_label, wall_seconds): (&str, f64),
) -> Result<Report, HarnessError> {
    let Collected {
        case,
        quick,
        start_scale,
        out_dir,
        reference,
        runs,
        ..
    } = *c;
    let mut r = Report::new(format!("roughbed verify — {}", case.name));
    let first = &runs[0];
    r.setting("case", case.to_string())
        .setting(
            "mode",
            if quick {
                "quick (CI)"
            } else {
                "full (paper resolution)"
            },
        )
        .setting("d_p", format!("{} m", case.sph.particle_spacing))
        .setting(
            "gates",
            if quick {
                "`[verify.quick]` of the case, set at the --quick size (docs/validation.md §1)"
            } else {
                "`[verify]` of the case, set at its own d_p (docs/validation.md §1)"
            },
        )
        .setting("default scheme", case.scheme_summary())
        .setting("start", format!("{start_scale} × the steady 1-D profile"))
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
        .reference_flow(&reference.steady.summary)
        .setting(wall_label, format!("{wall_seconds:.1} s"));
    for c in verify_checks(case, &first.metrics) {
        r.check(c);
    }
    let other_closures = runs
        .iter()
        .filter(|x| x.case.turbulence != reference.turbulence)
        .map(|x| (x.label.as_str(), &x.metrics));
    for c in crate::targets::closure_checks(case, other_closures) {
        r.check(c);
    }
    let headers = [
        "run",
        "E_u",
        "E_u whole column",
        "largest |dev| (at z)",
        "top-bin dev (at z)",
        "E_u vs 1-D transient",
        "E_u vs own-closure 1-D transient",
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
                f4(m.e_u_column),
                super::largest_deviation(m),
                super::top_bin_deviation(m),
                f4(m.e_u_transient),
                f4(m.e_u_closure),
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
            let filter = case.turbulence.smagorinsky * case.sph.particle_spacing;
            // the reference's mixing length where E_u is compared (drag-zone
            // top to H − 2h), against which the SPS length C_s Δ is read
            let lm = mixing_length_range(&ml.case, reference);
            let against = match lm {
                Some((lo, hi)) => format!(
                    " against the 1-D mixing length l_m = {:.1}–{:.1} mm between the drag-zone \
                     top and H − 2h (C_s Δ / l_m = {:.2}–{:.2})",
                    1e3 * lo,
                    1e3 * hi,
                    filter / hi,
                    filter / lo
                ),
                None => String::new(),
            };
            r.section(
                "SPS-Smagorinsky comparison",
                format!(
                    "Same start, same physical time. Mid-depth modelled stress: SPS {:.4} Pa vs \
                     mixing length {:.4} Pa (ratio {:.3}). C_s Δ = {:.1e} m{against}; the SPS \
                     flow is {} (trend {:.2e}) and the pressure pairs carry {:.0} % of its \
                     mid-depth plane flux. How to read these numbers (a constant C_s Δ below \
                     l_m, the 1-D SPS steady state, numerical viscosity or not yet steady): \
                     docs/validation.md §5.",
                    sps.metrics.model_stress_mid,
                    ml.metrics.model_stress_mid,
                    ratio,
                    filter,
                    if sps.metrics.steady {
                        "steady"
                    } else {
                        "not steady"
                    },
                    sps.metrics.trend,
                    100.0 * sps.metrics.pressure_share_mid,
                ),
            );
        }
    }
    let names = write_figures(case, out_dir, reference, runs)?;
    for (file, caption) in names {
        r.image(caption, file);
    }
    Ok(r)
}

/// Smallest and largest mixing length l_m (m) of the 1-D steady reference
/// between the drag-zone top and H − 2h (where E_u is compared), when the
/// reference is the mixing-length closure of `case`'s column and has nodes
/// with l_m > 0 there.
fn mixing_length_range(case: &Case, reference: &Reference) -> Option<(f64, f64)> {
    if reference.turbulence.model != physics::TurbulenceModel::MixingLength {
        return None;
    }
    let (lo, hi) = (case.drag_top(), case.surface_band());
    let p = &reference.steady.profile;
    p.z.iter()
        .zip(&p.lm)
        .filter(|&(&z, &l)| (lo..hi).contains(&z) && l > 0.0)
        .map(|(_, &l)| l)
        .fold(None, |acc, l| match acc {
            None => Some((l, l)),
            Some((a, b)) => Some((f64::min(a, l), f64::max(b, l))),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The l_m range the SPS paragraph states is the reference's own: for
    /// the paper case, millimetres, rising from the drag-zone top to a
    /// maximum below the surface band; a closure other than the mixing
    /// length states none.
    #[test]
    fn mixing_length_range_is_read_from_the_reference() {
        let case = Case::paper();
        let reference = Reference::new(&case, 1.0, 0.0).unwrap();
        let (lo, hi) = mixing_length_range(&case, &reference).unwrap();
        assert!(0.002 < lo && lo < hi && hi < 0.01, "{lo} {hi}");
        let laminar = case.with_overrides(&["turbulence.model=laminar"]).unwrap();
        let reference = Reference::new(&laminar, 1.0, 0.0).unwrap();
        assert_eq!(mixing_length_range(&laminar, &reference), None);
    }
}
