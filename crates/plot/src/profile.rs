//! The profile plot: a quantity (x) against the height z (y), any number
//! of [`Series`] (x = the quantity, y = z), an optional log-z axis
//! ([`ZAxis::Log`]) and horizontal [`RefLine`]s at heights.

use crate::chart::{Chart, PlotError};
use crate::series::{RefLine, Series};

/// Vertical axis of a profile plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ZAxis {
    /// z on a linear axis.
    Linear,
    /// z − `offset` on a logarithmic axis (a log-law plot); points with
    /// z ≤ offset are not drawn.
    Log {
        /// Subtracted from z before the logarithm, e.g. z_m.
        offset: f64,
    },
}

/// A profile plot: quantity on x, z on y.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfilePlot {
    /// Figure title.
    pub title: String,
    /// x-axis label with unit, e.g. "u (m/s)".
    pub x_label: String,
    /// z-axis label with unit, e.g. "z (m)".
    pub z_label: String,
    /// Curves (x = the quantity, y = z), drawn in order (the legend follows
    /// the same order).
    pub series: Vec<Series>,
    /// Horizontal reference lines at heights z (bed level, drag-zone top, …).
    pub ref_lines: Vec<RefLine>,
    /// Linear or log z axis.
    pub z_axis: ZAxis,
    /// Fixed x range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed z range (before any log offset); `None` fits the data and the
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

    /// The plot as an SVG document.
    pub fn svg(&self) -> Result<String, PlotError> {
        let offset = match self.z_axis {
            ZAxis::Linear => None,
            ZAxis::Log { offset } => Some(offset),
        };
        let map_z = |z: f64| match offset {
            Some(o) => z - o,
            None => z,
        };
        let z_ok = |z: f64| {
            offset.is_none_or(|o| z - o > 0.0)
                && self
                    .z_range
                    .is_none_or(|(lo, hi)| z >= lo.min(hi) && z <= lo.max(hi))
        };
        let series = self
            .series
            .iter()
            .map(|s| {
                s.map_points(|x, z| {
                    (x.is_finite() && z.is_finite() && z_ok(z)).then(|| (x, map_z(z)))
                })
            })
            .collect();
        let hlines = self
            .ref_lines
            .iter()
            .filter(|r| r.at.is_finite() && z_ok(r.at))
            .map(|r| RefLine::new(r.label.clone(), map_z(r.at)))
            .collect();
        Chart {
            y_log: offset.is_some(),
            series,
            hlines,
            x_range: self.x_range,
            y_range: self.z_range.map(|(a, b)| (map_z(a), map_z(b))),
            include_zero_x: self.include_zero,
            ..Chart::new(&self.title, &self.x_label, &self.z_label)
        }
        .svg()
    }
}
