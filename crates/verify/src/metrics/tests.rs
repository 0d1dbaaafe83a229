//! Unit tests of the metrics, on hand-computed values.

use super::*;
use approx::assert_abs_diff_eq;

#[test]
fn relative_l2_hand_values() {
    // b = (3, 4): ‖b‖ = 5; a − b = (3, 4) → 1; a − b = (0, 0.5) → 0.1.
    let e = relative_l2(&[6.0, 8.0], &[3.0, 4.0]).unwrap();
    assert_abs_diff_eq!(e, 1.0, epsilon = 1e-15);
    let e = relative_l2(&[3.0, 4.5], &[3.0, 4.0]).unwrap();
    assert_abs_diff_eq!(e, 0.1, epsilon = 1e-15);
    assert_eq!(relative_l2(&[1.0, 2.0], &[1.0, 2.0]).unwrap(), 0.0);
    // tiny and huge magnitudes do not under/overflow
    let e = relative_l2(&[2e-200], &[1e-200]).unwrap();
    assert_abs_diff_eq!(e, 1.0, epsilon = 1e-12);
    let e = relative_l2(&[2e200], &[1e200]).unwrap();
    assert_abs_diff_eq!(e, 1.0, epsilon = 1e-12);
}

#[test]
fn relative_l2_errors_never_nan() {
    assert!(matches!(
        relative_l2(&[], &[]),
        Err(MetricError::Empty { .. })
    ));
    assert!(matches!(
        relative_l2(&[1.0, 1.0], &[0.0, 0.0]),
        Err(MetricError::ZeroReference { .. })
    ));
    assert!(matches!(
        relative_l2(&[1.0], &[1.0, 2.0]),
        Err(MetricError::LengthMismatch { .. })
    ));
    assert!(matches!(
        relative_l2(&[1.0, f64::NAN], &[1.0, 2.0]),
        Err(MetricError::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        relative_l2(&[1.0, 2.0], &[1.0, f64::INFINITY]),
        Err(MetricError::NonFinite { .. })
    ));
}

#[test]
fn e_u_window_and_skips() {
    // H = 0.05, h = 0.005 → window 0 < z < 0.04.
    let z = [-0.004, 0.0, 0.01, 0.02, 0.03, 0.035, 0.04, 0.045];
    let u_ref = |z: f64| 10.0 * z;
    // in window: 0.01, 0.02, 0.03, 0.035 (0.035 is NaN: empty bin, skipped)
    let u = [99.0, 99.0, 0.11, 0.2, 0.3, f64::NAN, 99.0, 99.0];
    let e = e_u(&z, &u, &u_ref, 0.05 - 2.0 * 0.005).unwrap();
    assert_eq!(e.bins, 3);
    assert_eq!(e.skipped, 1);
    // ‖(0.01, 0, 0)‖ / ‖(0.1, 0.2, 0.3)‖ = 0.01 / sqrt(0.14)
    assert_abs_diff_eq!(e.value, 0.01 / 0.14f64.sqrt(), epsilon = 1e-14);
    assert_eq!((e.lo, e.hi), (0.0, 0.04));
}

#[test]
fn e_tau_window() {
    // drag top 0.004, H = 0.05, h = 0.0026 → 0.004 < z < 0.0448
    let z = [0.001, 0.003, 0.005, 0.025, 0.044, 0.046];
    let lin = |z: f64| 2.0 * (0.05 - z);
    let tau: Vec<f64> = z.iter().map(|&z| lin(z) * 1.1).collect();
    let e = e_tau(&z, &tau, &lin, 0.004, 0.05 - 2.0 * 0.0026).unwrap();
    assert_eq!(e.bins, 3);
    assert_abs_diff_eq!(e.value, 0.1, epsilon = 1e-12);
}

#[test]
fn binned_no_bins_is_error() {
    let r = e_u(&[0.045, 0.049], &[1.0, 1.0], &|_| 1.0, 0.05 - 2.0 * 0.005);
    assert!(matches!(r, Err(MetricError::NoBins { skipped: 0, .. })));
    let r = e_u(
        &[0.01, 0.02],
        &[f64::NAN, f64::NAN],
        &|_| 1.0,
        0.05 - 2.0 * 0.005,
    );
    assert!(matches!(r, Err(MetricError::NoBins { skipped: 2, .. })));
    let r = e_u(&[0.01], &[1.0], &|_| 0.0, 0.05 - 2.0 * 0.005);
    assert!(matches!(r, Err(MetricError::ZeroReference { .. })));
    let r = e_u(&[0.01], &[1.0], &|_| f64::NAN, 0.05 - 2.0 * 0.005);
    assert!(matches!(r, Err(MetricError::NonFinite { .. })));
}

#[test]
fn interpolator_and_e_u_against_nodes() {
    let it = Interpolator::new(&[0.0, 1.0, 3.0], &[0.0, 2.0, 6.0]).unwrap();
    assert_eq!(it.get(0.5), Some(1.0));
    assert_eq!(it.get(2.0), Some(4.0));
    assert_eq!(it.get(3.0), Some(6.0));
    assert_eq!(it.get(0.0), Some(0.0));
    assert_eq!(it.get(3.5), None);
    assert_eq!(it.get(f64::NAN), None);
    assert!(it.eval(-1.0).is_nan());
    assert!(Interpolator::new(&[0.0, 0.0], &[1.0, 2.0]).is_err());
    assert!(Interpolator::new(&[0.0], &[1.0]).is_err());
    assert!(Interpolator::new(&[0.0, 1.0], &[1.0, f64::NAN]).is_err());
    // linear reference is reproduced exactly → E_u = 0
    let it = Interpolator::new(&[-0.01, 0.05], &[0.0, 0.6]).unwrap();
    let z = [0.005, 0.015, 0.025];
    let u: Vec<f64> = z.iter().map(|&z| 10.0 * (z + 0.01)).collect();
    let e = e_u(&z, &u, &|z| it.eval(z), 0.05 - 2.0 * 0.002).unwrap();
    assert_abs_diff_eq!(e.value, 0.0, epsilon = 1e-14);
    // reference outside its nodes is an error, not a silent extrapolation
    let r = e_u(
        &[0.045],
        &[1.0],
        &|z| {
            Interpolator::new(&[0.0, 0.04], &[0.0, 1.0])
                .unwrap()
                .eval(z)
        },
        0.05 - 2.0 * 0.001,
    );
    assert!(matches!(r, Err(MetricError::NonFinite { .. })));
}

#[test]
fn column_deviation_hand_values() {
    // H = 0.05, reference u = 10 z. Bins: one below the datum and one
    // above H (both out, their 99 m/s would dominate), one empty (NaN),
    // and deviations +5 %, −8 %, 0, −3 % at 0.01, 0.02, 0.04, 0.048 m.
    let z = [-0.002, 0.01, 0.02, 0.03, 0.04, 0.048, 0.052];
    let u_ref = |z: f64| 10.0 * z;
    let u = [99.0, 0.105, 0.184, f64::NAN, 0.4, 0.4656, 99.0];
    let c = column_deviation(&z, &u, &u_ref, 0.05).unwrap();
    assert_eq!((c.e_u.bins, c.e_u.skipped), (4, 1));
    assert_eq!((c.e_u.lo, c.e_u.hi), (0.0, 0.05));
    // ‖(0.005, −0.016, 0, −0.0144)‖ / ‖(0.1, 0.2, 0.4, 0.48)‖
    let num: f64 = 0.005f64.powi(2) + 0.016f64.powi(2) + 0.0144f64.powi(2);
    let den: f64 = 0.01 + 0.04 + 0.16 + 0.2304;
    assert_abs_diff_eq!(c.e_u.value, (num / den).sqrt(), epsilon = 1e-14);
    assert_abs_diff_eq!(c.max, 0.08, epsilon = 1e-12);
    assert_eq!(c.max_z, 0.02);
    assert_abs_diff_eq!(c.surface, -0.03, epsilon = 1e-12);
    assert_eq!(c.surface_z, 0.048);
    // the band metric (H − 2h = 0.04) sees only the first two bins
    let band = e_u(&z, &u, &u_ref, 0.04).unwrap();
    assert_eq!(band.bins, 2);
    let band_num: f64 = 0.005f64.powi(2) + 0.016f64.powi(2);
    assert_abs_diff_eq!(band.value, (band_num / 0.05).sqrt(), epsilon = 1e-14);
    // an empty top bin: the surface deviation is the next bin down's
    let mut u2 = u;
    u2[5] = f64::NAN;
    let c2 = column_deviation(&z, &u2, &u_ref, 0.05).unwrap();
    assert_eq!((c2.surface_z, c2.surface), (0.04, 0.0));
    assert_eq!(c2.e_u.bins, 3);
    // the largest deviation is located where it is, also at the top
    let mut u3 = u;
    u3[5] = 0.48 * 1.12;
    let c3 = column_deviation(&z, &u3, &u_ref, 0.05).unwrap();
    assert_abs_diff_eq!(c3.max, 0.12, epsilon = 1e-12);
    assert_eq!(c3.max_z, 0.048);
    assert_abs_diff_eq!(c3.surface, 0.12, epsilon = 1e-12);
}

#[test]
fn column_deviation_of_a_uniform_error_and_errors() {
    // u = 1.04 × an analytic (log-like) reference: E_u = max = surface = 4 %
    let u_ref = |z: f64| (1.0 + z / 0.001).ln();
    let z: Vec<f64> = (0..25).map(|k| 0.001 + 0.002 * k as f64).collect();
    let u: Vec<f64> = z.iter().map(|&z| 1.04 * u_ref(z)).collect();
    let c = column_deviation(&z, &u, &u_ref, 0.05).unwrap();
    assert_eq!(c.e_u.bins, 25);
    assert_abs_diff_eq!(c.e_u.value, 0.04, epsilon = 1e-12);
    assert_abs_diff_eq!(c.max, 0.04, epsilon = 1e-12);
    assert_abs_diff_eq!(c.surface, 0.04, epsilon = 1e-12);
    assert_eq!(c.surface_z, z[24]);
    // no bin below H, a zero or non-finite reference: errors, not NaN
    assert!(matches!(
        column_deviation(&[0.06], &[1.0], &u_ref, 0.05),
        Err(MetricError::NoBins { .. })
    ));
    assert!(matches!(
        relative_deviation(&[0.01, 0.02], &[1.0, 1.0], &|z| z - 0.02, 0.0, 0.05),
        Err(MetricError::ZeroReference { .. })
    ));
    assert!(matches!(
        column_deviation(&[0.01], &[1.0], &|_| f64::NAN, 0.05),
        Err(MetricError::NonFinite { .. })
    ));
    assert!(matches!(
        relative_deviation(&[0.01], &[1.0, 2.0], &u_ref, 0.0, 0.05),
        Err(MetricError::LengthMismatch { .. })
    ));
}

#[test]
fn share_of_pressure_pairs() {
    let z = [0.001, 0.01, 0.02, 0.03, 0.049];
    let part = [9.0, 1.0, 1.0, f64::NAN, 9.0];
    let total = [9.0, 4.0, 2.0, 1.0, 9.0];
    let s = share(&z, &part, &total, 0.004, 0.045).unwrap();
    assert_eq!(s.bins, 2);
    assert_abs_diff_eq!(s.value, 2.0 / 6.0, epsilon = 1e-15);
    assert!(share(&z, &part, &[0.0; 5], 0.004, 0.025).is_err());
    assert!(share(&z, &part, &total, 0.1, 0.2).is_err());
}

#[test]
fn observed_order_of_second_order_errors_is_two() {
    let dp = [0.004, 0.002, 0.001];
    let err: Vec<f64> = dp.iter().map(|d| 3.7 * d * d).collect();
    let o = observed_order(&dp, &err).unwrap();
    assert_abs_diff_eq!(o.order, 2.0, epsilon = 1e-12);
    assert_abs_diff_eq!(o.constant, 3.7, epsilon = 1e-9);
    assert_eq!(o.pairwise.len(), 2);
    for p in &o.pairwise {
        assert_abs_diff_eq!(*p, 2.0, epsilon = 1e-12);
    }
}

#[test]
fn observed_order_mixed() {
    // halving with error ratio 2 then 4: pairwise 1 and 2, LSQ slope 1.5
    let o = observed_order(&[4.0, 2.0, 1.0], &[8.0, 4.0, 1.0]).unwrap();
    assert_abs_diff_eq!(o.pairwise[0], 1.0, epsilon = 1e-12);
    assert_abs_diff_eq!(o.pairwise[1], 2.0, epsilon = 1e-12);
    assert_abs_diff_eq!(o.order, 1.5, epsilon = 1e-12);
}

#[test]
fn observed_order_errors() {
    assert!(observed_order(&[1.0], &[1.0]).is_err());
    assert!(observed_order(&[1.0, 2.0], &[1.0]).is_err());
    assert!(matches!(
        observed_order(&[1.0, 2.0], &[0.0, 1.0]),
        Err(MetricError::NotPositive { what: "err", .. })
    ));
    assert!(matches!(
        observed_order(&[1.0, 2.0], &[f64::NAN, 1.0]),
        Err(MetricError::NonFinite { .. })
    ));
    assert!(matches!(
        observed_order(&[1.0, 1.0], &[1.0, 2.0]),
        Err(MetricError::Degenerate { .. })
    ));
}

#[test]
fn decreasing_cases() {
    assert!(decreasing(&[0.1, 0.05, 0.02]));
    assert!(!decreasing(&[0.1, 0.12, 0.02]));
    assert!(!decreasing(&[0.1, 0.1]));
    assert!(!decreasing(&[0.1, f64::NAN]));
    assert!(!decreasing(&[]));
    assert!(decreasing(&[0.3]));
}
