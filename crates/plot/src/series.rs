//! The one series type of every plot: a named curve of (x, y) points with
//! its style and colour, and the labelled reference lines drawn across a
//! plot.

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Solid line (a 1-D reference, an analytic law).
    Line,
    /// Dashed line (a secondary reference, e.g. the linear shear law).
    Dashed,
    /// Markers only (SPH bins, measurements); the k-th marker series of a
    /// chart gets the k-th of five marker shapes.
    Markers,
}

/// A named curve: `y[i]` against `x[i]` in axis units. A non-finite value
/// breaks a line there (and is not drawn); lengths that do not match are
/// truncated to the shorter. In a profile plot x is the quantity and y the
/// height z.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; empty = not in the legend.
    pub label: String,
    /// Horizontal coordinates.
    pub x: Vec<f64>,
    /// Vertical coordinates.
    pub y: Vec<f64>,
    /// Line, dashed line or markers.
    pub style: Style,
    /// Palette index (Okabe–Ito, 0 is black); `None` uses the series'
    /// position in its plot.
    pub color: Option<usize>,
}

impl Series {
    /// A series with an automatic colour.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, style: Style) -> Self {
        Series {
            label: label.into(),
            x,
            y,
            style,
            color: None,
        }
    }

    /// A solid line.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self::new(label, x, y, Style::Line)
    }

    /// Markers.
    pub fn markers(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self::new(label, x, y, Style::Markers)
    }

    /// A profile line x = `f(y)` sampled at `n` ≥ 2 evenly spaced heights y
    /// in `[y0, y1]`.
    pub fn sample_profile(
        label: impl Into<String>,
        y0: f64,
        y1: f64,
        n: usize,
        f: &dyn Fn(f64) -> f64,
    ) -> Self {
        let n = n.max(2);
        let y: Vec<f64> = (0..n)
            .map(|i| y0 + (y1 - y0) * i as f64 / (n - 1) as f64)
            .collect();
        let x = y.iter().map(|&y| f(y)).collect();
        Self::line(label, x, y)
    }

    /// The same series with palette colour `i`.
    pub fn with_color(mut self, i: usize) -> Self {
        self.color = Some(i);
        self
    }

    /// The same series with another style.
    pub fn with_style(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    /// The (x, y) pairs.
    pub(crate) fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.x.iter().zip(&self.y).map(|(&x, &y)| (x, y))
    }

    /// The finite points.
    pub(crate) fn finite(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.points()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    }

    /// Runs of consecutive finite points.
    pub(crate) fn segments(&self) -> Vec<Vec<(f64, f64)>> {
        let mut out = vec![Vec::new()];
        for (x, y) in self.points() {
            if x.is_finite() && y.is_finite() {
                out.last_mut().expect("non-empty").push((x, y));
            } else if !out.last().expect("non-empty").is_empty() {
                out.push(Vec::new());
            }
        }
        out.retain(|s| !s.is_empty());
        out
    }

    /// The same series with each point mapped by `f`, a point `f` maps to
    /// `None` as a break.
    pub(crate) fn map_points(&self, f: impl Fn(f64, f64) -> Option<(f64, f64)>) -> Series {
        let (x, y) = self
            .points()
            .map(|(x, y)| f(x, y).unwrap_or((f64::NAN, f64::NAN)))
            .unzip();
        Series {
            label: self.label.clone(),
            x,
            y,
            style: self.style,
            color: self.color,
        }
    }
}

/// A labelled reference line across a plot: horizontal at y = `at`, or
/// vertical at x = `at`.
#[derive(Debug, Clone, PartialEq)]
pub struct RefLine {
    /// Text drawn next to the line.
    pub label: String,
    /// Where the line crosses its axis (axis units).
    pub at: f64,
}

impl RefLine {
    /// A reference line.
    pub fn new(label: impl Into<String>, at: f64) -> Self {
        RefLine {
            label: label.into(),
            at,
        }
    }
}
