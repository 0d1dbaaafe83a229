//! The verification figures: which curves of a run go into which figure.
//! The report figures (a)–(h) — their inputs ([`ProfileFigure`],
//! [`StressFigure`], [`PlaneFluxFigure`], [`DischargeFigure`]), the case
//! [`Levels`] drawn as reference lines, and the style and colour each
//! series gets — are profile and time-series plots of the `plot` crate;
//! [`write_figures`] draws them from the runs of a verify study,
//! [`write_external_figures`] from an external run. The refinement figure
//! of [`crate::studies::converge`] is [`convergence_svg`], a log–log chart
//! with the observed order of each series.
//!
//! The figures set the style and colour of every series they are given: a
//! reference is a line, an SPH profile markers (the linear law and target
//! bands dashed); matching components at the same position in `reference`
//! and `sph` get the same colour. A profile series has the quantity as x
//! and the height z (m) as y.

mod convergence;
mod write;

use physics::Case;
use plot::num::fmt_num;
use plot::{PlotError, ProfilePlot, RefLine, Series, Style, TimeSeriesPlot, ZAxis};

pub use convergence::{convergence_svg, ConvergencePlot};
pub use write::{save_svg, write_external_figures, write_figures};

/// Characteristic levels of a case, drawn as horizontal reference lines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    /// z_b (m): bed level (no-slip wall).
    pub bed: f64,
    /// z_b + R_k (m): top of the drag zone.
    pub drag_top: f64,
    /// Datum z = 0 (m).
    pub datum: f64,
    /// H (m): free surface.
    pub surface: f64,
    /// H − 2h (m): upper bound of the comparison window; `None` for 1-D only.
    pub surface_layer: Option<f64>,
    /// z_m (m): zero reference of the mixing length (log-law offset).
    pub zero_reference: f64,
}

impl Levels {
    /// The levels of a case (H − 2h from the case's SPH smoothing length).
    pub fn from_case(case: &Case) -> Levels {
        Levels {
            bed: case.bed.level,
            drag_top: case.drag_top(),
            datum: 0.0,
            surface: case.flow.depth,
            surface_layer: Some(case.surface_band()),
            zero_reference: case.turbulence.zero_reference,
        }
    }

    /// Reference lines: bed, drag-zone top, datum, H − 2h (if set), surface.
    pub fn ref_lines(&self) -> Vec<RefLine> {
        let mut v = vec![
            RefLine::new(format!("bed z_b = {} m", fmt_num(self.bed)), self.bed),
            RefLine::new(
                format!("drag-zone top = {} m", fmt_num(self.drag_top)),
                self.drag_top,
            ),
            RefLine::new("datum z = 0", self.datum),
        ];
        if let Some(s) = self.surface_layer {
            v.push(RefLine::new(format!("H − 2h = {} m", fmt_num(s)), s));
        }
        v.push(RefLine::new(
            format!("surface H = {} m", fmt_num(self.surface)),
            self.surface,
        ));
        v
    }
}

/// Input of the profile figures (a), (b), (d), (e): 1-D reference lines and
/// SPH markers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProfileFigure {
    /// Appended to the figure title, e.g. "kazemi2017, d_p = 4 mm" (may be empty).
    pub subtitle: String,
    /// Reference curves (1-D model, closure laws), drawn as lines.
    pub reference: Vec<Series>,
    /// SPH bin profiles, drawn as markers.
    pub sph: Vec<Series>,
}

/// Input of the shear-stress figure (c): the linear law, 1-D components
/// (lines) and SPH components (markers). Give matching components the same
/// position in `reference` and `sph` to get the same colour.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StressFigure {
    /// Appended to the title (may be empty).
    pub subtitle: String,
    /// τ_lin = ρ g S0 (H − z) (Pa), drawn dashed black.
    pub linear_law: Option<Series>,
    /// 1-D stress components (Pa): e.g. turbulent, viscous, total.
    pub reference: Vec<Series>,
    /// SPH stress components (Pa): e.g. modelled, viscous, resolved, total.
    pub sph: Vec<Series>,
}

/// Input of the plane-flux decomposition figure (g), all in Pa, SPH markers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlaneFluxFigure {
    /// Appended to the title (may be empty).
    pub subtitle: String,
    /// τ_lin (Pa), drawn dashed black.
    pub linear_law: Option<Series>,
    /// The 1-D total stress (Pa), drawn as a line, if given.
    pub reference_total: Option<Series>,
    /// Pressure-pair share (numerical), laminar, turbulent model,
    /// density diffusion, resolved −ρ⟨u′w′⟩ … — labels as given.
    pub components: Vec<Series>,
    /// Sum of the components (Pa).
    pub total: Option<Series>,
}

/// Input of the discharge figure (f).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DischargeFigure {
    /// Appended to the title (may be empty).
    pub subtitle: String,
    /// q(t) (m²/s) of each run: x = t (s), y = q.
    pub runs: Vec<Series>,
    /// The 1-D steady discharge (m²/s).
    pub reference_q: Option<f64>,
    /// Start of the averaging window (s).
    pub average_from: Option<f64>,
}

/// `c` drawn in `style` with palette colour `color`.
fn styled(c: &Series, style: Style, color: usize) -> Series {
    c.clone().with_style(style).with_color(color)
}

fn titled(base: &str, subtitle: &str) -> String {
    if subtitle.is_empty() {
        base.to_string()
    } else {
        format!("{base} — {subtitle}")
    }
}

fn lines_and_markers(fig: &ProfileFigure) -> Vec<Series> {
    let mut v: Vec<Series> = fig
        .reference
        .iter()
        .enumerate()
        .map(|(i, c)| styled(c, Style::Line, i))
        .collect();
    let n = v.len();
    v.extend(
        fig.sph
            .iter()
            .enumerate()
            .map(|(i, c)| styled(c, Style::Markers, n.max(1) + i)),
    );
    v
}

/// (a) Streamwise velocity u(z) on linear axes (paper Figs 2a, 4a).
pub fn velocity_svg(fig: &ProfileFigure, levels: &Levels) -> Result<String, PlotError> {
    let mut p = ProfilePlot::new(
        titled("(a) Streamwise velocity u(z)", &fig.subtitle),
        "u (m/s)",
        "z (m)",
    );
    p.series = lines_and_markers(fig);
    p.ref_lines = levels.ref_lines();
    p.include_zero = true;
    p.svg()
}

/// (b) u(z) against z − z_m on a log axis (log-law plot, paper Fig 4a);
/// `levels.zero_reference` is the offset.
pub fn velocity_log_svg(fig: &ProfileFigure, levels: &Levels) -> Result<String, PlotError> {
    let mut p = ProfilePlot::new(
        titled("(b) Velocity on a log axis", &fig.subtitle),
        "u (m/s)",
        format!("z − z_m (m), z_m = {} m", fmt_num(levels.zero_reference)),
    );
    p.series = lines_and_markers(fig);
    p.ref_lines = levels.ref_lines();
    p.z_axis = ZAxis::Log {
        offset: levels.zero_reference,
    };
    p.include_zero = true;
    p.svg()
}

/// (c) Shear-stress components against the linear law (paper Figs 2b, 4b).
pub fn stress_svg(fig: &StressFigure, levels: &Levels) -> Result<String, PlotError> {
    let mut p = ProfilePlot::new(
        titled("(c) Shear stress τ_xz(z)", &fig.subtitle),
        "τ (Pa)",
        "z (m)",
    );
    if let Some(l) = &fig.linear_law {
        p.series.push(styled(l, Style::Dashed, 0));
    }
    for (i, c) in fig.reference.iter().enumerate() {
        p.series.push(styled(c, Style::Line, 1 + i));
    }
    for (i, c) in fig.sph.iter().enumerate() {
        p.series.push(styled(c, Style::Markers, 1 + i));
    }
    p.ref_lines = levels.ref_lines();
    p.include_zero = true;
    p.svg()
}

/// (d) Drag acceleration τ_d/ρ in the drag zone (paper Fig 2c); the z range
/// is the drag zone with a margin above it.
pub fn drag_svg(fig: &ProfileFigure, levels: &Levels) -> Result<String, PlotError> {
    let mut p = ProfilePlot::new(
        titled("(d) Drag acceleration in the drag zone", &fig.subtitle),
        "τ_d/ρ (m/s²)",
        "z (m)",
    );
    p.series = lines_and_markers(fig);
    let margin = 0.5 * (levels.drag_top - levels.bed).abs().max(1e-6);
    p.z_range = Some((levels.bed, levels.drag_top + margin));
    p.ref_lines = levels
        .ref_lines()
        .into_iter()
        .filter(|r| r.at >= levels.bed && r.at <= levels.drag_top + margin)
        .collect();
    p.include_zero = true;
    p.svg()
}

/// (e) Mixing length l_m(z) (paper Fig 3): closure laws as lines (e.g.
/// Nezu–Rodi, SPS C_s Δ) and, if given, SPH-inferred lengths as markers.
pub fn mixing_length_svg(fig: &ProfileFigure, levels: &Levels) -> Result<String, PlotError> {
    let mut p = ProfilePlot::new(
        titled("(e) Mixing length l_m(z)", &fig.subtitle),
        "l_m (m)",
        "z (m)",
    );
    p.series = lines_and_markers(fig);
    p.ref_lines = levels.ref_lines();
    p.ref_lines.push(RefLine::new(
        format!("z_m = {} m", fmt_num(levels.zero_reference)),
        levels.zero_reference,
    ));
    p.include_zero = true;
    p.svg()
}

/// The closure figure of `roughbed sweep`: the 1-D velocity profile of
/// each closure over its own depth-mean velocity, u(z)/U, on one axis, so
/// that closures whose U differs tenfold compare in shape (docs/validation.md,
/// "Closure benchmark"). Series are drawn in the style they are given, the
/// palette colour by position.
pub fn velocity_ratio_svg(fig: &ProfileFigure, levels: &Levels) -> Result<String, PlotError> {
    let mut p = ProfilePlot::new(
        titled("Closures: velocity profiles u(z)/U", &fig.subtitle),
        "u/U (-)",
        "z (m)",
    );
    p.series = fig
        .reference
        .iter()
        .enumerate()
        .map(|(i, c)| c.clone().with_color(i))
        .chain(fig.sph.iter().cloned())
        .collect();
    p.ref_lines = levels.ref_lines();
    p.include_zero = true;
    p.svg()
}

/// (f) Discharge q(t) of each run, the 1-D discharge and the start of the
/// averaging window.
pub fn discharge_svg(fig: &DischargeFigure) -> Result<String, PlotError> {
    TimeSeriesPlot {
        title: titled("(f) Discharge q(t)", &fig.subtitle),
        y_label: "q (m²/s)".into(),
        series: fig.runs.clone(),
        reference: fig
            .reference_q
            .map(|q| RefLine::new(format!("1-D q = {} m²/s", fmt_num(q)), q)),
        marks: fig
            .average_from
            .map(|t| RefLine::new(format!("averaging from t = {} s", fmt_num(t)), t))
            .into_iter()
            .collect(),
    }
    .svg()
}

/// (g) Plane-flux decomposition of the shear stress: the x-momentum flux
/// through horizontal planes carried by each kind of pair force and by
/// −ρ⟨u′w′⟩, and their total, against the linear law.
pub fn plane_flux_svg(fig: &PlaneFluxFigure, levels: &Levels) -> Result<String, PlotError> {
    let mut p = ProfilePlot::new(
        titled("(g) Plane-flux stress decomposition", &fig.subtitle),
        "τ (Pa)",
        "z (m)",
    );
    if let Some(l) = &fig.linear_law {
        p.series.push(styled(l, Style::Dashed, 0));
    }
    if let Some(r) = &fig.reference_total {
        p.series.push(styled(r, Style::Line, 0));
    }
    for (i, c) in fig.components.iter().enumerate() {
        p.series.push(styled(c, Style::Markers, 1 + i));
    }
    if let Some(t) = &fig.total {
        p.series.push(styled(t, Style::Markers, 0));
    }
    p.ref_lines = levels.ref_lines();
    p.include_zero = true;
    p.svg()
}

/// (h) Relative velocity deviation (u_sph − u_1d)/u_1d per bin (%), over
/// the whole column 0 < z < H: `fig.sph` holds the deviations (markers),
/// `fig.reference` the target bands (dashed lines, e.g. ±5 %).
pub fn deviation_svg(fig: &ProfileFigure, levels: &Levels) -> Result<String, PlotError> {
    let mut p = ProfilePlot::new(
        titled("(h) Velocity deviation from the 1-D profile", &fig.subtitle),
        "(u_sph − u_1d)/u_1d (%)",
        "z (m)",
    );
    for (i, c) in fig.reference.iter().enumerate() {
        p.series.push(styled(c, Style::Dashed, i));
    }
    let n = fig.reference.len().max(1);
    for (i, c) in fig.sph.iter().enumerate() {
        p.series.push(styled(c, Style::Markers, n + i));
    }
    p.ref_lines = levels
        .ref_lines()
        .into_iter()
        .filter(|r| r.at >= levels.datum)
        .collect();
    p.z_range = Some((levels.datum, levels.surface));
    p.include_zero = true;
    p.svg()
}
