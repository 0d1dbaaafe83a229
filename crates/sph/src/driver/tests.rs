use super::*;

#[cfg(test)]
mod trend_tests {
    use super::*;

    fn rows(t: &[f64], q: impl Fn(f64) -> f64) -> Vec<HistoryRow> {
        t.iter()
            .map(|&t| HistoryRow {
                t,
                q: q(t),
                kinetic_energy: 0.0,
                u_max: 0.0,
                density_spread: 0.0,
                dt: 0.0,
                z_mean: 0.0,
            })
            .collect()
    }

    /// q = 0.01 (1 + 0.001 t) sampled at t = 0..100: over t ≥ 80 the
    /// least-squares slope is exact, so trend = 1e-5 · 20 / mean(q).
    #[test]
    fn trend_of_linear_series_is_exact() {
        let t: Vec<f64> = (0..=100).map(f64::from).collect();
        let (tr, qm) = trend(&rows(&t, |t| 0.01 * (1.0 + 0.001 * t)), 80.0);
        approx::assert_abs_diff_eq!(qm, 0.01 * 1.09, epsilon = 1e-15);
        approx::assert_abs_diff_eq!(tr, 1e-5 * 20.0 / 0.0109, epsilon = 1e-12);
        let (flat, _) = trend(&rows(&t, |_| 0.02), 50.0);
        assert_eq!(flat, 0.0);
        // too few samples in the window: not a number, so never "steady"
        assert!(trend(&rows(&t, |_| 0.02), 99.5).0.is_nan());
    }
}

#[cfg(test)]
mod options_tests {
    use super::*;

    /// A non-positive or non-finite option is refused with its name, not
    /// taken as "use the default" (`None` is the default).
    #[test]
    fn non_positive_options_are_refused() {
        let case = Case::paper()
            .with_overrides(&["sph.particle_spacing=0.005"])
            .unwrap();
        for (opts, name) in [
            (
                RunOptions {
                    t_end: Some(0.0),
                    ..Default::default()
                },
                "t_end",
            ),
            (
                RunOptions {
                    window: Some(-1.0),
                    ..Default::default()
                },
                "window",
            ),
            (
                RunOptions {
                    density_limit: Some(f64::NAN),
                    ..Default::default()
                },
                "density_limit",
            ),
            (
                RunOptions {
                    vtk_every: Some(0.0),
                    ..Default::default()
                },
                "vtk_every",
            ),
            (
                RunOptions {
                    threads: Some(0),
                    ..Default::default()
                },
                "threads",
            ),
        ] {
            match run(&case, &opts, &mut |_| {}) {
                Err(SphError::Options(m)) => assert!(m.contains(name), "{m}"),
                other => panic!("{name}: expected an options error, got {other:?}"),
            }
        }
    }
}
