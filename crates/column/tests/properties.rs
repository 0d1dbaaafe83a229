//! Property test: every valid random case converges with finite outputs or
//! fails with a clear `ColumnError`, never NaN and never a panic. Cases are
//! built through `Case::with_overrides`, so only cases that pass the case
//! validation are solved. Seeded by proptest's default deterministic
//! config (failures are persisted in proptest-regressions/).

use physics::Case;
use proptest::prelude::*;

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

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]
    #[test]
    fn random_valid_cases_converge_or_fail_clearly(
        depth in 0.005f64..2.0,
        bed_frac in -0.5f64..0.3,
        slope_exp in -6.0f64..-1.0,
        visc_exp in -7.0f64..-3.0,
        grain in 0.001f64..0.1,
        cd in 0.0f64..3.0,
        rk_frac in 0.0f64..0.9,
        zm_frac in 0.0f64..0.9,
        model in 0usize..3,
        cells in 10usize..3000,
        stretching in 0.0f64..5.0,
    ) {
        let level = bed_frac * depth;
        let height = depth - level;
        let model = ["mixing-length", "sps", "laminar"][model];
        let spacing = height / 20.0;
        let sets = [
            format!("flow.depth={depth}"),
            format!("bed.level={level}"),
            format!("flow.slope={}", 10f64.powf(slope_exp)),
            format!("flow.viscosity={}", 10f64.powf(visc_exp)),
            format!("bed.grain_diameter={grain}"),
            format!("bed.drag_coefficient={cd}"),
            format!("bed.roughness_height={}", rk_frac * height),
            format!("turbulence.zero_reference={}", level + zm_frac * height),
            format!("turbulence.model={model}"),
            format!("column.cells={cells}"),
            format!("column.stretching={stretching}"),
            format!("sph.particle_spacing={spacing}"),
            format!("sph.length={}", 40.0 * spacing),
        ];
        let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
        let Ok(case) = Case::paper().with_overrides(&refs) else {
            return Ok(()); // rejected by validation: not a valid case
        };
        match column::solve_steady(&case) {
            Ok(s) => {
                prop_assert!(finite_summary(&s.summary), "{:?}", s.summary);
                prop_assert!(s.summary.q > 0.0);
                prop_assert!(s.profile.u.iter().chain(&s.profile.tau_total).all(|x| x.is_finite()));
                let z = 0.5 * (case.bed.level + case.flow.depth);
                prop_assert!(s.velocity_at(z).is_finite());
            }
            Err(e) => {
                let m = e.to_string();
                prop_assert!(!m.is_empty() && !m.contains("NaN"), "{m}");
            }
        }
    }
}
