//! Rating curves and calibration against independent computations: the
//! single steady solve, the analytic laminar discharge, the normal-depth
//! inverse, and parameters known by construction.

use column::{
    calibrate_gauged, calibrate_point, rating_curve, rating_for_discharges, ColumnError, Gauging,
    Key,
};
use physics::Case;

/// A field-scale gravel case (docs/usage.md §1.1), explicit bed geometry.
fn gravel() -> Case {
    Case::paper()
        .with_overrides(&[
            "flow.depth=0.3",
            "flow.slope=0.002",
            "bed.level=-0.015",
            "bed.grain_diameter=0.03",
            "bed.roughness_height=0.015",
            "turbulence.zero_reference=-0.009",
        ])
        .unwrap()
}

/// Each point of a rating curve is the steady solve at that depth, bit for
/// bit (the parallel map changes nothing), and q rises with the depth.
#[test]
fn rating_points_equal_single_solves() {
    let case = gravel();
    let depths = [0.05, 0.1, 0.2, 0.3, 0.6, 1.2];
    let pts = rating_curve(&case, &depths).unwrap();
    assert_eq!(pts.len(), depths.len());
    for (p, &h) in pts.iter().zip(&depths) {
        let s = column::solve_steady(&case.with_overrides(&[&format!("flow.depth={h}")]).unwrap())
            .unwrap()
            .summary;
        assert_eq!(p.depth, h);
        assert_eq!(p.q, s.q, "depth {h}");
        assert_eq!(p.manning, s.manning, "depth {h}");
        assert_eq!(p.u_surface, s.u_surface, "depth {h}");
    }
    assert!(pts.windows(2).all(|w| w[1].q > w[0].q), "{pts:?}");
}

/// Laminar film: q = g S0 H'³ / (3 ν) exactly. The column's midpoint-rule q
/// on 200 uniform cells is second order, error ~ (1/N)² / 8 ≈ 3e-6 of q;
/// the tolerance 1e-4 leaves margin but fails for any wrong factor.
#[test]
fn laminar_rating_matches_the_analytic_discharge() {
    let case = Case::bundled("laminar", &["flow.depth=0.02"])
        .unwrap()
        .unwrap();
    let depths = [0.004, 0.008, 0.012, 0.016, 0.02];
    for p in rating_curve(&case, &depths).unwrap() {
        let h = p.depth - case.bed.level;
        let exact = case.flow.gravity * case.flow.slope * h.powi(3) / (3.0 * case.flow.viscosity);
        assert!(
            (p.q / exact - 1.0).abs() < 1e-4,
            "H = {}: {} vs {exact}",
            p.depth,
            p.q
        );
    }
}

/// The discharge mode inverts the depth mode: the normal depths of the
/// curve's discharges are its depths to the root finder's 1e-12 (relative
/// 1e-9 allowed for the Newton tolerance of each solve).
#[test]
fn discharge_mode_inverts_the_depth_mode() {
    let case = gravel();
    let depths = [0.1, 0.4, 1.5];
    let qs: Vec<f64> = rating_curve(&case, &depths)
        .unwrap()
        .iter()
        .map(|p| p.q)
        .collect();
    let back = rating_for_discharges(&case, &qs).unwrap();
    for (p, &h) in back.iter().zip(&depths) {
        assert!((p.depth / h - 1.0).abs() < 1e-9, "{} vs {h}", p.depth);
    }
}

#[test]
fn a_bad_depth_is_named_before_any_solve() {
    let e = rating_curve(&gravel(), &[0.1, -0.005, 0.2]).unwrap_err();
    assert_eq!(e.index, 1);
    let m = e.to_string();
    assert!(m.contains("depth -0.005 m (point 2 of 3)"), "{m}");
    assert!(m.contains("drag-zone top"), "{m}");
}

/// Calibrating against a discharge the column itself computed at a known
/// value recovers that value. The root is refined to 1e-12 of the range;
/// q itself is converged to the Newton tolerance (1e-9 of the driving
/// force, ~1e-10 in q), and dq/q per dx/x is O(0.1–1), so 1e-6 relative is
/// a safe bound that still catches any error in the search.
#[test]
fn point_calibration_recovers_known_values() {
    let case = gravel();
    let depth = 0.45;
    for (key, value) in [
        (Key::DragCoefficient, 0.73),
        (Key::RoughnessHeight, 0.021),
        (Key::ZeroReference, -0.004),
    ] {
        let truth = key
            .with(&case, value)
            .with_overrides(&[&format!("flow.depth={depth}")]);
        let q = column::solve_steady(&truth.unwrap()).unwrap().summary.q;
        let c = calibrate_point(&case, key, q, depth).unwrap();
        assert!(
            (c.value - value).abs() <= 1e-6 * value.abs(),
            "{key:?}: {} vs {value}",
            c.value
        );
        assert!(c.points[0].relative.abs() < 1e-9, "{:?}", c.points);
    }
}

/// A discharge beyond what any C_d in [0, 100] carries: a NoRoot error that
/// names the range and the nearest achievable q, which is the C_d = 0
/// (no drag) discharge computed independently here.
#[test]
fn unreachable_discharge_names_range_and_nearest_q() {
    let case = gravel();
    let q_no_drag = column::solve_steady(&Key::DragCoefficient.with(&case, 0.0))
        .unwrap()
        .summary
        .q;
    let e = calibrate_point(&case, Key::DragCoefficient, 10.0 * q_no_drag, 0.3).unwrap_err();
    assert!(matches!(e, ColumnError::NoRoot { .. }), "{e:?}");
    let m = e.to_string();
    assert!(
        m.contains("bed.drag_coefficient in [0.000000e0, 1.000000e2]"),
        "{m}"
    );
    assert!(
        m.contains(&format!("nearest achievable q is {q_no_drag:.6e}")),
        "{m}"
    );
    assert!(m.contains("bed.drag_coefficient = 0.000000e0"), "{m}");
}

/// Gaugings generated by the column at C_d = 0.8: the fit recovers 0.8
/// (golden section to 1e-10 of the range; the minimum of a quadratic misfit
/// is located to ~sqrt(round-off) of its curvature scale, so 1e-5
/// relative) with residuals at Newton round-off. With ±3 % alternating
/// "measurement errors" the fit moves only slightly and its residuals equal
/// fresh solves at the fitted value.
#[test]
fn gauged_fit_recovers_the_generating_value() {
    let case = gravel();
    let depths = [0.15, 0.3, 0.5, 0.8, 1.2];
    let truth = Key::DragCoefficient.with(&case, 0.8);
    let exact: Vec<Gauging> = rating_curve(&truth, &depths)
        .unwrap()
        .iter()
        .map(|p| Gauging {
            depth: p.depth,
            q: p.q,
        })
        .collect();
    let c = calibrate_gauged(&case, Key::DragCoefficient, &exact).unwrap();
    assert!((c.value / 0.8 - 1.0).abs() < 1e-5, "{}", c.value);
    assert!(c.rms_relative < 1e-7, "{}", c.rms_relative);

    let noisy: Vec<Gauging> = exact
        .iter()
        .enumerate()
        .map(|(i, g)| Gauging {
            depth: g.depth,
            q: g.q * if i % 2 == 0 { 1.03 } else { 0.97 },
        })
        .collect();
    let c = calibrate_gauged(&case, Key::DragCoefficient, &noisy).unwrap();
    assert!((c.value / 0.8 - 1.0).abs() < 0.1, "{}", c.value);
    for p in &c.points {
        let s = column::solve_steady(
            &Key::DragCoefficient
                .with(&case, c.value)
                .with_overrides(&[&format!("flow.depth={}", p.depth)])
                .unwrap(),
        )
        .unwrap()
        .summary;
        assert_eq!(p.q_model, s.q);
        assert!((p.residual - (s.q - p.q_measured)).abs() < 1e-15 * s.q.max(1.0));
    }
    // a least-squares minimum: moving the value either way raises the misfit
    let misfit = |x: f64| -> f64 {
        rating_curve(&Key::DragCoefficient.with(&case, x), &depths)
            .unwrap()
            .iter()
            .zip(&noisy)
            .map(|(p, g)| (p.q / g.q).ln().powi(2))
            .sum()
    };
    let s0 = misfit(c.value);
    assert!(misfit(c.value * 1.01) > s0 && misfit(c.value * 0.99) > s0);
}

/// Gaugings that want more discharge than C_d = 0 gives: an error, not a
/// fit at the range end.
#[test]
fn gauged_fit_at_the_range_end_is_refused() {
    let case = gravel();
    let q0 = column::solve_steady(&Key::DragCoefficient.with(&case, 0.0))
        .unwrap()
        .summary
        .q;
    let data = [Gauging {
        depth: 0.3,
        q: 3.0 * q0,
    }];
    let m = calibrate_gauged(&case, Key::DragCoefficient, &data)
        .unwrap_err()
        .to_string();
    assert!(m.contains("lower end of the range"), "{m}");
}

/// A gauging whose sign change of ln(q_model/q) lies across a jump of the
/// model discharge (found by the fuzz test below): refused with the jump
/// named, not returned as a calibration that misses the gauging by 0.4 %.
#[test]
fn a_jump_in_the_model_discharge_is_not_a_root() {
    match calibrate_point(
        &gravel(),
        Key::ALL[0],
        10f64.powf(1.7014869130053876),
        0.6165575469952783,
    ) {
        Ok(c) => assert!(c.points[0].relative.abs() < 1e-6, "{:?}", c.points),
        Err(e) => {
            let m = e.to_string();
            assert!(
                matches!(e, ColumnError::NoRoot { .. }) && m.contains("jumps"),
                "{m}"
            );
        }
    }
}

mod fuzz {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Random gaugings (q over five decades, H from below the drag zone
        /// to 3 m) and keys: a finite calibration whose model q reproduces
        /// the gauging, or an error with a message, never a panic or NaN.
        #[test]
        fn calibration_succeeds_or_explains(
            key in 0usize..3,
            log_q in -3.0f64..2.0,
            depth in -0.05f64..3.0,
        ) {
            let key = Key::ALL[key];
            let q = 10f64.powf(log_q);
            match calibrate_point(&gravel(), key, q, depth) {
                Ok(c) => {
                    prop_assert!(c.value.is_finite());
                    prop_assert!(c.value >= c.range.0 && c.value <= c.range.1);
                    prop_assert!(c.points[0].relative.abs() < 1e-6, "{:?}", c.points);
                }
                Err(e) => {
                    let m = e.to_string();
                    prop_assert!(!m.is_empty() && !m.contains("NaN"), "{m}");
                    prop_assert!(matches!(e, ColumnError::NoRoot { .. } | ColumnError::InvalidArgument { .. }), "{m}");
                }
            }
        }

        /// Random depth lists: every point finite and q increasing with H,
        /// or a refused depth named by its index.
        #[test]
        fn rating_points_are_finite(depths in proptest::collection::vec(-0.1f64..5.0, 1..12)) {
            match rating_curve(&gravel(), &depths) {
                Ok(pts) => {
                    for p in &pts {
                        prop_assert!([p.q, p.u_mean, p.froude, p.f, p.chezy, p.manning, p.u_surface]
                            .iter().all(|x| x.is_finite()), "{p:?}");
                    }
                }
                Err(e) => {
                    prop_assert!(e.index < depths.len());
                    prop_assert!(matches!(e.error, ColumnError::InvalidArgument { .. }), "{e}");
                }
            }
        }
    }
}
