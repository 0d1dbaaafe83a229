//! The refinement figure of `roughbed converge`: relative errors against
//! the particle spacing on log–log axes, each series labelled with its
//! observed order ([`metrics::observed_order`]), with reference slopes.

use plot::num::fmt_num;
use plot::{Chart, PlotError, Series, Style};

use crate::metrics;

/// A log–log convergence plot.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergencePlot {
    /// Figure title.
    pub title: String,
    /// Errors (-, y) of one quantity at the particle spacings d_p (m, x);
    /// each is drawn as a line with markers in palette colour 1, 2, … (its
    /// own style and colour are not used), its legend entry with the
    /// observed order "(p = …)" when it can be computed.
    pub series: Vec<Series>,
    /// Slopes of reference lines drawn through the first series (e.g. `[1.0, 2.0]`).
    pub reference_slopes: Vec<f64>,
}

/// Whether a log–log axis can show the point (d, e).
fn shown(d: f64, e: f64) -> bool {
    d.is_finite() && e.is_finite() && d > 0.0 && e > 0.0
}

/// Render a [`ConvergencePlot`] (log–log, error against d_p) to SVG.
pub fn convergence_svg(plot: &ConvergencePlot) -> Result<String, PlotError> {
    let mut series = Vec::new();
    let mut notes = Vec::new();
    for (i, s) in plot.series.iter().enumerate() {
        let label = match metrics::observed_order(&s.x, &s.y) {
            Ok(o) => {
                let pairs: Vec<String> = o.pairwise.iter().map(|p| format!("{p:.2}")).collect();
                notes.push(format!("{}: pairwise p = {}", s.label, pairs.join(", ")));
                format!("{} (p = {:.2})", s.label, o.order)
            }
            Err(_) => format!("{} (order n/a)", s.label),
        };
        let (x, y): (Vec<f64>, Vec<f64>) =
            s.x.iter()
                .zip(&s.y)
                .map(|(&d, &e)| {
                    if shown(d, e) {
                        (d, e)
                    } else {
                        (f64::NAN, f64::NAN)
                    }
                })
                .unzip();
        // A line through the points (not in the legend) and the markers on
        // it, in one colour.
        series.push(Series::line("", x.clone(), y.clone()).with_color(1 + i));
        series.push(Series::markers(label, x, y).with_color(1 + i));
    }
    // Reference slopes through the geometric centre of the first series.
    let anchor = plot.series.first().and_then(|s| {
        let pts: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .map(|(&d, &e)| (d, e))
                .filter(|&(d, e)| shown(d, e))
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
            series.push(
                Series::new(
                    format!("reference slope {}", fmt_num(p)),
                    vec![dmin, dmax],
                    vec![f(dmin), f(dmax)],
                    Style::Dashed,
                )
                .with_color([7, 4, 6, 5][k % 4]),
            );
        }
    }
    Chart {
        x_log: true,
        y_log: true,
        series,
        notes,
        ..Chart::new(&plot.title, "d_p (m)", "relative error (-)")
    }
    .svg()
}
