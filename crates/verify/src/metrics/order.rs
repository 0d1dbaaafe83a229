//! Convergence under refinement: the observed order, eq (4.3), and whether
//! errors decrease.

use super::{check_finite, check_len, MetricError};

/// Least-squares line y = intercept + slope·x.
fn fit_line(x: &[f64], y: &[f64], what: &'static str) -> Result<(f64, f64), MetricError> {
    physics::numeric::fit_line(x, y).ok_or(MetricError::Degenerate { what })
}

/// Observed order of convergence of errors under refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservedOrder {
    /// Least-squares slope p of ln E against ln d_p (-), eq (4.3).
    pub order: f64,
    /// Fitted constant C of E ≈ C d_p^p (units of E / m^p).
    pub constant: f64,
    /// Order between successive resolutions, in input order
    /// (`pairwise[i]` from points i and i + 1; entries whose two d_p are equal
    /// are omitted).
    pub pairwise: Vec<f64>,
}

/// Observed order, eq (4.3), of errors `err` at spacings `dp` (m).
///
/// Errors when fewer than two points, lengths differ, or a value is not
/// finite and positive. For `err = C dp²` it returns order 2.
pub fn observed_order(dp: &[f64], err: &[f64]) -> Result<ObservedOrder, MetricError> {
    check_len("err (vs dp)", err.len(), dp.len())?;
    if dp.len() < 2 {
        return Err(MetricError::Empty {
            what: "observed order needs at least two resolutions",
        });
    }
    check_finite("dp", dp)?;
    check_finite("err", err)?;
    for (what, v) in [("dp", dp), ("err", err)] {
        if let Some(index) = v.iter().position(|&x| x <= 0.0) {
            return Err(MetricError::NotPositive {
                what,
                index,
                value: v[index],
            });
        }
    }
    let lx: Vec<f64> = dp.iter().map(|x| x.ln()).collect();
    let ly: Vec<f64> = err.iter().map(|x| x.ln()).collect();
    let (order, intercept) = fit_line(&lx, &ly, "observed order (all dp equal)")?;
    let pairwise = lx
        .windows(2)
        .zip(ly.windows(2))
        .filter(|(x, _)| x[0] != x[1])
        .map(|(x, y)| (y[0] - y[1]) / (x[0] - x[1]))
        .collect();
    Ok(ObservedOrder {
        order,
        constant: intercept.exp(),
        pairwise,
    })
}

/// True when every error is finite and strictly smaller than the one before
/// it — errors listed in refinement order (coarsest first). A single finite
/// error is trivially decreasing; an empty slice is not.
pub fn decreasing(err: &[f64]) -> bool {
    !err.is_empty() && err.iter().all(|e| e.is_finite()) && err.windows(2).all(|w| w[1] < w[0])
}
