//! The report of an external verification: its settings, the gates and
//! targets ([`checks_of`]), the run's table, what snapshots cannot give,
//! the reading notes and the figures.

use physics::Case;
use verify::error::HarnessError;
use verify::measure::{Reference, RunResult};
use verify::report::{Check, Report};

use super::{closure_name, ExternalOptions};
use crate::checks::{self, Findings, Geometry};

fn f4(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "n/a".into()
    }
}

#[allow(clippy::too_many_arguments)]
pub(super) fn build_report(
    case: &Case,
    opts: &ExternalOptions,
    reference: &Reference,
    run: &RunResult,
    geometry: &Geometry,
    findings: &Findings,
    notes: &[String],
    window_snapshots: usize,
) -> Result<Report, HarnessError> {
    let m = &run.metrics;
    let mut r = Report::new(format!("roughbed verify --external — {}", case.name));
    r.setting("case", case.to_string())
        .setting("snapshots", opts.path.display().to_string())
        .setting("d_p (bins)", format!("{} m", case.sph.particle_spacing))
        .setting(
            "reference",
            match opts.start_scale {
                Some(sc) => format!(
                    "the 1-D {} column; its transient from {sc} × the steady profile over the window",
                    closure_name(case.turbulence.model)
                ),
                None => format!(
                    "the steady 1-D {} column (the run's start is not known: give --start-scale S \
                     for the transient from S × the steady profile)",
                    closure_name(case.turbulence.model)
                ),
            },
        )
        .setting(
            "averaging window",
            format!(
                "{:.3} s .. {:.3} s ({window_snapshots} snapshots)",
                run.average_from, run.output.stats.t
            ),
        )
        .reference_flow(&reference.steady.summary)
        .setting(
            "measured layout",
            format!(
                "{} fluid particles, surface {:.4} m, lowest particles {:.4} m, x span {:.4} m, \
                 spacing {:.4} m",
                geometry.fluid_particles,
                geometry.surface,
                geometry.bottom,
                geometry.x_span,
                geometry.spacing
            ),
        );
    for c in checks_of(case, m, geometry) {
        r.check(c);
    }
    let headers = [
        "run",
        "E_u",
        "E_u whole column",
        "largest |dev| (at z)",
        "E_u vs 1-D transient",
        "E_τ bins total",
        "q/q_1d",
        "trend",
        "steady",
    ];
    let row = vec![
        run.label.clone(),
        f4(m.e_u),
        f4(m.e_u_column),
        if m.max_deviation.is_finite() {
            format!(
                "{:.1} % ({:.1} mm)",
                100.0 * m.max_deviation,
                1e3 * m.max_deviation_z
            )
        } else {
            "n/a".into()
        },
        f4(m.e_u_transient),
        f4(m.e_tau_bins),
        f4(m.q_ratio),
        format!("{:.3e}", m.trend),
        if !m.steadiness_judged {
            "not judged (window too short)".into()
        } else if m.steady {
            "yes".into()
        } else {
            "no".into()
        },
    ];
    r.table("Run", &headers, &[row]);
    let mut missing = vec![
        "E_τ of the plane flux and the pressure-pair share: not measured — they need the pair \
         forces of the run, which snapshots do not carry"
            .to_string(),
    ];
    if !m.e_tau_bins.is_finite() {
        missing.push(format!(
            "E_τ of the bin stresses: not measured — the {} closure's modelled stress τ_xz is \
             not in the snapshots",
            closure_name(case.turbulence.model)
        ));
    }
    r.section("Not measured", missing.join("\n\n"));
    let mut found: Vec<String> = notes.to_vec();
    found.extend(findings.warnings.iter().map(|w| format!("warning: {w}")));
    r.section("Reading", found.join("\n\n"));
    let names = verify::figures::write_external_figures(case, &opts.out_dir, reference, run)?;
    for (file, caption) in names {
        r.image(caption, file);
    }
    Ok(r)
}

/// The gates and targets of an external run: those of `verify` for the
/// metrics snapshots give (E_u band and whole column, largest deviation,
/// steadiness; E_τ of the bin stresses in place of the plane flux where the
/// closure's stress is known), and the free surface at `flow.depth`.
pub fn checks_of(case: &Case, m: &verify::measure::RunMetrics, g: &Geometry) -> Vec<Check> {
    let name = closure_name(case.turbulence.model);
    let mut out = Vec::new();
    for mut c in verify::targets::verify_checks(case, m) {
        if c.name.starts_with("E_τ plane-flux") {
            // the gate is on the plane flux, which needs the pair forces;
            // the bin stresses (known under the laminar closure) are
            // reported against the same bound, as a target: roughbed's own
            // runs do not gate them either (docs/usage.md §3.3)
            if m.e_tau_bins.is_finite() {
                c = Check::at_most(
                    "E_τ bins total (viscous + resolved)",
                    m.e_tau_bins,
                    case.verify.e_tau,
                )
                .target();
            } else {
                continue;
            }
        }
        if c.name.starts_with("pressure-pair share") {
            continue;
        }
        c.name = c.name.replace(
            "mixing length, default scheme",
            &format!("external run, {name}"),
        );
        out.push(c);
    }
    let tol = checks::surface_tolerance(case);
    out.push(
        Check::at_most(
            "|free surface − flow.depth| (m)",
            (g.surface - case.flow.depth).abs(),
            tol,
        )
        .with_detail(format!(
            "surface {:.4} m (mean top particle + d_p/2), flow.depth {} m",
            g.surface, case.flow.depth
        )),
    );
    out
}
