//! The plot kinds of the studies and the CLI, drawn with the chart layer of
//! [`crate::chart`] (docs/usage.md §3): every function returns the SVG
//! document as a `String` ([`crate::chart::save_svg`] writes it). Inputs
//! are plain vectors: non-finite values are skipped (a line is broken
//! there), lengths that do not match are truncated to the shorter, and a
//! plot without any finite point still renders, with axes, legend and the
//! words "no data".
//!
//! * [`profile_svg`] — generic profile plot, quantity (x) against z (y), any
//!   number of [`ProfileSeries`] drawn as lines (1-D reference) or markers
//!   (SPH), optional log-z axis ([`ZAxis::Log`]), horizontal [`RefLine`]s;
//! * [`time_series_svg`] — q(t) of several runs with the 1-D value and the
//!   start of the averaging window;
//! * [`convergence_svg`] — log–log error against d_p with the observed order
//!   and a reference slope.
//!
//! The report figures (a)–(h) are recipes over these in [`crate::figures`].
//! Colours are the Okabe–Ito palette by series index (index 0 is black: put
//! the 1-D reference first, or set [`ProfileSeries::color`]).

use crate::chart::{finite_pairs, fmt_num, span, Chart, Drawn, PlotError, SeriesStyle};
use crate::metrics;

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
