//! Property tests: random cases that are valid by construction (drag zone
//! inside the water column, the mixing-length zero reference inside the
//! drag zone, SPH spacing 1/20 of the depth) all pass the case validation,
//! and the column model solves nearly all of them with finite outputs; the
//! rest fail with a clear `ColumnError`, never NaN and never a panic. The
//! success rate is asserted (a solver that always fails does not pass).
//! One harness ([`random_valid_cases`]) for the algebraic closures and for
//! k-ε (docs/column.md §7), which must also give positive k and ε. Seeded
//! (proptest's deterministic ChaCha RNG), no failure persistence.

use std::cell::Cell;

use physics::Case;
use proptest::prelude::*;
use proptest::test_runner::{RngAlgorithm, TestCaseError, TestRng, TestRunner};

fn finite_summary(s: &column::Summary) -> bool {
    [
        s.q,
        s.u_mean,
        s.u_mean_column,
        s.u_star,
        s.tau_b,
        s.f,
        s.chezy,
        s.manning,
        s.froude,
        s.reynolds,
        s.u_surface,
        s.residual,
    ]
    .iter()
    .all(|x| x.is_finite())
}

/// Minimum share of the (all valid) inputs that must solve.
const MIN_SUCCESS: f64 = 0.95;

/// `cases` random valid cases, each under one of `models`: every one must
/// pass the case validation, and at least [`MIN_SUCCESS`] of them solve
/// with finite outputs, a positive discharge and whatever `check` asserts
/// of the solution; the rest fail with a clear error.
fn random_valid_cases(
    models: &[&str],
    cases: u32,
    check: impl Fn(&column::Steady) -> Result<(), TestCaseError>,
) {
    let strategy = (
        (
            0.005f64..2.0, // depth
            -0.5f64..0.3,  // bed level / depth
            -6.0f64..-1.0, // log10 slope
            -7.0f64..-3.0, // log10 viscosity
            0.001f64..0.1, // grain diameter
            0.0f64..3.0,   // C_d
        ),
        (
            0.0f64..0.9,          // R_k / column height
            0.0f64..1.0,          // (z_m - z_b) / R_k
            0usize..models.len(), // closure
            10usize..3000,        // cells
            0.0f64..5.0,          // stretching
        ),
    );
    let config = ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let (solved, failed) = (Cell::new(0usize), Cell::new(0usize));
    runner
        .run(
            &strategy,
            |(
                (depth, bed_frac, slope_exp, visc_exp, grain, cd),
                (rk_frac, zm_frac, model, cells, stretching),
            )| {
                let level = bed_frac * depth;
                let height = depth - level;
                let rk = rk_frac * height;
                // strictly inside the drag zone (docs/usage.md §1.1); z_b without one
                let zm = level + 0.999 * zm_frac * rk;
                let model = models[model];
                let spacing = height / 20.0;
                let sets = [
                    format!("flow.depth={depth}"),
                    format!("bed.level={level}"),
                    format!("flow.slope={}", 10f64.powf(slope_exp)),
                    format!("flow.viscosity={}", 10f64.powf(visc_exp)),
                    format!("bed.grain_diameter={grain}"),
                    format!("bed.drag_coefficient={cd}"),
                    format!("bed.roughness_height={rk}"),
                    format!("turbulence.zero_reference={zm}"),
                    format!("turbulence.model={model}"),
                    format!("column.cells={cells}"),
                    format!("column.stretching={stretching}"),
                    format!("sph.particle_spacing={spacing}"),
                    format!("sph.length={}", 40.0 * spacing),
                ];
                let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
                let case = Case::paper().with_overrides(&refs);
                prop_assert!(
                    case.is_ok(),
                    "valid by construction, refused: {:?}",
                    case.err()
                );
                let case = case.unwrap();
                match column::solve_steady(&case) {
                    Ok(s) => {
                        prop_assert!(finite_summary(&s.summary), "{:?}", s.summary);
                        prop_assert!(s.summary.q > 0.0);
                        prop_assert!(s
                            .profile
                            .u
                            .iter()
                            .chain(&s.profile.tau_total)
                            .all(|x| x.is_finite()));
                        let z = 0.5 * (case.bed.level + case.flow.depth);
                        prop_assert!(s.velocity_at(z).is_finite());
                        check(&s)?;
                        solved.set(solved.get() + 1);
                    }
                    Err(e) => {
                        let m = e.to_string();
                        println!("failed: {sets:?}: {m}");
                        prop_assert!(!m.is_empty() && !m.contains("NaN"), "{m}");
                        failed.set(failed.get() + 1);
                    }
                }
                Ok(())
            },
        )
        .unwrap();
    let n = solved.get() + failed.get();
    println!(
        "valid random cases: {n} tried, {} solved, {} failed with a clear error",
        solved.get(),
        failed.get()
    );
    assert_eq!(n, cases as usize);
    assert!(
        solved.get() as f64 >= MIN_SUCCESS * n as f64,
        "only {} of {n} valid cases solved (minimum {:.0} %)",
        solved.get(),
        100.0 * MIN_SUCCESS
    );
}

#[test]
fn random_valid_cases_converge_or_fail_clearly() {
    random_valid_cases(&["mixing-length", "sps", "laminar"], 256, |_| Ok(()));
}

#[test]
fn random_valid_k_epsilon_cases_converge_or_fail_clearly() {
    random_valid_cases(&["k-epsilon"], 128, |s| {
        let t = s.turbulence.as_ref().expect("k-epsilon fields");
        prop_assert!(t
            .k
            .iter()
            .chain(&t.epsilon)
            .all(|v| v.is_finite() && *v > 0.0));
        Ok(())
    });
}
