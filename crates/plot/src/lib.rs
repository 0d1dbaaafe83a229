//! SVG charts of roughbed, for the CLI (`rating`, `calibrate`) and the
//! verification figures: one series type ([`Series`], drawn as a line,
//! dashed line or markers by its [`Style`]), the plot kinds built on the
//! chart layer, and the compact number format.
//!
//! * [`ProfilePlot`] — a quantity against the height z, optional log-z axis
//!   ([`ZAxis::Log`]), horizontal [`RefLine`]s at levels;
//! * [`TimeSeriesPlot`] — values of several runs against t, a reference
//!   value, vertical marks;
//! * [`Chart`] — the chart layer under both (`plotters`): linear or log
//!   axes with 1-2-5 log ticks, reference lines, a side panel with the
//!   legend and notes; plots of another kind (the verification's log–log
//!   convergence plot) are a `Chart` filled directly;
//! * [`num`] — [`num::fmt_num`], the number format of ticks, labels and the
//!   verification reports.
//!
//! Every plot returns the SVG document as a `String`; writing it is the
//! caller's. Inputs are plain vectors: non-finite values are not drawn (a
//! line is broken there), lengths that do not match are truncated to the
//! shorter, and a plot without any finite point still renders, with axes,
//! legend and the words "no data". Colours are the Okabe–Ito palette by
//! series position unless a series sets its own (index 0 is black); marker
//! shapes cycle so that series stay distinct in grey-scale print.

mod chart;
pub mod num;
mod profile;
mod series;
mod time;

pub use chart::{Chart, PlotError};
pub use profile::{ProfilePlot, ZAxis};
pub use series::{RefLine, Series, Style};
pub use time::TimeSeriesPlot;
