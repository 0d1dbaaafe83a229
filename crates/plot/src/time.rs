//! The time-series plot: values against t (s) of several runs, a
//! horizontal reference value drawn dashed across them, and labelled
//! vertical lines at times.

use crate::chart::{span, Chart, PlotError};
use crate::series::{RefLine, Series, Style};

/// A time-series plot, e.g. q(t) of several runs.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeriesPlot {
    /// Figure title.
    pub title: String,
    /// y-axis label with unit, e.g. "q (m²/s)".
    pub y_label: String,
    /// Runs (x = t in s), drawn as solid lines in palette colours 1, 2, …
    /// (black is the reference's); their own style and colour are not used.
    pub series: Vec<Series>,
    /// A reference value, drawn as a dashed black series spanning the runs'
    /// times (and in the legend); a non-finite value is a note instead.
    pub reference: Option<RefLine>,
    /// Vertical lines at times (s), e.g. the start of an averaging window;
    /// non-finite ones are not drawn.
    pub marks: Vec<RefLine>,
}

impl TimeSeriesPlot {
    /// The plot as an SVG document.
    pub fn svg(&self) -> Result<String, PlotError> {
        let mut series: Vec<Series> = self
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| Series {
                style: Style::Line,
                color: Some(1 + i),
                ..s.clone()
            })
            .collect();
        let mut notes = Vec::new();
        if let Some(RefLine { label, at: q }) = &self.reference {
            if q.is_finite() {
                let (t0, t1) = span(self.series.iter().flat_map(|s| s.x.iter().copied()), false)
                    .unwrap_or((0.0, 1.0));
                let level = Series::new(label.clone(), vec![t0, t1], vec![*q, *q], Style::Dashed);
                series.insert(0, level.with_color(0));
            } else {
                notes.push(format!("{label}: not finite"));
            }
        }
        Chart {
            series,
            vlines: self
                .marks
                .iter()
                .filter(|m| m.at.is_finite())
                .cloned()
                .collect(),
            notes,
            ..Chart::new(&self.title, "t (s)", &self.y_label)
        }
        .svg()
    }
}
