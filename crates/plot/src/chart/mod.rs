//! The chart layer: one [`Chart`] — titled axes (linear or logarithmic,
//! with 1-2-5 log ticks), [`Series`] drawn as lines, dashed lines or
//! markers, labelled horizontal and vertical [`RefLine`]s, and a side panel
//! with the legend and notes — rendered to an SVG document with
//! `plotters`.
//!
//! Inputs are in axis coordinates; a non-finite point breaks a line, and a
//! chart without any finite point still renders, with axes, legend and the
//! words "no data". Parts: `axes` (ranges, log ticks, tick labels),
//! `plot_area` (grid, reference lines, series), `legend` (the side panel),
//! `style` (size, font, palette).

mod axes;
mod legend;
mod plot_area;
mod style;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::series::{RefLine, Series, Style};

pub(crate) use axes::span;
use style::{HEIGHT, PANEL, WIDTH};

/// Why a chart could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// plotters failed while drawing (a bug or an impossible layout).
    #[error("drawing {title:?} failed: {message}")]
    Draw {
        /// Title of the figure.
        title: String,
        /// The plotters error.
        message: String,
    },
}

/// One chart: the plot area with its axes and a side panel with the
/// legend and notes.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Caption above the plot area.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Logarithmic x axis (non-positive x are not drawn).
    pub x_log: bool,
    /// Logarithmic y axis (non-positive y are not drawn).
    pub y_log: bool,
    /// Drawn in order; the legend follows the same order.
    pub series: Vec<Series>,
    /// Horizontal reference lines (at y), dashed grey with their labels.
    pub hlines: Vec<RefLine>,
    /// Vertical reference lines (at x), dashed grey with their labels.
    pub vlines: Vec<RefLine>,
    /// Lines of text below the legend.
    pub notes: Vec<String>,
    /// Fixed x range; `None` fits the data (and the vertical lines).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` fits the data (and the horizontal lines).
    pub y_range: Option<(f64, f64)>,
    /// Extend the fitted x range to include 0.
    pub include_zero_x: bool,
}

/// A series as drawn: its palette colour and marker shape resolved.
pub(super) struct Drawn<'a> {
    pub(super) series: &'a Series,
    pub(super) color: RGBColor,
    /// Marker shape index (the k-th marker series of the chart has shape k).
    pub(super) shape: usize,
}

type DrawResult = Result<(), String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

impl Chart {
    /// A chart with linear axes fitted to the data and nothing on it.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_log: false,
            y_log: false,
            series: Vec::new(),
            hlines: Vec::new(),
            vlines: Vec::new(),
            notes: Vec::new(),
            x_range: None,
            y_range: None,
            include_zero_x: false,
        }
    }

    /// The chart as an SVG document.
    pub fn svg(&self) -> Result<String, PlotError> {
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

    /// The series in drawing order with their colour (the series' own, else
    /// its position) and marker shape.
    fn drawn(&self) -> Vec<Drawn<'_>> {
        let mut markers = 0;
        self.series
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let shape = if s.style == Style::Markers {
                    markers += 1;
                    markers - 1
                } else {
                    0
                };
                Drawn {
                    series: s,
                    color: style::color(s.color.unwrap_or(i)),
                    shape,
                }
            })
            .collect()
    }

    fn draw(&self, root: &DrawingArea<SVGBackend<'_>, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(err)?;
        let (plot_area, panel) = root.split_horizontally(WIDTH - PANEL);

        let xs = span(
            self.series
                .iter()
                .flat_map(|s| s.finite().map(|p| p.0))
                .chain(self.vlines.iter().map(|v| v.at))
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
                .chain(self.hlines.iter().map(|h| h.at)),
            self.y_log,
        );
        let xr = axes::axis_range(self.x_range, xs, self.x_log);
        let yr = axes::axis_range(self.y_range, ys, self.y_log);
        let drawn = self.drawn();
        plot_area::draw(self, &drawn, &plot_area, xr, yr)?;
        legend::draw(self, &drawn, &panel)?;
        root.present().map_err(err)
    }
}
