//! SVG figures of the cross-check, drawn with `plotters` (docs/usage.md §3).
//!
//! Every function returns the SVG document as a `String`; [`save_svg`] writes
//! it atomically (`physics::io::atomic_write`). Inputs are plain vectors:
//! non-finite values are skipped (a line is broken there), lengths that do not
//! match are truncated to the shorter, and a plot without any finite point
//! still renders, with axes, legend and the words "no data".
//!
//! Entry points:
//! * [`profile_svg`] — generic profile plot, quantity (x) against z (y), any
//!   number of [`ProfileSeries`] drawn as lines (1-D reference) or markers
//!   (SPH), optional log-z axis ([`ZAxis::Log`]), horizontal [`RefLine`]s;
//! * [`time_series_svg`] — q(t) of several runs with the 1-D value and the
//!   start of the averaging window;
//! * [`convergence_svg`] — log–log error against d_p with the observed order
//!   and a reference slope;
//! * the report figures (a)–(h): [`velocity_svg`], [`velocity_log_svg`],
//!   [`stress_svg`], [`drag_svg`], [`mixing_length_svg`], [`discharge_svg`],
//!   [`plane_flux_svg`], [`deviation_svg`], each taking a small input struct plus the case
//!   [`Levels`] (bed, drag-zone top, datum, H − 2h).
//!
//! Colours are the Okabe–Ito palette by series index (index 0 is black: put
//! the 1-D reference first, or set [`ProfileSeries::color`]); marker shapes
//! cycle so that SPH series stay distinct in grey-scale print.

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use thiserror::Error;

use crate::metrics;

/// Why a figure could not be produced.
#[derive(Debug, Error)]
pub enum PlotError {
    /// plotters failed while drawing (a bug or an impossible layout).
    #[error("drawing {title:?} failed: {message}")]
    Draw {
        /// Title of the figure.
        title: String,
        /// The plotters error.
        message: String,
    },
    /// Writing the SVG file failed.
    #[error("writing {path}: {source}")]
    Io {
        /// Target path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// Write an SVG document atomically (temp file + rename), creating the parent
/// directory if needed.
pub fn save_svg(path: &Path, svg: &str) -> Result<(), PlotError> {
    physics::io::atomic_write(path, svg.as_bytes()).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })
}

// ---------------------------------------------------------------------------
// Input types
// ---------------------------------------------------------------------------

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// Solid line (1-D reference, analytic laws).
    Line,
    /// Dashed line (secondary references, e.g. the linear shear law).
    Dashed,
    /// Markers only (SPH bins).
    Markers,
}

/// One named curve in a profile plot: `values[i]` at height `z[i]` (m).
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileSeries {
    /// Legend text (include the unit-free name, e.g. "SPH mixing length").
    pub label: String,
    /// Heights z (m) above the datum.
    pub z: Vec<f64>,
    /// The quantity at each height (units of the x axis).
    pub values: Vec<f64>,
    /// Line or markers.
    pub style: SeriesStyle,
    /// Palette index; `None` uses the series position.
    pub color: Option<usize>,
}

impl ProfileSeries {
    /// A series with an automatic colour.
    pub fn new(
        label: impl Into<String>,
        z: Vec<f64>,
        values: Vec<f64>,
        style: SeriesStyle,
    ) -> Self {
        ProfileSeries {
            label: label.into(),
            z,
            values,
            style,
            color: None,
        }
    }

    /// A solid line (the 1-D reference).
    pub fn line(label: impl Into<String>, z: Vec<f64>, values: Vec<f64>) -> Self {
        Self::new(label, z, values, SeriesStyle::Line)
    }

    /// Markers (SPH bins).
    pub fn markers(label: impl Into<String>, z: Vec<f64>, values: Vec<f64>) -> Self {
        Self::new(label, z, values, SeriesStyle::Markers)
    }

    /// A line sampling `f(z)` at `n` ≥ 2 evenly spaced heights in `[z0, z1]` (m).
    pub fn sample(
        label: impl Into<String>,
        z0: f64,
        z1: f64,
        n: usize,
        f: &dyn Fn(f64) -> f64,
    ) -> Self {
        let n = n.max(2);
        let z: Vec<f64> = (0..n)
            .map(|i| z0 + (z1 - z0) * i as f64 / (n - 1) as f64)
            .collect();
        let values = z.iter().map(|&z| f(z)).collect();
        Self::line(label, z, values)
    }

    /// The same series with palette colour `i`.
    pub fn with_color(mut self, i: usize) -> Self {
        self.color = Some(i);
        self
    }

    /// The same series with another style.
    pub fn with_style(mut self, style: SeriesStyle) -> Self {
        self.style = style;
        self
    }
}

/// A labelled horizontal line at height `z` (m).
#[derive(Debug, Clone, PartialEq)]
pub struct RefLine {
    /// Text drawn next to the line.
    pub label: String,
    /// Height (m).
    pub z: f64,
}

impl RefLine {
    /// A reference line.
    pub fn new(label: impl Into<String>, z: f64) -> Self {
        RefLine {
            label: label.into(),
            z,
        }
    }
}

/// Vertical axis of a profile plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ZAxis {
    /// z (m) on a linear axis.
    Linear,
    /// z − `offset` (m) on a logarithmic axis (log-law plot, paper Fig 4a);
    /// points with z ≤ offset are skipped.
    Log {
        /// Subtracted from z before the logarithm (m), e.g. z_m.
        offset: f64,
    },
}

/// A generic profile plot: quantity on x, z on y.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfilePlot {
    /// Figure title.
    pub title: String,
    /// x-axis label with unit, e.g. "u (m/s)".
    pub x_label: String,
    /// z-axis label with unit, e.g. "z (m)".
    pub z_label: String,
    /// Curves, drawn in order (the legend follows the same order).
    pub series: Vec<ProfileSeries>,
    /// Horizontal reference lines (bed level, drag-zone top, …).
    pub ref_lines: Vec<RefLine>,
    /// Linear or log z axis.
    pub z_axis: ZAxis,
    /// Fixed x range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed z range (m, before any log offset); `None` fits the data and the
    /// reference lines. Points outside are not drawn.
    pub z_range: Option<(f64, f64)>,
    /// Extend the fitted x range to include 0.
    pub include_zero: bool,
}

impl ProfilePlot {
    /// An empty linear-axis plot.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        z_label: impl Into<String>,
    ) -> Self {
        ProfilePlot {
            title: title.into(),
            x_label: x_label.into(),
            z_label: z_label.into(),
            series: Vec::new(),
            ref_lines: Vec::new(),
            z_axis: ZAxis::Linear,
            x_range: None,
            z_range: None,
            include_zero: false,
        }
    }
}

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
    pub fn from_case(case: &physics::Case) -> Levels {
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

/// A named curve `values(t)` of a time-series plot.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    /// Legend text.
    pub label: String,
    /// Times (s).
    pub t: Vec<f64>,
    /// Values (units of the y axis).
    pub values: Vec<f64>,
}

impl TimeSeries {
    /// A time series.
    pub fn new(label: impl Into<String>, t: Vec<f64>, values: Vec<f64>) -> Self {
        TimeSeries {
            label: label.into(),
            t,
            values,
        }
    }
}

/// A time-series plot, e.g. q(t) of several SPH runs.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeriesPlot {
    /// Figure title.
    pub title: String,
    /// y-axis label with unit, e.g. "q (m²/s)".
    pub y_label: String,
    /// Runs, drawn as lines (palette from index 1; black is the reference).
    pub series: Vec<TimeSeries>,
    /// Horizontal reference value, e.g. the 1-D discharge: (label, value).
    pub reference: Option<(String, f64)>,
    /// Start of the averaging window (s), drawn as a vertical line.
    pub window_start: Option<f64>,
}

/// Errors of one quantity at several particle spacings.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergenceSeries {
    /// Legend text, e.g. "E_u".
    pub label: String,
    /// Particle spacings d_p (m).
    pub dp: Vec<f64>,
    /// Errors (-), same order as `dp`.
    pub err: Vec<f64>,
}

/// A log–log convergence plot.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergencePlot {
    /// Figure title.
    pub title: String,
    /// Series; each legend entry gets its observed order "(p = …)" when it
    /// can be computed ([`metrics::observed_order`]).
    pub series: Vec<ConvergenceSeries>,
    /// Slopes of reference lines drawn through the first series (e.g. `[1.0, 2.0]`).
    pub reference_slopes: Vec<f64>,
}

/// A named profile `values(z)` used by the report figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Heights z (m).
    pub z: Vec<f64>,
    /// Values (units of the figure's x axis).
    pub values: Vec<f64>,
}

impl Curve {
    /// A curve.
    pub fn new(label: impl Into<String>, z: Vec<f64>, values: Vec<f64>) -> Self {
        Curve {
            label: label.into(),
            z,
            values,
        }
    }

    /// Sample `f(z)` at `n` ≥ 2 evenly spaced heights in `[z0, z1]` (m).
    pub fn sample(
        label: impl Into<String>,
        z0: f64,
        z1: f64,
        n: usize,
        f: &dyn Fn(f64) -> f64,
    ) -> Self {
        let s = ProfileSeries::sample(label, z0, z1, n, f);
        Curve::new(s.label, s.z, s.values)
    }

    fn styled(&self, style: SeriesStyle, color: usize) -> ProfileSeries {
        ProfileSeries::new(
            self.label.clone(),
            self.z.clone(),
            self.values.clone(),
            style,
        )
        .with_color(color)
    }
}

/// Input of the profile figures (a), (b), (d), (e): 1-D reference lines and
/// SPH markers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProfileFigure {
    /// Appended to the figure title, e.g. "kazemi2017, d_p = 4 mm" (may be empty).
    pub subtitle: String,
    /// Reference curves (1-D model, closure laws), drawn as lines.
    pub reference: Vec<Curve>,
    /// SPH bin profiles, drawn as markers.
    pub sph: Vec<Curve>,
}

/// Input of the shear-stress figure (c): the linear law, 1-D components
/// (lines) and SPH components (markers). Give matching components the same
/// position in `reference` and `sph` to get the same colour.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StressFigure {
    /// Appended to the title (may be empty).
    pub subtitle: String,
    /// τ_lin = ρ g S0 (H − z) (Pa), drawn dashed black.
    pub linear_law: Option<Curve>,
    /// 1-D stress components (Pa): e.g. turbulent, viscous, total.
    pub reference: Vec<Curve>,
    /// SPH stress components (Pa): e.g. modelled, viscous, resolved, total.
    pub sph: Vec<Curve>,
}

/// Input of the plane-flux decomposition figure (g), all in Pa, SPH markers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlaneFluxFigure {
    /// Appended to the title (may be empty).
    pub subtitle: String,
    /// τ_lin (Pa), drawn dashed black.
    pub linear_law: Option<Curve>,
    /// The 1-D total stress (Pa), drawn as a line, if given.
    pub reference_total: Option<Curve>,
    /// Pressure-pair share (numerical), laminar, turbulent model,
    /// density diffusion, resolved −ρ⟨u′w′⟩ … — labels as given.
    pub components: Vec<Curve>,
    /// Sum of the components (Pa).
    pub total: Option<Curve>,
}

/// Input of the discharge figure (f).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DischargeFigure {
    /// Appended to the title (may be empty).
    pub subtitle: String,
    /// q(t) (m²/s) of each run.
    pub runs: Vec<TimeSeries>,
    /// The 1-D steady discharge (m²/s).
    pub reference_q: Option<f64>,
    /// Start of the averaging window (s).
    pub average_from: Option<f64>,
}

// ---------------------------------------------------------------------------
// Report figures (a)–(h)
// ---------------------------------------------------------------------------

fn titled(base: &str, subtitle: &str) -> String {
    if subtitle.is_empty() {
        base.to_string()
    } else {
        format!("{base} — {subtitle}")
    }
}

fn lines_and_markers(fig: &ProfileFigure) -> Vec<ProfileSeries> {
    let mut v: Vec<ProfileSeries> = fig
        .reference
        .iter()
        .enumerate()
        .map(|(i, c)| c.styled(SeriesStyle::Line, i))
        .collect();
    let n = v.len();
    v.extend(
        fig.sph
            .iter()
            .enumerate()
            .map(|(i, c)| c.styled(SeriesStyle::Markers, n.max(1) + i)),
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
    profile_svg(&p)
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
    profile_svg(&p)
}

/// (c) Shear-stress components against the linear law (paper Figs 2b, 4b).
pub fn stress_svg(fig: &StressFigure, levels: &Levels) -> Result<String, PlotError> {
    let mut p = ProfilePlot::new(
        titled("(c) Shear stress τ_xz(z)", &fig.subtitle),
        "τ (Pa)",
        "z (m)",
    );
    if let Some(l) = &fig.linear_law {
        p.series.push(l.styled(SeriesStyle::Dashed, 0));
    }
    for (i, c) in fig.reference.iter().enumerate() {
        p.series.push(c.styled(SeriesStyle::Line, 1 + i));
    }
    for (i, c) in fig.sph.iter().enumerate() {
        p.series.push(c.styled(SeriesStyle::Markers, 1 + i));
    }
    p.ref_lines = levels.ref_lines();
    p.include_zero = true;
    profile_svg(&p)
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
        .filter(|r| r.z >= levels.bed && r.z <= levels.drag_top + margin)
        .collect();
    p.include_zero = true;
    profile_svg(&p)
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
    profile_svg(&p)
}

/// (f) Discharge q(t) of each run, the 1-D discharge and the start of the
/// averaging window.
pub fn discharge_svg(fig: &DischargeFigure) -> Result<String, PlotError> {
    time_series_svg(&TimeSeriesPlot {
        title: titled("(f) Discharge q(t)", &fig.subtitle),
        y_label: "q (m²/s)".into(),
        series: fig.runs.clone(),
        reference: fig
            .reference_q
            .map(|q| (format!("1-D q = {} m²/s", fmt_num(q)), q)),
        window_start: fig.average_from,
    })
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
        p.series.push(l.styled(SeriesStyle::Dashed, 0));
    }
    if let Some(r) = &fig.reference_total {
        p.series.push(r.styled(SeriesStyle::Line, 0));
    }
    for (i, c) in fig.components.iter().enumerate() {
        p.series.push(c.styled(SeriesStyle::Markers, 1 + i));
    }
    if let Some(t) = &fig.total {
        p.series.push(t.styled(SeriesStyle::Markers, 0));
    }
    p.ref_lines = levels.ref_lines();
    p.include_zero = true;
    profile_svg(&p)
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
        p.series.push(c.styled(SeriesStyle::Dashed, i));
    }
    let n = fig.reference.len().max(1);
    for (i, c) in fig.sph.iter().enumerate() {
        p.series.push(c.styled(SeriesStyle::Markers, n + i));
    }
    p.ref_lines = levels
        .ref_lines()
        .into_iter()
        .filter(|r| r.z >= levels.datum)
        .collect();
    p.z_range = Some((levels.datum, levels.surface));
    p.include_zero = true;
    profile_svg(&p)
}

// ---------------------------------------------------------------------------
// Generic plots
// ---------------------------------------------------------------------------

/// Render a [`ProfilePlot`] to SVG.
pub fn profile_svg(plot: &ProfilePlot) -> Result<String, PlotError> {
    let offset = match plot.z_axis {
        ZAxis::Linear => None,
        ZAxis::Log { offset } => Some(offset),
    };
    let map_z = |z: f64| match offset {
        Some(o) => z - o,
        None => z,
    };
    let z_ok = |z: f64| {
        offset.is_none_or(|o| z - o > 0.0)
            && plot
                .z_range
                .is_none_or(|(lo, hi)| z >= lo.min(hi) && z <= lo.max(hi))
    };
    let mut markers = 0;
    let series = plot
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let shape = if s.style == SeriesStyle::Markers {
                markers += 1;
                markers - 1
            } else {
                0
            };
            let points = s
                .values
                .iter()
                .zip(&s.z)
                .map(|(&x, &z)| {
                    if x.is_finite() && z.is_finite() && z_ok(z) {
                        (x, map_z(z))
                    } else {
                        (f64::NAN, f64::NAN)
                    }
                })
                .collect();
            Drawn {
                label: s.label.clone(),
                points,
                style: s.style,
                color: s.color.unwrap_or(i),
                shape,
            }
        })
        .collect();
    let hlines = plot
        .ref_lines
        .iter()
        .filter(|r| r.z.is_finite() && z_ok(r.z))
        .map(|r| (r.label.clone(), map_z(r.z)))
        .collect();
    let chart = Chart {
        title: plot.title.clone(),
        x_label: plot.x_label.clone(),
        y_label: plot.z_label.clone(),
        x_log: false,
        y_log: offset.is_some(),
        series,
        hlines,
        vlines: Vec::new(),
        notes: Vec::new(),
        x_range: plot.x_range,
        y_range: plot.z_range.map(|(a, b)| (map_z(a), map_z(b))),
        include_zero_x: plot.include_zero,
    };
    chart.render()
}

/// Render a [`TimeSeriesPlot`] to SVG.
pub fn time_series_svg(plot: &TimeSeriesPlot) -> Result<String, PlotError> {
    let mut series: Vec<Drawn> = plot
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| Drawn {
            label: s.label.clone(),
            points: finite_pairs(&s.t, &s.values),
            style: SeriesStyle::Line,
            color: 1 + i,
            shape: 0,
        })
        .collect();
    let mut notes = Vec::new();
    if let Some((label, q)) = &plot.reference {
        if q.is_finite() {
            // Drawn as a dashed series spanning the data (and in the legend).
            let (t0, t1) = span(plot.series.iter().flat_map(|s| s.t.iter().copied()), false)
                .unwrap_or((0.0, 1.0));
            series.insert(
                0,
                Drawn {
                    label: label.clone(),
                    points: vec![(t0, *q), (t1, *q)],
                    style: SeriesStyle::Dashed,
                    color: 0,
                    shape: 0,
                },
            );
        } else {
            notes.push(format!("{label}: not finite"));
        }
    }
    let vlines = plot
        .window_start
        .filter(|t| t.is_finite())
        .map(|t| vec![(format!("averaging from t = {} s", fmt_num(t)), t)])
        .unwrap_or_default();
    Chart {
        title: plot.title.clone(),
        x_label: "t (s)".into(),
        y_label: plot.y_label.clone(),
        x_log: false,
        y_log: false,
        series,
        hlines: Vec::new(),
        vlines,
        notes,
        x_range: None,
        y_range: None,
        include_zero_x: false,
    }
    .render()
}

/// Render a [`ConvergencePlot`] (log–log, error against d_p) to SVG.
pub fn convergence_svg(plot: &ConvergencePlot) -> Result<String, PlotError> {
    let mut series = Vec::new();
    let mut notes = Vec::new();
    for (i, s) in plot.series.iter().enumerate() {
        let label = match metrics::observed_order(&s.dp, &s.err) {
            Ok(o) => {
                let pairs: Vec<String> = o.pairwise.iter().map(|p| format!("{p:.2}")).collect();
                notes.push(format!("{}: pairwise p = {}", s.label, pairs.join(", ")));
                format!("{} (p = {:.2})", s.label, o.order)
            }
            Err(_) => format!("{} (order n/a)", s.label),
        };
        let points =
            s.dp.iter()
                .zip(&s.err)
                .map(|(&d, &e)| {
                    if d.is_finite() && e.is_finite() && d > 0.0 && e > 0.0 {
                        (d, e)
                    } else {
                        (f64::NAN, f64::NAN)
                    }
                })
                .collect::<Vec<_>>();
        // Line through the points plus markers: draw both as one line series
        // with markers by adding a marker series of the same colour.
        series.push(Drawn {
            label: String::new(),
            points: points.clone(),
            style: SeriesStyle::Line,
            color: 1 + i,
            shape: 0,
        });
        series.push(Drawn {
            label,
            points,
            style: SeriesStyle::Markers,
            color: 1 + i,
            shape: i,
        });
    }
    // Reference slopes through the geometric centre of the first series.
    let anchor = plot.series.first().and_then(|s| {
        let pts: Vec<(f64, f64)> =
            s.dp.iter()
                .zip(&s.err)
                .filter(|(d, e)| d.is_finite() && e.is_finite() && **d > 0.0 && **e > 0.0)
                .map(|(&d, &e)| (d, e))
                .collect();
        if pts.is_empty() {
            return None;
        }
        let n = pts.len() as f64;
        let ld = pts.iter().map(|p| p.0.ln()).sum::<f64>() / n;
        let le = pts.iter().map(|p| p.1.ln()).sum::<f64>() / n;
        let dmin = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let dmax = pts.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
        Some((ld.exp(), le.exp(), dmin, dmax))
    });
    if let Some((d0, e0, dmin, dmax)) = anchor {
        let slopes = plot.reference_slopes.iter().filter(|p| p.is_finite());
        for (k, &p) in slopes.enumerate() {
            let f = |d: f64| e0 * (d / d0).powf(p);
            series.push(Drawn {
                label: format!("reference slope {}", fmt_num(p)),
                points: vec![(dmin, f(dmin)), (dmax, f(dmax))],
                style: SeriesStyle::Dashed,
                color: [7, 4, 6, 5][k % 4],
                shape: 0,
            });
        }
    }
    Chart {
        title: plot.title.clone(),
        x_label: "d_p (m)".into(),
        y_label: "relative error (-)".into(),
        x_log: true,
        y_log: true,
        series,
        hlines: Vec::new(),
        vlines: Vec::new(),
        notes,
        x_range: None,
        y_range: None,
        include_zero_x: false,
    }
    .render()
}

// ---------------------------------------------------------------------------
// Rendering
// ---------------------------------------------------------------------------

const WIDTH: u32 = 960;
const HEIGHT: u32 = 640;
const PANEL: u32 = 290;
/// Caption font size: 20 px, smaller for long titles so they fit the
/// plot area (≈ 64 characters at 20 px).
fn caption_size(title: &str) -> u32 {
    let n = title.chars().count() as u32;
    if n <= 64 {
        20
    } else {
        (20 * 64 / n).max(12)
    }
}

const FONT: &str = "sans-serif";

/// Okabe–Ito colour-blind-safe palette (black first), then a grey.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(128, 128, 128),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// A series ready to draw: (x, y) in axis coordinates, NaN marks a break.
struct Drawn {
    label: String,
    points: Vec<(f64, f64)>,
    style: SeriesStyle,
    color: usize,
    shape: usize,
}

impl Drawn {
    fn finite(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    }

    /// Runs of consecutive finite points.
    fn segments(&self) -> Vec<Vec<(f64, f64)>> {
        let mut out = vec![Vec::new()];
        for &(x, y) in &self.points {
            if x.is_finite() && y.is_finite() {
                out.last_mut().expect("non-empty").push((x, y));
            } else if !out.last().expect("non-empty").is_empty() {
                out.push(Vec::new());
            }
        }
        out.retain(|s| !s.is_empty());
        out
    }
}

struct Chart {
    title: String,
    x_label: String,
    y_label: String,
    x_log: bool,
    y_log: bool,
    series: Vec<Drawn>,
    /// (label, y)
    hlines: Vec<(String, f64)>,
    /// (label, x)
    vlines: Vec<(String, f64)>,
    notes: Vec<String>,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
    include_zero_x: bool,
}

fn finite_pairs(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter()
        .zip(y)
        .map(|(&a, &b)| {
            if a.is_finite() && b.is_finite() {
                (a, b)
            } else {
                (f64::NAN, f64::NAN)
            }
        })
        .collect()
}

/// Min and max of the finite (and, on a log axis, positive) values.
fn span(v: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    v.filter(|x| x.is_finite() && (!log || *x > 0.0))
        .fold(None, |acc, x| match acc {
            None => Some((x, x)),
            Some((lo, hi)) => Some((lo.min(x), hi.max(x))),
        })
}

/// Pad a data span into an axis range; degenerate spans get a width.
fn pad(span: Option<(f64, f64)>, log: bool) -> Range<f64> {
    match (span, log) {
        (None, false) => 0.0..1.0,
        (None, true) => 1e-3..1.0,
        (Some((lo, hi)), false) => {
            let (lo, hi) = (lo.min(hi), lo.max(hi));
            let w = hi - lo;
            if w > 0.0 && w.is_finite() {
                (lo - 0.05 * w)..(hi + 0.05 * w)
            } else {
                let d = if lo != 0.0 { 0.1 * lo.abs() } else { 1.0 };
                (lo - d)..(hi + d)
            }
        }
        (Some((lo, hi)), true) => {
            let (lo, hi) = (lo.min(hi), lo.max(hi));
            if hi > lo {
                let r = (hi / lo).powf(0.05);
                (lo / r)..(hi * r)
            } else {
                (lo / 2.0)..(hi * 2.0)
            }
        }
    }
}

/// Compact tick / number formatting: up to 4 significant digits, scientific
/// outside [1e-3, 1e4).
pub(crate) fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{v:.digits$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" {
            "0".into()
        } else {
            s
        }
    } else {
        let s = format!("{v:.2e}");
        // 1.50e-5 -> 1.5e-5
        match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

/// Tick label: [`fmt_num`], with round-off noise near zero (relative to the
/// axis range) shown as 0.
fn fmt_tick(v: f64, range: &Range<f64>) -> String {
    let scale = range.start.abs().max(range.end.abs());
    if v.abs() <= 1e-9 * scale {
        "0".into()
    } else {
        fmt_num(v)
    }
}

type DrawResult = Result<(), String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

impl Chart {
    fn render(&self) -> Result<String, PlotError> {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
            self.draw(&root).map_err(|message| PlotError::Draw {
                title: self.title.clone(),
                message,
            })?;
        }
        Ok(svg)
    }

    fn has_data(&self) -> bool {
        self.series.iter().any(|s| s.finite().next().is_some())
    }

    fn draw(&self, root: &DrawingArea<SVGBackend<'_>, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(err)?;
        let (plot_area, panel) = root.split_horizontally(WIDTH - PANEL);

        let xs = span(
            self.series
                .iter()
                .flat_map(|s| s.finite().map(|p| p.0))
                .chain(self.vlines.iter().map(|v| v.1))
                .chain(
                    self.include_zero_x
                        .then_some(0.0)
                        .filter(|_| self.has_data()),
                ),
            self.x_log,
        );
        let ys = span(
            self.series
                .iter()
                .flat_map(|s| s.finite().map(|p| p.1))
                .chain(self.hlines.iter().map(|h| h.1)),
            self.y_log,
        );
        let xr = match self.x_range {
            Some((a, b)) if a.is_finite() && b.is_finite() && a != b => a.min(b)..a.max(b),
            _ => pad(xs, self.x_log),
        };
        let yr = match self.y_range {
            Some((a, b)) if a.is_finite() && b.is_finite() && a != b => a.min(b)..a.max(b),
            _ => pad(ys, self.y_log),
        };
        let (xr, yr) = (valid_range(xr, self.x_log), valid_range(yr, self.y_log));
        let log = |r: &Range<f64>| {
            let (bold, light) = log_ticks(r);
            r.clone()
                .log_scale()
                .with_key_points(bold)
                .with_light_points(light)
        };
        match (self.x_log, self.y_log) {
            (false, false) => self.draw_chart(&plot_area, xr.clone(), yr.clone(), xr, yr)?,
            (false, true) => self.draw_chart(&plot_area, xr.clone(), log(&yr), xr, yr)?,
            (true, false) => self.draw_chart(&plot_area, log(&xr), yr.clone(), xr, yr)?,
            (true, true) => self.draw_chart(&plot_area, log(&xr), log(&yr), xr, yr)?,
        }
        self.draw_panel(&panel)?;
        root.present().map_err(err)
    }

    fn draw_chart<X, Y>(
        &self,
        area: &DrawingArea<SVGBackend<'_>, Shift>,
        x_spec: X,
        y_spec: Y,
        xr: Range<f64>,
        yr: Range<f64>,
    ) -> DrawResult
    where
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let mut chart = ChartBuilder::on(area)
            .caption(&self.title, (FONT, caption_size(&self.title)))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(78)
            .build_cartesian_2d(x_spec, y_spec)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&|v: &f64| fmt_tick(*v, &xr))
            .y_label_formatter(&|v: &f64| fmt_tick(*v, &yr))
            .light_line_style(RGBColor(235, 235, 235))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .draw()
            .map_err(err)?;

        let grey = RGBColor(110, 110, 110);
        let small = TextStyle::from((FONT, 12).into_font()).color(&grey);
        // Labels at the right end; a label whose line is within ~3 % of the
        // axis of the previous one goes to the left end so they do not overlap.
        let frac = |y: f64| {
            if self.y_log {
                (y / yr.start).ln() / (yr.end / yr.start).ln()
            } else {
                (y - yr.start) / (yr.end - yr.start)
            }
        };
        let mut order: Vec<&(String, f64)> = self.hlines.iter().collect();
        order.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut prev: Option<(f64, bool)> = None;
        for (label, y) in order {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(xr.start, *y), (xr.end, *y)],
                    4,
                    4,
                    grey.mix(0.7).stroke_width(1),
                ))
                .map_err(err)?;
            let f = frac(*y);
            let right = match prev {
                Some((pf, pright)) if (f - pf).abs() < 0.03 => !pright,
                _ => true,
            };
            prev = Some((f, right));
            let (x, h) = if right {
                (xr.end, HPos::Right)
            } else {
                (xr.start, HPos::Left)
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (x, *y),
                    small.pos(Pos::new(h, VPos::Bottom)),
                )))
                .map_err(err)?;
        }
        for (label, x) in &self.vlines {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(*x, yr.start), (*x, yr.end)],
                    6,
                    4,
                    grey.stroke_width(2),
                ))
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (*x, yr.end),
                    small.pos(Pos::new(HPos::Left, VPos::Top)),
                )))
                .map_err(err)?;
        }

        for s in &self.series {
            let c = color(s.color);
            match s.style {
                SeriesStyle::Line | SeriesStyle::Dashed => {
                    for seg in s.segments() {
                        if s.style == SeriesStyle::Line {
                            chart
                                .draw_series(LineSeries::new(seg, c.stroke_width(2)))
                                .map_err(err)?;
                        } else {
                            chart
                                .draw_series(DashedLineSeries::new(seg, 8, 5, c.stroke_width(2)))
                                .map_err(err)?;
                        }
                    }
                }
                SeriesStyle::Markers => {
                    let pts: Vec<(f64, f64)> = s.finite().collect();
                    let st = c.stroke_width(1);
                    let fill = c.filled();
                    match s.shape % 5 {
                        0 => chart.draw_series(
                            pts.iter()
                                .map(|&p| EmptyElement::at(p) + Circle::new((0, 0), 4, fill)),
                        ),
                        1 => {
                            chart.draw_series(pts.iter().map(|&p| {
                                EmptyElement::at(p) + TriangleMarker::new((0, 0), 5, fill)
                            }))
                        }
                        2 => chart.draw_series(pts.iter().map(|&p| {
                            EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], st)
                        })),
                        3 => chart.draw_series(pts.iter().map(|&p| {
                            EmptyElement::at(p) + Cross::new((0, 0), 4, c.stroke_width(2))
                        })),
                        _ => chart.draw_series(
                            pts.iter()
                                .map(|&p| EmptyElement::at(p) + Circle::new((0, 0), 4, st)),
                        ),
                    }
                    .map_err(err)?;
                }
            }
        }

        if !self.has_data() {
            let mid = |r: &Range<f64>, log: bool| {
                if log {
                    (r.start * r.end).sqrt()
                } else {
                    0.5 * (r.start + r.end)
                }
            };
            let style = TextStyle::from((FONT, 28).into_font())
                .color(&grey)
                .pos(Pos::new(HPos::Center, VPos::Center));
            chart
                .draw_series(std::iter::once(Text::new(
                    "no data",
                    (mid(&xr, self.x_log), mid(&yr, self.y_log)),
                    style,
                )))
                .map_err(err)?;
        }
        Ok(())
    }

    /// Legend and notes in the side panel (pixel coordinates).
    fn draw_panel(&self, panel: &DrawingArea<SVGBackend<'_>, Shift>) -> DrawResult {
        let text = TextStyle::from((FONT, 13).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        let mut y = 60;
        let x0 = 8;
        for s in self.series.iter().filter(|s| !s.label.is_empty()) {
            let c = color(s.color);
            match s.style {
                SeriesStyle::Line => panel
                    .draw(&PathElement::new(
                        vec![(x0, y), (x0 + 28, y)],
                        c.stroke_width(2),
                    ))
                    .map_err(err)?,
                SeriesStyle::Dashed => {
                    for k in 0..3 {
                        let a = x0 + k * 11;
                        panel
                            .draw(&PathElement::new(
                                vec![(a, y), (a + 7, y)],
                                c.stroke_width(2),
                            ))
                            .map_err(err)?;
                    }
                }
                SeriesStyle::Markers => {
                    let p = (x0 + 14, y);
                    let st = c.stroke_width(1);
                    let fill = c.filled();
                    match s.shape % 5 {
                        0 => panel.draw(&Circle::new(p, 4, fill)),
                        1 => panel.draw(&TriangleMarker::new(p, 5, fill)),
                        2 => panel.draw(&Rectangle::new(
                            [(p.0 - 4, p.1 - 4), (p.0 + 4, p.1 + 4)],
                            st,
                        )),
                        3 => panel.draw(&Cross::new(p, 4, c.stroke_width(2))),
                        _ => panel.draw(&Circle::new(p, 4, st)),
                    }
                    .map_err(err)?;
                }
            }
            let label = if s.finite().next().is_none() {
                format!("{} (no data)", s.label)
            } else {
                s.label.clone()
            };
            panel
                .draw(&Text::new(label, (x0 + 36, y), text.clone()))
                .map_err(err)?;
            y += 22;
        }
        if !self.notes.is_empty() {
            y += 10;
            for n in &self.notes {
                panel
                    .draw(&Text::new(n.clone(), (x0, y), text.clone()))
                    .map_err(err)?;
                y += 20;
            }
        }
        Ok(())
    }
}

/// Tick values of a log axis over `r` (positive): labelled ticks at
/// 1, 2, 5 × 10^k (only 10^k beyond three decades, all of 1…9 × 10^k within
/// one decade), grid lines at 1…9 × 10^k.
fn log_ticks(r: &Range<f64>) -> (Vec<f64>, Vec<f64>) {
    let (lo, hi) = (r.start, r.end);
    let decades = (hi / lo).log10();
    let mantissas: &[f64] = if decades > 3.0 {
        &[1.0]
    } else if decades > 1.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    };
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let mut bold = Vec::new();
    let mut light = Vec::new();
    for k in k0..=k1 {
        let p = 10f64.powi(k);
        for m in 1..10 {
            let v = m as f64 * p;
            if v >= lo && v <= hi {
                light.push(v);
                if mantissas.contains(&(m as f64)) {
                    bold.push(v);
                }
            }
        }
    }
    (bold, light)
}

/// Make a range safe for plotters: finite, increasing, positive on a log axis.
fn valid_range(r: Range<f64>, log: bool) -> Range<f64> {
    let (mut a, mut b) = (r.start, r.end);
    if !a.is_finite() || !b.is_finite() {
        return if log { 1e-3..1.0 } else { 0.0..1.0 };
    }
    if a > b {
        std::mem::swap(&mut a, &mut b);
    }
    if log {
        if b <= 0.0 {
            return 1e-3..1.0;
        }
        if a <= 0.0 {
            a = b * 1e-3;
        }
    }
    if a == b {
        return pad(Some((a, b)), log);
    }
    a..b
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parse the SVG and return all text content.
    fn texts(svg: &str) -> String {
        let doc =
            roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("invalid SVG: {e}\n{svg}"));
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        doc.descendants()
            .filter(|n| n.is_text())
            .filter_map(|n| n.text())
            .collect::<Vec<_>>()
            .join("\n")
    }

    fn assert_has(svg: &str, needles: &[&str]) {
        let t = texts(svg);
        for n in needles {
            assert!(t.contains(n), "SVG text lacks {n:?}:\n{t}");
        }
    }

    fn levels() -> Levels {
        Levels::from_case(&physics::Case::paper())
    }

    fn zs() -> Vec<f64> {
        (0..29)
            .map(|i| -0.007 + 0.002 * i as f64)
            .take_while(|z| *z < 0.05)
            .collect()
    }

    fn log_u(z: f64) -> f64 {
        0.1 * ((z + 0.0035).max(1e-4) / 1e-3).ln().max(0.0)
    }

    fn velocity_fig() -> ProfileFigure {
        let zr: Vec<f64> = (0..200)
            .map(|i| -0.008 + 0.058 * i as f64 / 199.0)
            .collect();
        let ur = zr.iter().map(|&z| log_u(z)).collect();
        let z = zs();
        let u = z.iter().map(|&z| 0.95 * log_u(z)).collect();
        ProfileFigure {
            subtitle: "test case".into(),
            reference: vec![Curve::new("1-D column", zr, ur)],
            sph: vec![
                Curve::new("SPH mixing length", z.clone(), u),
                Curve::new("SPH SPS", z, vec![0.3; 28]),
            ],
        }
    }

    #[test]
    fn fmt_num_cases() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(0.30000000000000004), "0.3");
        assert_eq!(fmt_num(-0.008), "-0.008");
        assert_eq!(fmt_num(0.05), "0.05");
        assert_eq!(fmt_num(1234.5), "1234");
        assert_eq!(fmt_num(1.5e-5), "1.5e-5");
        assert_eq!(fmt_num(2e5), "2e5");
        assert_eq!(fmt_num(f64::NAN), "NaN");
        assert_eq!(fmt_tick(-2.22e-16, &(-1.5..0.1)), "0");
        assert_eq!(fmt_tick(1e-4, &(0.0..1e-3)), "1e-4");
        let (bold, light) = log_ticks(&(1.5e-4..0.06));
        assert_eq!(bold.len(), 8); // 2e-4 5e-4 1e-3 2e-3 5e-3 0.01 0.02 0.05
        assert_eq!(light.len(), 8 + 9 + 6);
    }

    #[test]
    fn deviation_figure_has_bins_bands_and_levels() {
        let l = levels();
        let fig = ProfileFigure {
            subtitle: "test case".into(),
            reference: vec![
                Curve::new("target +5 %", vec![0.0, l.surface], vec![5.0, 5.0]),
                Curve::new("target −5 %", vec![0.0, l.surface], vec![-5.0, -5.0]),
            ],
            sph: vec![Curve::new(
                "SPH default scheme",
                vec![0.01, 0.03, 0.048],
                vec![1.0, -2.0, -9.8],
            )],
        };
        let svg = deviation_svg(&fig, &l).unwrap();
        assert_has(
            &svg,
            &[
                "(h) Velocity deviation",
                "target +5 %",
                "SPH default scheme",
                "(u_sph − u_1d)/u_1d (%)",
                "H − 2h",
                "surface H",
            ],
        );
        assert!(svg.contains("<circle"));
        // the roughness layer below the datum is not part of the column
        assert!(!texts(&svg).contains("bed z_b"));
    }

    #[test]
    fn velocity_figures_are_valid_svg_with_labels() {
        let fig = velocity_fig();
        let l = levels();
        for svg in [
            velocity_svg(&fig, &l).unwrap(),
            velocity_log_svg(&fig, &l).unwrap(),
        ] {
            assert_has(
                &svg,
                &[
                    "1-D column",
                    "SPH mixing length",
                    "SPH SPS",
                    "u (m/s)",
                    "test case",
                ],
            );
            assert!(!texts(&svg).contains("no data"));
        }
        let svg = velocity_svg(&fig, &l).unwrap();
        assert_has(
            &svg,
            &[
                "bed z_b = -0.008 m",
                "drag-zone top = 0.004 m",
                "datum z = 0",
                "H − 2h",
            ],
        );
        // 1-D line drawn as a polyline, SPH markers as circles
        assert!(svg.contains("<polyline"));
        assert!(svg.contains("<circle"));
        // the log plot drops the bed line (below z_m) but keeps the datum
        let svg = velocity_log_svg(&fig, &l).unwrap();
        let t = texts(&svg);
        assert!(!t.contains("bed z_b"), "{t}");
        assert!(t.contains("datum z = 0"));
        assert!(t.contains("z − z_m (m)"));
    }

    #[test]
    fn stress_and_plane_flux_figures() {
        let l = levels();
        let lin = Curve::sample("linear law ρgS0(H − z)", l.bed, l.surface, 50, &|z| {
            39.24 * (0.05 - z)
        });
        let z = zs();
        let turb = z.iter().map(|z| 30.0 * (0.05 - z)).collect::<Vec<_>>();
        let fig = StressFigure {
            subtitle: String::new(),
            linear_law: Some(lin.clone()),
            reference: vec![Curve::new("1-D τ_turb", z.clone(), turb.clone())],
            sph: vec![
                Curve::new("SPH τ_model", z.clone(), turb.clone()),
                Curve::new("SPH −ρ⟨u′w′⟩ <resolved>", z.clone(), vec![0.1; z.len()]),
            ],
        };
        let svg = stress_svg(&fig, &l).unwrap();
        assert_has(
            &svg,
            &[
                "linear law ρgS0(H − z)",
                "1-D τ_turb",
                "SPH τ_model",
                "SPH −ρ⟨u′w′⟩ <resolved>",
                "τ (Pa)",
            ],
        );

        let comp = |name: &str, f: f64| {
            Curve::new(
                name,
                z.clone(),
                z.iter().map(|z| f * 39.24 * (0.05 - z)).collect(),
            )
        };
        let fig = PlaneFluxFigure {
            subtitle: "d_p = 4 mm".into(),
            linear_law: Some(lin),
            reference_total: None,
            components: vec![
                comp("pressure pairs", 0.3),
                comp("laminar", 0.05),
                comp("turbulent model", 0.55),
                comp("resolved", 0.1),
            ],
            total: Some(comp("total", 1.0)),
        };
        let svg = plane_flux_svg(&fig, &l).unwrap();
        assert_has(
            &svg,
            &[
                "pressure pairs",
                "laminar",
                "turbulent model",
                "resolved",
                "total",
                "(g) Plane-flux",
            ],
        );
    }

    #[test]
    fn drag_and_mixing_length_figures() {
        let case = physics::Case::paper();
        let l = Levels::from_case(&case);
        let drag = case.drag();
        let d1 = Curve::sample("1-D drag", l.bed, l.surface, 100, &|z| {
            drag.acceleration(z, 0.1)
        });
        let fig = ProfileFigure {
            subtitle: String::new(),
            reference: vec![d1],
            sph: vec![Curve::new(
                "SPH drag",
                zs(),
                zs().iter().map(|&z| drag.acceleration(z, 0.09)).collect(),
            )],
        };
        let svg = drag_svg(&fig, &l).unwrap();
        assert_has(
            &svg,
            &["1-D drag", "SPH drag", "τ_d/ρ (m/s²)", "drag-zone top"],
        );
        assert!(!texts(&svg).contains("surface H"));

        let closure = case.closure();
        let fig = ProfileFigure {
            subtitle: String::new(),
            reference: vec![
                Curve::sample("Nezu–Rodi l_m", l.bed, l.surface, 100, &|z| {
                    closure.length(z)
                }),
                Curve::new("SPS C_sΔ", vec![l.bed, l.surface], vec![3e-4, 3e-4]),
            ],
            sph: vec![],
        };
        let svg = mixing_length_svg(&fig, &l).unwrap();
        assert_has(
            &svg,
            &["Nezu–Rodi l_m", "SPS C_sΔ", "l_m (m)", "z_m = -0.0035 m"],
        );
    }

    #[test]
    fn discharge_and_time_series() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
        let q1 = t.iter().map(|t| 0.01 * (1.0 - (-t).exp())).collect();
        let q2 = t.iter().map(|t| 0.011 * (1.0 - (-t).exp())).collect();
        let fig = DischargeFigure {
            subtitle: "quick".into(),
            runs: vec![
                TimeSeries::new("SPH mixing length", t.clone(), q1),
                TimeSeries::new("SPH SPS", t, q2),
            ],
            reference_q: Some(0.0105),
            average_from: Some(5.0),
        };
        let svg = discharge_svg(&fig).unwrap();
        assert_has(
            &svg,
            &[
                "SPH mixing length",
                "SPH SPS",
                "1-D q = 0.0105 m²/s",
                "averaging from t = 5 s",
                "q (m²/s)",
                "t (s)",
            ],
        );
    }

    #[test]
    fn convergence_plot_reports_order() {
        let dp = vec![0.004, 0.002, 0.001];
        let plot = ConvergencePlot {
            title: "Convergence".into(),
            series: vec![
                ConvergenceSeries {
                    label: "E_u".into(),
                    dp: dp.clone(),
                    err: dp.iter().map(|d| 5.0 * d * d).collect(),
                },
                ConvergenceSeries {
                    label: "E_τ".into(),
                    dp: dp.clone(),
                    err: dp.iter().map(|d| 20.0 * d).collect(),
                },
                ConvergenceSeries {
                    label: "broken".into(),
                    dp: vec![0.004],
                    err: vec![f64::NAN],
                },
            ],
            reference_slopes: vec![1.0, 2.0],
        };
        let svg = convergence_svg(&plot).unwrap();
        assert_has(
            &svg,
            &[
                "E_u (p = 2.00)",
                "E_τ (p = 1.00)",
                "broken (order n/a)",
                "reference slope 1",
                "reference slope 2",
                "d_p (m)",
            ],
        );
    }

    #[test]
    fn nan_and_empty_inputs_do_not_panic() {
        let l = levels();
        let nan = ProfileFigure {
            subtitle: String::new(),
            reference: vec![Curve::new(
                "1-D nan",
                vec![f64::NAN, 0.01],
                vec![0.1, f64::NAN],
            )],
            sph: vec![Curve::new(
                "SPH inf",
                vec![0.0, 0.01, 0.02],
                vec![f64::INFINITY, f64::NEG_INFINITY, f64::NAN],
            )],
        };
        let empty = ProfileFigure::default();
        for fig in [&nan, &empty] {
            for svg in [
                velocity_svg(fig, &l).unwrap(),
                velocity_log_svg(fig, &l).unwrap(),
                drag_svg(fig, &l).unwrap(),
                mixing_length_svg(fig, &l).unwrap(),
            ] {
                assert_has(&svg, &["no data"]);
            }
        }
        assert_has(
            &velocity_svg(&nan, &l).unwrap(),
            &["1-D nan (no data)", "SPH inf (no data)"],
        );
        assert_has(
            &stress_svg(&StressFigure::default(), &l).unwrap(),
            &["no data"],
        );
        assert_has(
            &plane_flux_svg(&PlaneFluxFigure::default(), &l).unwrap(),
            &["no data"],
        );
        assert_has(
            &discharge_svg(&DischargeFigure::default()).unwrap(),
            &["no data"],
        );
        let fig = DischargeFigure {
            subtitle: String::new(),
            runs: vec![TimeSeries::new(
                "run",
                vec![0.0, f64::NAN, 2.0],
                vec![f64::NAN, 1.0, 2.0],
            )],
            reference_q: Some(f64::NAN),
            average_from: Some(f64::INFINITY),
        };
        assert_has(&discharge_svg(&fig).unwrap(), &["run", "not finite"]);
        let conv = ConvergencePlot {
            title: "c".into(),
            series: vec![],
            reference_slopes: vec![2.0],
        };
        assert_has(&convergence_svg(&conv).unwrap(), &["no data"]);
        // mismatched lengths are truncated, a single point still plots
        let mut p = ProfilePlot::new("one point", "x", "z (m)");
        p.series.push(ProfileSeries::markers(
            "single",
            vec![0.01, 0.02, 0.03],
            vec![1.0],
        ));
        p.z_axis = ZAxis::Log { offset: 0.0 };
        let svg = profile_svg(&p).unwrap();
        assert_has(&svg, &["single"]);
        assert!(!texts(&svg).contains("no data"));
    }

    #[test]
    fn line_breaks_at_nan() {
        let count = |values: Vec<f64>| {
            let mut p = ProfilePlot::new("gap", "x", "z");
            p.series.push(
                ProfileSeries::line("gappy", vec![0.0, 1.0, 2.0, 3.0, 4.0], values).with_color(1),
            );
            let svg = profile_svg(&p).unwrap();
            texts(&svg);
            // polylines in the series colour: line segments + 1 legend sample
            svg.lines()
                .filter(|l| l.starts_with("<polyline") && l.contains("stroke=\"#0072B2\""))
                .count()
        };
        assert_eq!(count(vec![0.0, 1.0, 2.0, 3.0, 4.0]), 2);
        assert_eq!(count(vec![0.0, 1.0, f64::NAN, 3.0, 4.0]), 3);
    }

    #[test]
    fn save_is_atomic_and_readable() {
        let dir =
            std::env::temp_dir().join(format!("roughbed-verify-plots-{}", std::process::id()));
        let path = dir.join("a.svg");
        let svg = velocity_svg(&velocity_fig(), &levels()).unwrap();
        save_svg(&path, &svg).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), svg);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
