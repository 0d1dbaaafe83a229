//! The chart layer of the figures (docs/architecture.md): one `Chart` —
//! titled axes (linear or logarithmic, with 1-2-5 log ticks), series drawn
//! as lines, dashed lines or markers, labelled horizontal and vertical
//! reference lines, and a side panel with the legend and notes — rendered
//! to an SVG document with `plotters`; the compact number format of ticks
//! and labels (`fmt_num`); and [`save_svg`], the atomic write.
//!
//! Inputs are in axis coordinates; a non-finite point breaks a line, and a
//! chart without any finite point still renders, with axes, legend and the
//! words "no data". Colours are the Okabe–Ito palette by index (0 is
//! black); marker shapes cycle so that series stay distinct in grey-scale
//! print. The plot kinds built on it are in [`crate::plots`].
//!
//! One file of about 600 lines on purpose: the axes, ticks, legend panel
//! and number format are the one layout of a chart and change together.

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use thiserror::Error;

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
pub(crate) struct Drawn {
    /// Legend text; empty = not in the legend.
    pub(crate) label: String,
    pub(crate) points: Vec<(f64, f64)>,
    pub(crate) style: SeriesStyle,
    /// Palette index.
    pub(crate) color: usize,
    /// Marker shape index (cycles through five).
    pub(crate) shape: usize,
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

/// One chart: the plot area with its axes and a side panel with the
/// legend and notes.
pub(crate) struct Chart {
    pub(crate) title: String,
    pub(crate) x_label: String,
    pub(crate) y_label: String,
    pub(crate) x_log: bool,
    pub(crate) y_log: bool,
    /// Drawn in order; the legend follows the same order.
    pub(crate) series: Vec<Drawn>,
    /// (label, y)
    pub(crate) hlines: Vec<(String, f64)>,
    /// (label, x)
    pub(crate) vlines: Vec<(String, f64)>,
    /// Lines of text below the legend.
    pub(crate) notes: Vec<String>,
    /// Fixed ranges; `None` fits the data (and the reference lines).
    pub(crate) x_range: Option<(f64, f64)>,
    pub(crate) y_range: Option<(f64, f64)>,
    /// Extend the fitted x range to include 0.
    pub(crate) include_zero_x: bool,
}

/// Pairs of `x` and `y`, a non-finite one as (NaN, NaN) (a break).
pub(crate) fn finite_pairs(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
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
pub(crate) fn span(v: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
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
    /// The chart as an SVG document.
    pub(crate) fn render(&self) -> Result<String, PlotError> {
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
}
