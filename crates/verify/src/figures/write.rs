//! Drawing the verification figures from the runs of a study: which
//! output of which run goes into which figure, and the atomic write of each.

use std::path::Path;

use physics::Case;
use plot::Series;

use super::{
    deviation_svg, discharge_svg, drag_svg, mixing_length_svg, plane_flux_svg, stress_svg,
    velocity_log_svg, velocity_svg, DischargeFigure, Levels, PlaneFluxFigure, ProfileFigure,
    StressFigure,
};
use crate::error::{metric, write, HarnessError};
use crate::measure::{sample_heights, Reference, RunResult};
use crate::metrics;

/// Write an SVG document atomically (temp file + rename), creating the
/// parent directory if needed.
pub fn save_svg(path: &Path, svg: &str) -> Result<(), HarnessError> {
    write(path, svg)
}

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
    let one_d = |label: &str, v: &[f64]| Series::line(label, v.to_vec(), p.z.clone());
    let sph_curve = |r: &RunResult, v: &[f64], what: &str| {
        Series::markers(
            format!("SPH {} {what}", r.label),
            v.to_vec(),
            sample_heights(&r.output.profile),
        )
    };
    let mut out = Vec::new();
    let mut put = |name: &str, caption: &str, svg: String| -> Result<(), HarnessError> {
        save_svg(&dir.join(name), &svg)?;
        out.push((name.to_string(), caption.to_string()));
        Ok(())
    };
    let vel = ProfileFigure {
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
        velocity_svg(&vel, &lv)?,
    )?;
    put(
        "b_velocity_log.svg",
        "(b) velocity on a log axis (paper Fig 4a)",
        velocity_log_svg(&vel, &lv)?,
    )?;
    let lin = |z: f64| case.linear_shear_stress(z);
    let linear_law = Series::sample_profile("linear law ρgS0(H − z)", lv.bed, lv.surface, 60, &lin);
    let first = &runs[0];
    let fp = &first.output.profile;
    let stress = StressFigure {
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
        stress_svg(&stress, &lv)?,
    )?;
    let drag = ProfileFigure {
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
        drag_svg(&drag, &lv)?,
    )?;
    let lm = ProfileFigure {
        subtitle: sub.clone(),
        reference: vec![
            one_d("Nezu–Rodi l_m", &p.lm),
            Series::line(
                "SPS C_s Δ",
                vec![case.turbulence.smagorinsky * case.sph.particle_spacing; 2],
                vec![lv.bed, lv.surface],
            ),
        ],
        sph: Vec::new(),
    };
    put(
        "e_mixing_length.svg",
        "(e) mixing length (Fig 3)",
        mixing_length_svg(&lm, &lv)?,
    )?;
    let dis = DischargeFigure {
        subtitle: sub.clone(),
        runs: runs
            .iter()
            .map(|r| {
                Series::line(
                    format!("SPH {}", r.label),
                    r.output.history.iter().map(|h| h.t).collect(),
                    r.output.history.iter().map(|h| h.q).collect(),
                )
            })
            .chain(std::iter::once(Series::line(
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
        discharge_svg(&dis)?,
    )?;
    for r in runs {
        let pf = &r.output.plane_flux;
        let c = |name: &str, v: &[f64]| Series::markers(name, v.to_vec(), pf.z.clone());
        let fig = PlaneFluxFigure {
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
            plane_flux_svg(&fig, &lv)?,
        )?;
    }
    // (h) the pointwise deviation behind the whole-column metrics
    // (docs/validation.md §1), for the first (default-scheme) run only: the
    // others are tens of per cent off and would flatten its scale.
    put(
        "h_deviation.svg",
        "(h) velocity deviation from the 1-D profile per bin, whole column",
        deviation_figure(case, reference, &runs[0])?,
    )?;
    Ok(out)
}

/// Figure (h): the pointwise deviation of one run from the 1-D profile over
/// the whole column, with the target band.
fn deviation_figure(
    case: &Case,
    reference: &Reference,
    run: &RunResult,
) -> Result<String, HarnessError> {
    let lv = Levels::from_case(case);
    let sub = format!("{}, d_p = {} m", case.name, case.sph.particle_spacing);
    let u1 = reference.interpolator()?;
    let depth = case.flow.depth;
    let target = crate::targets::target_for(
        &crate::targets::MAX_DEVIATION_TARGETS,
        case.sph.particle_spacing,
    );
    let dev = metric(
        "velocity deviation",
        metrics::relative_deviation(
            &sample_heights(&run.output.profile),
            &run.output.profile.u,
            &|z| u1.eval(z),
            0.0,
            depth,
        ),
    )?;
    let band = |sign: f64| {
        Series::line(
            format!(
                "target {}{} %",
                if sign > 0.0 { "+" } else { "−" },
                100.0 * target
            ),
            vec![sign * 100.0 * target; 2],
            vec![0.0, depth],
        )
    };
    let deviation = ProfileFigure {
        subtitle: format!("{sub}, {}", run.label),
        reference: vec![band(1.0), band(-1.0)],
        sph: vec![Series::markers(
            format!("SPH {}", run.label),
            dev.iter().map(|d| 100.0 * d.1).collect(),
            dev.iter().map(|d| d.0).collect(),
        )],
    };
    Ok(deviation_svg(&deviation, &lv)?)
}

/// The figures of an external run (docs/usage.md §3.3): (a) velocity,
/// (b) on a log axis, (c) the bin stresses where the closure's stress is
/// known, (f) discharge, (h) deviation; returns (file, caption) pairs.
pub fn write_external_figures(
    case: &Case,
    dir: &Path,
    reference: &Reference,
    run: &RunResult,
) -> Result<Vec<(String, String)>, HarnessError> {
    let lv = Levels::from_case(case);
    let p = &reference.steady.profile;
    let sub = format!("{}, d_p = {} m", case.name, case.sph.particle_spacing);
    let closure = crate::report::closure_label(case.turbulence.model);
    let one_d = |label: &str, v: &[f64]| Series::line(label, v.to_vec(), p.z.clone());
    let zs = sample_heights(&run.output.profile);
    let curve = |v: &[f64], what: &str| {
        Series::markers(format!("{} {what}", run.label), v.to_vec(), zs.clone())
    };
    let mut out = Vec::new();
    let mut put = |name: &str, caption: &str, svg: String| -> Result<(), HarnessError> {
        save_svg(&dir.join(name), &svg)?;
        out.push((name.to_string(), caption.to_string()));
        Ok(())
    };
    let vel = ProfileFigure {
        subtitle: sub.clone(),
        reference: vec![one_d(&format!("1-D column ({closure})"), &p.u)],
        sph: vec![curve(&run.output.profile.u, "⟨u⟩")],
    };
    put(
        "a_velocity.svg",
        "(a) velocity profile",
        velocity_svg(&vel, &lv)?,
    )?;
    put(
        "b_velocity_log.svg",
        "(b) velocity on a log axis",
        velocity_log_svg(&vel, &lv)?,
    )?;
    let fp = &run.output.profile;
    if fp.tau_total.iter().any(|v| v.is_finite()) {
        let lin = |z: f64| case.linear_shear_stress(z);
        let stress = StressFigure {
            subtitle: format!("{sub}, {}", run.label),
            linear_law: Some(Series::sample_profile(
                "linear law ρgS0(H − z)",
                lv.bed,
                lv.surface,
                60,
                &lin,
            )),
            reference: vec![one_d("1-D viscous τ", &p.tau_visc)],
            sph: vec![
                curve(&fp.tau_visc, "viscous (bin-mean gradient)"),
                curve(&fp.tau_reynolds, "resolved −ρ⟨u′w′⟩"),
                curve(&fp.tau_total, "total"),
            ],
        };
        put(
            "c_stress.svg",
            "(c) shear stress vs the linear law",
            stress_svg(&stress, &lv)?,
        )?;
    }
    let dis = DischargeFigure {
        subtitle: sub.clone(),
        runs: vec![
            Series::line(
                run.label.clone(),
                run.output.history.iter().map(|h| h.t).collect(),
                run.output.history.iter().map(|h| h.q).collect(),
            ),
            Series::line(
                "1-D spin-up from the same start",
                reference.spinup.history.iter().map(|h| h.t).collect(),
                reference.spinup.history.iter().map(|h| h.q).collect(),
            ),
        ],
        reference_q: Some(reference.steady.summary.q),
        average_from: Some(run.average_from),
    };
    put(
        "f_discharge.svg",
        "(f) discharge q(t): steadiness",
        discharge_svg(&dis)?,
    )?;
    put(
        "h_deviation.svg",
        "(h) velocity deviation from the 1-D profile per bin, whole column",
        deviation_figure(case, reference, run)?,
    )?;
    Ok(out)
}
