//! Rating curves (stage–discharge relations): the steady column solved at
//! many depths, or the normal depth for many discharges, in parallel.
//!
//! Entry points: [`rating_curve`] (depths → q and the design numbers),
//! [`rating_for_discharges`] (discharges → normal depths), [`depth_points`]
//! (a depth range by count or step). Every point is an independent steady
//! solve ([`crate::solve_steady`], docs/column.md §2–3) on the case's grid
//! settings, so a point of a rating curve is bit-identical to
//! `roughbed column --depth H`; rayon spreads the points over the threads.

use physics::Case;
use rayon::prelude::*;
use serde::Serialize;

use crate::error::ColumnError;
use crate::inverse::{min_depth, normal_depth, MAX_DEPTH};
use crate::steady::{solve_steady, Summary};

/// One point of a rating curve: the design numbers of the steady solution
/// at free-surface level `depth` (docs/column.md §4 defines each).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RatingPoint {
    /// H (m): free-surface level above the datum.
    pub depth: f64,
    /// q (m²/s): discharge per unit width over z_b..H.
    pub q: f64,
    /// U (m/s): mean velocity over max(z_b, 0)..H.
    #[serde(rename = "U")]
    pub u_mean: f64,
    /// u* (m/s): shear velocity at the bed, sqrt(g S0 (H − z_b)).
    pub u_star: f64,
    /// Fr = U / sqrt(g h) (-).
    pub froude: f64,
    /// Darcy–Weisbach f = 8 (u*_datum / U)² (-).
    pub f: f64,
    /// Chézy C = U / sqrt(h S0) (m^0.5/s).
    pub chezy: f64,
    /// Manning n = h^(2/3) S0^(1/2) / U (s/m^(1/3)).
    pub manning: f64,
    /// u(H) (m/s): surface velocity.
    pub u_surface: f64,
}

impl RatingPoint {
    /// The rating-curve columns of a steady summary.
    pub fn from_summary(s: &Summary) -> RatingPoint {
        RatingPoint {
            depth: s.depth,
            q: s.q,
            u_mean: s.u_mean,
            u_star: s.u_star,
            froude: s.froude,
            f: s.f,
            chezy: s.chezy,
            manning: s.manning,
            u_surface: s.u_surface,
        }
    }
}

/// Header of [`to_csv`] ([`physics::table`]: `name_in_unit`; the names are
/// those of the JSON points with the unit added).
pub const CSV_HEADER: &str = "depth_in_m,q_in_m2_per_s,U_in_m_per_s,u_star_in_m_per_s,froude,f,\
                              chezy_in_m1_2_per_s,manning_in_s_per_m1_3,u_surface_in_m_per_s";

/// One row of [`to_csv`]: a [`RatingPoint`] with the units in the header.
#[derive(Debug, Default, Serialize)]
struct RatingCsvRow {
    /// H (m)
    #[serde(rename = "depth_in_m", serialize_with = "physics::table::e9")]
    depth: f64,
    /// q (m²/s)
    #[serde(rename = "q_in_m2_per_s", serialize_with = "physics::table::e9")]
    q: f64,
    /// U (m/s)
    #[serde(rename = "U_in_m_per_s", serialize_with = "physics::table::e9")]
    u_mean: f64,
    /// u* (m/s)
    #[serde(rename = "u_star_in_m_per_s", serialize_with = "physics::table::e9")]
    u_star: f64,
    /// Fr (-)
    #[serde(serialize_with = "physics::table::e9")]
    froude: f64,
    /// Darcy f (-)
    #[serde(serialize_with = "physics::table::e9")]
    f: f64,
    /// Chézy C (m^0.5/s)
    #[serde(rename = "chezy_in_m1_2_per_s", serialize_with = "physics::table::e9")]
    chezy: f64,
    /// Manning n (s/m^(1/3))
    #[serde(
        rename = "manning_in_s_per_m1_3",
        serialize_with = "physics::table::e9"
    )]
    manning: f64,
    /// u(H) (m/s)
    #[serde(rename = "u_surface_in_m_per_s", serialize_with = "physics::table::e9")]
    u_surface: f64,
}

/// The rating curve as CSV with the header [`CSV_HEADER`], one row per point.
pub fn to_csv(points: &[RatingPoint]) -> String {
    let rows: Vec<RatingCsvRow> = points
        .iter()
        .map(|p| RatingCsvRow {
            depth: p.depth,
            q: p.q,
            u_mean: p.u_mean,
            u_star: p.u_star,
            froude: p.froude,
            f: p.f,
            chezy: p.chezy,
            manning: p.manning,
            u_surface: p.u_surface,
        })
        .collect();
    physics::table::to_csv(&rows)
}

/// Why one point of a rating curve failed: which point, its input (depth
/// or discharge) and the column error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{what} {input} {unit} (point {number} of {count}): {error}", number = index + 1)]
pub struct PointError {
    /// 0-based index of the point.
    pub index: usize,
    /// Number of points requested.
    pub count: usize,
    /// "depth" or "discharge".
    pub what: &'static str,
    /// Unit of `input`.
    pub unit: &'static str,
    /// The point's input value.
    pub input: f64,
    /// What went wrong there.
    #[source]
    pub error: ColumnError,
}

/// Allowed free-surface levels of `case` (m): above the drag-zone top
/// z_b + R_k and the mixing-length zero reference z_m (the case rules of
/// docs/physics.md §5), at most [`MAX_DEPTH`].
pub fn depth_limits(case: &Case) -> (f64, f64) {
    (min_depth(case), MAX_DEPTH)
}

/// Check that `depth` is an admissible free-surface level for `case`.
pub fn check_depth(case: &Case, depth: f64) -> Result<(), ColumnError> {
    let (lo, hi) = depth_limits(case);
    if depth.is_finite() && depth >= lo && depth <= hi && depth > 0.0 {
        Ok(())
    } else {
        Err(ColumnError::InvalidArgument {
            name: "depth",
            value: depth,
            allowed: format!(
                "allowed {lo:.6e} <= depth <= {hi} m (above the drag-zone top bed.level + \
                 bed.roughness_height = {:.6e} m and turbulence.zero_reference = {:.6e} m)",
                case.drag_top(),
                case.turbulence.zero_reference
            ),
        })
    }
}

/// How a depth range is divided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spacing {
    /// This many evenly spaced depths, both ends included (≥ 2).
    Count(usize),
    /// Depths `lo, lo + step, …` up to `hi` (included when it falls on the
    /// grid within 10⁻⁹ of a step).
    Step(f64),
}

/// Most points a range may expand to (a guard against a mistyped step).
pub const MAX_POINTS: usize = 1_000_000;

/// The depths of the range `lo..hi` (m) divided by `spacing`.
pub fn depth_points(lo: f64, hi: f64, spacing: Spacing) -> Result<Vec<f64>, ColumnError> {
    let bad = |name: &'static str, value: f64, allowed: String| ColumnError::InvalidArgument {
        name,
        value,
        allowed,
    };
    if !(lo.is_finite() && lo > 0.0) {
        return Err(bad(
            "depth range start",
            lo,
            "must be a finite depth > 0 (m)".into(),
        ));
    }
    if !(hi.is_finite() && hi > lo) {
        return Err(bad(
            "depth range end",
            hi,
            format!("must be a finite depth > the range start {lo} m"),
        ));
    }
    let n = match spacing {
        Spacing::Count(n) => {
            if !(2..=MAX_POINTS).contains(&n) {
                return Err(bad(
                    "count",
                    n as f64,
                    format!("allowed 2 <= count <= {MAX_POINTS}"),
                ));
            }
            n
        }
        Spacing::Step(d) => {
            let steps = (hi - lo) / d;
            let fits = steps.is_finite() && steps + 1.0 <= MAX_POINTS as f64;
            if !(d.is_finite() && d > 0.0 && fits) {
                return Err(bad(
                    "step",
                    d,
                    format!(
                        "must be > 0 m and give at most {MAX_POINTS} points over {lo}..{hi} m, \
                         i.e. step >= {:.3e} m",
                        (hi - lo) / (MAX_POINTS - 1) as f64
                    ),
                ));
            }
            (steps + 1e-9).floor() as usize + 1
        }
    };
    Ok((0..n)
        .map(|i| match spacing {
            Spacing::Count(_) => {
                if i + 1 == n {
                    hi
                } else {
                    lo + (hi - lo) * i as f64 / (n - 1) as f64
                }
            }
            Spacing::Step(d) => lo + d * i as f64,
        })
        .collect())
}

/// Solve the column at every depth (free-surface level H, m) of `depths`,
/// in parallel; the points come back in the order given. Every depth is
/// checked first ([`check_depth`]), so a bad one is reported before any
/// solve; a failed solve names its point.
pub fn rating_curve(case: &Case, depths: &[f64]) -> Result<Vec<RatingPoint>, PointError> {
    let point_err = |index: usize, input: f64, error: ColumnError| PointError {
        index,
        count: depths.len(),
        what: "depth",
        unit: "m",
        input,
        error,
    };
    for (i, &h) in depths.iter().enumerate() {
        check_depth(case, h).map_err(|e| point_err(i, h, e))?;
    }
    depths
        .par_iter()
        .enumerate()
        .map(|(i, &h)| {
            let mut c = case.clone();
            c.flow.depth = h;
            solve_steady(&c)
                .map(|s| RatingPoint::from_summary(&s.summary))
                .map_err(|e| point_err(i, h, e))
        })
        .collect()
}

/// The normal depth for every discharge per unit width of `discharges`
/// (m²/s), in parallel ([`normal_depth`]); points in the order given.
pub fn rating_for_discharges(
    case: &Case,
    discharges: &[f64],
) -> Result<Vec<RatingPoint>, PointError> {
    discharges
        .par_iter()
        .enumerate()
        .map(|(i, &q)| {
            normal_depth(case, q)
                .map(|(_, s)| RatingPoint::from_summary(&s.summary))
                .map_err(|error| PointError {
                    index: i,
                    count: discharges.len(),
                    what: "discharge",
                    unit: "m^2/s",
                    input: q,
                    error,
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The documented header is the one the row struct writes.
    #[test]
    fn csv_header_is_the_row_struct_header() {
        assert_eq!(to_csv(&[]), format!("{CSV_HEADER}\n"));
    }

    #[test]
    fn count_and_step_ranges() {
        let d = depth_points(0.02, 0.2, Spacing::Count(10)).unwrap();
        assert_eq!(d.len(), 10);
        assert_eq!((d[0], d[9]), (0.02, 0.2));
        let d = depth_points(0.02, 0.2, Spacing::Step(0.02)).unwrap();
        assert_eq!(d.len(), 10, "{d:?}");
        assert!((d[9] - 0.2).abs() < 1e-15);
        let d = depth_points(0.02, 0.21, Spacing::Step(0.02)).unwrap();
        assert_eq!(d.len(), 10);
        assert!(depth_points(0.2, 0.02, Spacing::Count(5)).is_err());
        assert!(depth_points(0.02, 0.2, Spacing::Count(1)).is_err());
        assert!(depth_points(0.02, 0.2, Spacing::Step(0.0)).is_err());
        assert!(depth_points(0.02, 0.2, Spacing::Step(1e-12)).is_err());
        assert!(depth_points(f64::NAN, 0.2, Spacing::Count(3)).is_err());
    }
}
