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

/// The figures of one study as they are written: the case, its levels and
/// the 1-D reference they share, and the (file, caption) pairs so far.
struct FigureSet<'a> {
    case: &'a Case,
    dir: &'a Path,
    reference: &'a Reference,
    lv: Levels,
    /// "case, d_p = … m", the subtitle of every figure.
    sub: String,
    written: Vec<(String, String)>,
}

impl<'a> FigureSet<'a> {
    fn new(case: &'a Case, dir: &'a Path, reference: &'a Reference) -> Self {
        FigureSet {
            case,
            dir,
            reference,
            lv: Levels::from_case(case),
            sub: format!("{}, d_p = {} m", case.name, case.sph.particle_spacing),
            written: Vec::new(),
        }
    }

    /// Write `svg` as `name` with its caption.
    fn put(&mut self, name: &str, caption: &str, svg: String) -> Result<(), HarnessError> {
        save_svg(&self.dir.join(name), &svg)?;
        self.written.push((name.to_string(), caption.to_string()));
        Ok(())
    }

    /// A quantity of the 1-D steady profile as a line.
    fn one_d(&self, label: &str, v: &[f64]) -> Series {
        Series::line(label, v.to_vec(), self.reference.steady.profile.z.clone())
    }

    /// τ_lin = ρ g S0 (H − z) from the bed to the surface.
    fn linear_law(&self) -> Series {
        let lin = |z: f64| self.case.linear_shear_stress(z);
        let (bed, surface) = (self.lv.bed, self.lv.surface);
        Series::sample_profile("linear law ρgS0(H − z)", bed, surface, 60, &lin)
    }

    /// (a) and (b): the 1-D velocity profile `label` and the runs' ⟨u⟩.
    fn velocity(
        &mut self,
        label: &str,
        sph: Vec<Series>,
        log_caption: &str,
    ) -> Result<(), HarnessError> {
        let vel = ProfileFigure {
            subtitle: self.sub.clone(),
            reference: vec![self.one_d(label, &self.reference.steady.profile.u)],
            sph,
        };
        let (a, b) = (
            velocity_svg(&vel, &self.lv)?,
            velocity_log_svg(&vel, &self.lv)?,
        );
        self.put("a_velocity.svg", "(a) velocity profile", a)?;
        self.put("b_velocity_log.svg", log_caption, b)
    }

    /// (f): q(t) of the runs given, then of the 1-D spin-up, against the 1-D
    /// discharge.
    fn discharge(&mut self, runs: Vec<Series>, average_from: f64) -> Result<(), HarnessError> {
        let spinup = &self.reference.spinup.history;
        let dis = DischargeFigure {
            subtitle: self.sub.clone(),
            runs: runs
                .into_iter()
                .chain(std::iter::once(q_of_t(
                    "1-D spin-up from the same start",
                    spinup.iter().map(|h| (h.t, h.q)),
                )))
                .collect(),
            reference_q: Some(self.reference.steady.summary.q),
            average_from: Some(average_from),
        };
        let svg = discharge_svg(&dis)?;
        self.put("f_discharge.svg", "(f) discharge q(t): steadiness", svg)
    }

    /// (h): the pointwise deviation of `run` from the 1-D profile over the
    /// whole column, with the target band.
    fn deviation(&mut self, run: &RunResult) -> Result<(), HarnessError> {
        let case = self.case;
        let u1 = self.reference.interpolator()?;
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
            subtitle: format!("{}, {}", self.sub, run.label),
            reference: vec![band(1.0), band(-1.0)],
            sph: vec![Series::markers(
                format!("SPH {}", run.label),
                dev.iter().map(|d| 100.0 * d.1).collect(),
                dev.iter().map(|d| d.0).collect(),
            )],
        };
        let svg = deviation_svg(&deviation, &self.lv)?;
        self.put(
            "h_deviation.svg",
            "(h) velocity deviation from the 1-D profile per bin, whole column",
            svg,
        )
    }
}

/// A q(t) line from (t, q) pairs.
fn q_of_t(label: impl Into<String>, tq: impl Iterator<Item = (f64, f64)>) -> Series {
    let (t, q) = tq.unzip();
    Series::line(label, t, q)
}

/// The run's label as a file-name part: ASCII alphanumerics in lower
/// case, everything else `_`.
fn slug(label: &str) -> String {
    label
        .chars()
        .map(|ch| {
            if ch.is_ascii_alphanumeric() {
                ch.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect()
}

/// Write the report figures (a)–(h); returns (file, caption) pairs.
pub fn write_figures(
    case: &Case,
    dir: &Path,
    reference: &Reference,
    runs: &[RunResult],
) -> Result<Vec<(String, String)>, HarnessError> {
    let mut set = FigureSet::new(case, dir, reference);
    let p = &reference.steady.profile;
    let sub = set.sub.clone();
    let sph_curve = |r: &RunResult, v: &[f64], what: &str| {
        Series::markers(
            format!("SPH {} {what}", r.label),
            v.to_vec(),
            sample_heights(&r.output.profile),
        )
    };
    let us = runs
        .iter()
        .map(|r| sph_curve(r, &r.output.profile.u, "⟨u⟩"))
        .collect();
    set.velocity(
        "1-D column (mixing length)",
        us,
        "(b) velocity on a log axis (paper Fig 4a)",
    )?;
    let linear_law = set.linear_law();
    let first = &runs[0];
    let fp = &first.output.profile;
    let stress = StressFigure {
        subtitle: format!("{sub}, {}", first.label),
        linear_law: Some(linear_law.clone()),
        reference: vec![
            set.one_d("1-D turbulent τ", &p.tau_turb),
            set.one_d("1-D viscous τ", &p.tau_visc),
        ],
        sph: vec![
            sph_curve(first, &fp.tau_model, "modelled τ_xz"),
            sph_curve(first, &fp.tau_visc, "viscous"),
            sph_curve(first, &fp.tau_reynolds, "resolved −ρ⟨u′w′⟩"),
            sph_curve(first, &fp.tau_total, "total"),
        ],
    };
    set.put(
        "c_stress.svg",
        "(c) shear stress vs the linear law (Figs 2b, 4b)",
        stress_svg(&stress, &set.lv)?,
    )?;
    let drag = ProfileFigure {
        subtitle: sub.clone(),
        reference: vec![set.one_d("1-D drag acceleration", &p.drag)],
        sph: runs
            .iter()
            .map(|r| sph_curve(r, &r.output.profile.drag, "drag"))
            .collect(),
    };
    set.put(
        "d_drag.svg",
        "(d) drag acceleration in the drag zone (Fig 2c)",
        drag_svg(&drag, &set.lv)?,
    )?;
    let lm = ProfileFigure {
        subtitle: sub.clone(),
        reference: vec![
            set.one_d("Nezu–Rodi l_m", &p.lm),
            Series::line(
                "SPS C_s Δ",
                vec![case.turbulence.smagorinsky * case.sph.particle_spacing; 2],
                vec![set.lv.bed, set.lv.surface],
            ),
        ],
        sph: Vec::new(),
    };
    set.put(
        "e_mixing_length.svg",
        "(e) mixing length (Fig 3)",
        mixing_length_svg(&lm, &set.lv)?,
    )?;
    let qs = runs
        .iter()
        .map(|r| {
            let h = &r.output.history;
            q_of_t(format!("SPH {}", r.label), h.iter().map(|h| (h.t, h.q)))
        })
        .collect();
    set.discharge(qs, first.average_from)?;
    for r in runs {
        let pf = &r.output.plane_flux;
        let c = |name: &str, v: &[f64]| Series::markers(name, v.to_vec(), pf.z.clone());
        let fig = PlaneFluxFigure {
            subtitle: format!("{sub}, {}", r.label),
            linear_law: Some(linear_law.clone()),
            reference_total: Some(set.one_d("1-D total τ", &p.tau_total)),
            components: vec![
                c("pressure pairs (numerical)", &pf.pressure),
                c("laminar pairs", &pf.laminar),
                c("turbulent-model pairs", &pf.turbulent),
                c("resolved −ρ⟨u′w′⟩", &pf.reynolds),
            ],
            total: Some(c("plane-flux total", &pf.total)),
        };
        set.put(
            &format!("g_plane_flux_{}.svg", slug(&r.label)),
            &format!("(g) plane-flux stress decomposition — {}", r.label),
            plane_flux_svg(&fig, &set.lv)?,
        )?;
    }
    // (h) the pointwise deviation behind the whole-column metrics
    // (docs/validation.md §1), for the first (default-scheme) run only: the
    // others are tens of per cent off and would flatten its scale.
    set.deviation(first)?;
    Ok(set.written)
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
    let mut set = FigureSet::new(case, dir, reference);
    let closure = crate::report::closure_label(case.turbulence.model);
    let zs = sample_heights(&run.output.profile);
    let curve = |v: &[f64], what: &str| {
        Series::markers(format!("{} {what}", run.label), v.to_vec(), zs.clone())
    };
    let fp = &run.output.profile;
    set.velocity(
        &format!("1-D column ({closure})"),
        vec![curve(&fp.u, "⟨u⟩")],
        "(b) velocity on a log axis",
    )?;
    if fp.tau_total.iter().any(|v| v.is_finite()) {
        let stress = StressFigure {
            subtitle: format!("{}, {}", set.sub, run.label),
            linear_law: Some(set.linear_law()),
            reference: vec![set.one_d("1-D viscous τ", &reference.steady.profile.tau_visc)],
            sph: vec![
                curve(&fp.tau_visc, "viscous (bin-mean gradient)"),
                curve(&fp.tau_reynolds, "resolved −ρ⟨u′w′⟩"),
                curve(&fp.tau_total, "total"),
            ],
        };
        set.put(
            "c_stress.svg",
            "(c) shear stress vs the linear law",
            stress_svg(&stress, &set.lv)?,
        )?;
    }
    let h = &run.output.history;
    let q = q_of_t(run.label.clone(), h.iter().map(|h| (h.t, h.q)));
    set.discharge(vec![q], run.average_from)?;
    set.deviation(run)?;
    Ok(set.written)
}
