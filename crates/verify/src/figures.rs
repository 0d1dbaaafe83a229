//! Figure recipes of the studies: which curves of a run go into which
//! figure, drawn with the chart layer of [`crate::plots`]. The verify
//! figures (a)–(h) are [`write_figures`]; the refinement figure is drawn by
//! [`crate::studies::converge`] with [`crate::plots::convergence_svg`].

use std::path::Path;

use physics::Case;

use crate::error::{metric, HarnessError};
use crate::measure::{sample_heights, Reference, RunResult};
use crate::metrics;
use crate::plots::{self, Curve, Levels};

/// Write the report figures (a)–(h); returns (file, caption) pairs.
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
    // (h) the pointwise deviation behind the whole-column metrics
    // (docs/validation.md §1), for the first (default-scheme) run only: the
    // others are tens of per cent off and would flatten its scale.
    let u1 = reference.interpolator()?;
    let depth = case.flow.depth;
    let target = crate::targets::target_for(
        &crate::targets::MAX_DEVIATION_TARGETS,
        case.sph.particle_spacing,
    );
    let dev = metric(
        "velocity deviation",
        metrics::relative_deviation(
            &sample_heights(&runs[0].output.profile),
            &runs[0].output.profile.u,
            &|z| u1.eval(z),
            0.0,
            depth,
        ),
    )?;
    let band = |sign: f64| {
        Curve::new(
            format!(
                "target {}{} %",
                if sign > 0.0 { "+" } else { "−" },
                100.0 * target
            ),
            vec![0.0, depth],
            vec![sign * 100.0 * target; 2],
        )
    };
    let deviation = plots::ProfileFigure {
        subtitle: format!("{sub}, {}", runs[0].label),
        reference: vec![band(1.0), band(-1.0)],
        sph: vec![Curve::new(
            format!("SPH {}", runs[0].label),
            dev.iter().map(|d| d.0).collect(),
            dev.iter().map(|d| 100.0 * d.1).collect(),
        )],
    };
    put(
        "h_deviation.svg",
        "(h) velocity deviation from the 1-D profile per bin, whole column",
        plots::deviation_svg(&deviation, &lv)?,
    )?;
    Ok(out)
}
