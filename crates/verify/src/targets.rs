//! The one table of gates and targets (docs/validation.md §1).
//!
//! * **Gates** fail a run (exit status 4). Their bounds are the case's
//!   `[verify]` keys (`verify.e_u`, `verify.e_tau`, `verify.steadiness`,
//!   `verify.e_u_column`, `verify.max_deviation`, `verify.e_u_closure`),
//!   so a case file can tighten them; for a refinement study the gate is
//!   that the default scheme's errors decrease. Gates are per resolution:
//!   `[verify]` gates a run of the case as given (the paper case: d_p =
//!   2 mm), `[verify.quick]` a `--quick` run (d_p = 4 mm,
//!   [`crate::schemes::quick_case`] makes them the run's gates). Each
//!   regression gate is a measurement at that resolution plus a margin,
//!   or a stated property that holds at both (the steadiness, the
//!   whole-column E_u at its target of that resolution).
//! * **Targets** are reported with pass/miss and never fail a run: the
//!   constants below, tabulated at 4 mm and 2 mm. The regression gates
//!   are the measured value plus a margin while the targets are the goal,
//!   not all met yet (docs/validation.md §1).
//!
//! [`verify_checks`] and [`converge_checks`] are every gate and target the
//! `verify` and `converge` studies report, built from this table only.

use physics::Case;

use crate::measure::RunMetrics;
use crate::report::Check;

/// Target E_u at d_p = 4 mm (-).
pub const E_U_4MM: f64 = 0.05;
/// Target E_u at d_p = 2 mm (-).
pub const E_U_2MM: f64 = 0.03;
/// Target pressure-pair share of the mid-depth shear at d_p = 2 mm (-).
pub const PRESSURE_SHARE: f64 = 0.10;
/// Target E_τ of the plane-flux total: the momentum budget must close to
/// 5 % whatever the scheme (-).
pub const E_TAU_PLANE: f64 = 0.05;
/// Target cost per physical second relative to the paper scheme's at the
/// same d_p (-).
pub const COST_RATIO: f64 = 2.0;

/// Target E_u over the whole water column 0 < z < H at d_p = 4 mm (-).
pub const E_U_COLUMN_4MM: f64 = 0.03;
/// Target E_u over the whole water column at d_p = 2 mm (-).
pub const E_U_COLUMN_2MM: f64 = 0.015;
/// Target largest pointwise |u_sph − u_1d| / u_1d at d_p = 4 mm (-).
pub const MAX_DEVIATION_4MM: f64 = 0.05;
/// Target largest pointwise |u_sph − u_1d| / u_1d at d_p = 2 mm (-).
pub const MAX_DEVIATION_2MM: f64 = 0.03;
/// Target |deviation| of the topmost bin below H at d_p = 2 mm (-).
pub const SURFACE_DEVIATION_2MM: f64 = 0.03;

/// The spacings (m) the E_u targets are tabulated at, with their targets.
pub const E_U_TARGETS: [(f64, f64); 2] = [(0.004, E_U_4MM), (0.002, E_U_2MM)];
/// The whole-column E_u targets by spacing (m).
pub const E_U_COLUMN_TARGETS: [(f64, f64); 2] = [(0.004, E_U_COLUMN_4MM), (0.002, E_U_COLUMN_2MM)];
/// The largest-deviation targets by spacing (m).
pub const MAX_DEVIATION_TARGETS: [(f64, f64); 2] =
    [(0.004, MAX_DEVIATION_4MM), (0.002, MAX_DEVIATION_2MM)];

/// Whether two spacings are the same tabulated spacing (1e-9 m apart at most).
pub fn same_spacing(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

/// The target of `table` tabulated exactly at `dp` (m), if any
/// (refinement rows).
pub fn target_at(table: &[(f64, f64); 2], dp: f64) -> Option<f64> {
    table
        .iter()
        .find(|(d, _)| same_spacing(*d, dp))
        .map(|&(_, t)| t)
}

/// The target of `table` for a single run at `dp` (m): the 4 mm target at
/// 4 mm and coarser, the 2 mm target below.
pub fn target_for(table: &[(f64, f64); 2], dp: f64) -> f64 {
    if dp >= table[0].0 - 1e-12 {
        table[0].1
    } else {
        table[1].1
    }
}

/// The E_u target tabulated exactly at `dp` (m), if any (refinement rows).
pub fn e_u_target_at(dp: f64) -> Option<f64> {
    target_at(&E_U_TARGETS, dp)
}

/// The E_u target of a single run at `dp` (m): the 4 mm target at 4 mm and
/// coarser, the 2 mm target below.
pub fn e_u_target(dp: f64) -> f64 {
    target_for(&E_U_TARGETS, dp)
}

/// "at z = 41.2 mm" for the detail of a deviation check.
fn at_height(z: f64) -> String {
    format!("at z = {:.1} mm", 1e3 * z)
}

/// Gates and targets of a default-scheme `verify` run.
pub fn verify_checks(case: &Case, m: &RunMetrics) -> Vec<Check> {
    let v = &case.verify;
    let dp = case.sph.particle_spacing;
    let target_u = e_u_target(dp);
    vec![
        Check::at_most(
            format!(
                "E_u ({}, default scheme)",
                crate::report::closure_label(case.turbulence.model)
            ),
            m.e_u,
            v.e_u,
        ),
        Check::at_most("E_τ plane-flux total", m.e_tau_total, v.e_tau),
        Check::at_most(
            "|discharge trend| over averaging window",
            m.trend.abs(),
            v.steadiness,
        )
        .with_detail("a flow still accelerating or decaying is not converged"),
        Check::at_most(
            "E_u whole column 0 < z < H (regression gate)",
            m.e_u_column,
            v.e_u_column,
        ),
        Check::at_most(
            "largest |u − u_1d|/u_1d, whole column (regression gate)",
            m.max_deviation,
            v.max_deviation,
        )
        .with_detail(at_height(m.max_deviation_z)),
        Check::at_most("E_u target (docs/validation.md §1)", m.e_u, target_u).target(),
        Check::at_most(
            "E_u whole column target",
            m.e_u_column,
            target_for(&E_U_COLUMN_TARGETS, dp),
        )
        .target(),
        Check::at_most(
            "largest |u − u_1d|/u_1d target",
            m.max_deviation,
            target_for(&MAX_DEVIATION_TARGETS, dp),
        )
        .with_detail(at_height(m.max_deviation_z))
        .target(),
        Check::at_most(
            "|top-bin deviation| (target at 2 mm)",
            m.surface_deviation.abs(),
            SURFACE_DEVIATION_2MM,
        )
        .with_detail(format!(
            "{:+.2} % {}",
            100.0 * m.surface_deviation,
            at_height(m.surface_deviation_z)
        ))
        .target(),
        Check::at_most(
            "pressure-pair share of mid-depth shear (target at 2 mm)",
            m.pressure_share_mid,
            PRESSURE_SHARE,
        )
        .target(),
    ]
}

/// Target E_u of an SPH run against the 1-D transient of its own closure
/// from the same start over the same window (-), docs/validation.md §5a.
pub const E_U_CLOSURE: f64 = 0.05;

/// The per-closure verification of the runs given (label, metrics): those
/// whose closure is not the reference's (the mixing-length runs are gated by
/// [`verify_checks`]); E_u against its own closure's 1-D transient, gated
/// at `verify.e_u_closure` of the case (a regression gate) and reported
/// against its target.
pub fn closure_checks<'a>(
    case: &Case,
    runs: impl IntoIterator<Item = (&'a str, &'a RunMetrics)>,
) -> Vec<Check> {
    runs.into_iter()
        .flat_map(|(label, m)| {
            [
                Check::at_most(
                    format!("E_u vs own-closure 1-D transient, {label} (regression gate)"),
                    m.e_u_closure,
                    case.verify.e_u_closure,
                ),
                Check::at_most(
                    format!("E_u vs own-closure 1-D transient, {label}"),
                    m.e_u_closure,
                    E_U_CLOSURE,
                )
                .target(),
            ]
        })
        .collect()
}

/// One row of a refinement study as the targets need it.
#[derive(Debug, Clone, Copy)]
pub struct CostRow<'a> {
    /// Scheme label.
    pub scheme: &'a str,
    /// d_p (m).
    pub dp: f64,
    /// Metrics.
    pub metrics: &'a RunMetrics,
    /// Wall seconds per physical second.
    pub cost: f64,
}

/// The targets of the default scheme in a refinement study, reported (not
/// gating): E_u ≤ 0.05 at 4 mm and ≤ 0.03 at 2 mm; over the whole column
/// E_u ≤ 0.03 / 0.015 and the largest pointwise deviation ≤ 5 % / 3 % at
/// 4 / 2 mm, the top bin within 3 % at 2 mm; pressure-pair share of
/// the mid-depth shear ≤ 10 % at 2 mm, plane-flux total within 5 % of
/// ρgS0(H − z), and a cost per physical second at most 2× the `paper`
/// scheme's at the same d_p.
pub fn converge_checks(rows: &[CostRow]) -> Vec<Check> {
    let mut out = Vec::new();
    for r in rows.iter().filter(|r| r.scheme == "default") {
        let mm = r.dp * 1e3;
        let m = r.metrics;
        if let Some(b) = e_u_target_at(r.dp) {
            out.push(Check::at_most(format!("E_u at d_p = {mm} mm"), m.e_u, b).target());
        }
        if let Some(b) = target_at(&E_U_COLUMN_TARGETS, r.dp) {
            out.push(
                Check::at_most(
                    format!("E_u whole column at d_p = {mm} mm"),
                    m.e_u_column,
                    b,
                )
                .target(),
            );
        }
        if let Some(b) = target_at(&MAX_DEVIATION_TARGETS, r.dp) {
            out.push(
                Check::at_most(
                    format!("largest |u − u_1d|/u_1d at d_p = {mm} mm"),
                    m.max_deviation,
                    b,
                )
                .with_detail(at_height(m.max_deviation_z))
                .target(),
            );
        }
        if same_spacing(r.dp, E_U_TARGETS[1].0) {
            out.push(
                Check::at_most(
                    format!("|top-bin deviation| at d_p = {mm} mm"),
                    m.surface_deviation.abs(),
                    SURFACE_DEVIATION_2MM,
                )
                .with_detail(format!(
                    "{:+.2} % {}",
                    100.0 * m.surface_deviation,
                    at_height(m.surface_deviation_z)
                ))
                .target(),
            );
            out.push(
                Check::at_most(
                    format!("pressure-pair share of mid-depth shear at d_p = {mm} mm"),
                    m.pressure_share_mid,
                    PRESSURE_SHARE,
                )
                .target(),
            );
        }
        out.push(
            Check::at_most(
                format!("E_τ plane-flux total at d_p = {mm} mm"),
                m.e_tau_total,
                E_TAU_PLANE,
            )
            .target(),
        );
        if let Some(p) = rows
            .iter()
            .find(|p| p.scheme == "paper" && same_spacing(p.dp, r.dp))
        {
            out.push(
                Check::at_most(
                    format!("cost per physical second / paper scheme's at d_p = {mm} mm"),
                    r.cost / p.cost,
                    COST_RATIO,
                )
                .target(),
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metrics(e_u_column: f64, max_deviation: f64, surface: f64) -> RunMetrics {
        RunMetrics {
            e_u: 0.02,
            e_u_column,
            max_deviation,
            max_deviation_z: 0.0465,
            surface_deviation: surface,
            surface_deviation_z: 0.0465,
            bins_column: 12,
            e_u_transient: 0.02,
            e_u_closure: 0.02,
            e_tau_total: 0.01,
            e_tau_bins: 0.1,
            e_tau_model: 0.1,
            pressure_share_mid: 0.0,
            pressure_stress_mid: 0.0,
            nu_numerical_mid: 0.0,
            nu_t_mid: 2e-4,
            model_stress_mid: 1.0,
            q_ratio: 0.98,
            trend: 0.001,
            steady: true,
            steadiness_judged: true,
            bins: 10,
        }
    }

    fn find<'a>(checks: &'a [Check], name: &str) -> &'a Check {
        checks
            .iter()
            .find(|c| c.name.starts_with(name))
            .unwrap_or_else(|| panic!("no check {name} in {checks:?}"))
    }

    #[test]
    fn gates_per_resolution() {
        // the paper case as given (2 mm) takes [verify], a quick run
        // [verify.quick]: the SPS own-closure error measured 0.29 at 2 mm
        // passes its 2 mm gate and would fail the 4 mm one
        let paper = Case::paper();
        let quick = crate::schemes::quick_case(&paper).unwrap();
        assert_eq!(paper.sph.particle_spacing, 0.002);
        assert_eq!(quick.sph.particle_spacing, 0.004);
        assert_eq!(quick.verify.gates, paper.verify.quick);
        assert_ne!(paper.verify.gates, paper.verify.quick);
        let m = RunMetrics {
            e_u_closure: 0.2914,
            ..metrics(0.01, 0.03, 0.0)
        };
        let gate = |case: &Case| {
            closure_checks(case, [("SPS", &m)])
                .into_iter()
                .find(|c| c.gate)
                .unwrap()
        };
        assert!(gate(&paper).passed);
        assert!(!gate(&quick).passed);
        // the quick gates keep their origin, for the report and messages
        assert!(quick
            .origins
            .of("verify.e_u")
            .starts_with("verify.quick.e_u"));
        // each gate of [verify.quick] is a key a case can set
        let tight = paper
            .with_overrides(&["verify.quick.e_u_closure=0.1"])
            .unwrap();
        let q = crate::schemes::quick_case(&tight).unwrap();
        assert_eq!(q.verify.e_u_closure, 0.1);
        assert_eq!(tight.verify.e_u_closure, paper.verify.e_u_closure);
        let err = paper
            .with_overrides(&["verify.quick.e_u=-1"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("verify.quick.e_u"), "{err}");
    }

    #[test]
    fn whole_column_gates_fail_and_targets_only_miss() {
        let case = crate::schemes::quick_case(&Case::paper()).unwrap();
        let (g_col, g_max) = (case.verify.e_u_column, case.verify.max_deviation);
        // the whole-column E_u is gated at its 4 mm target (docs/validation.md
        // §1); the largest deviation has a regression gate above its target
        assert_eq!(g_col, 0.03);
        assert!(g_max > 0.05);
        // inside the gates, the deviation outside its 4 mm target: passes,
        // with that target (and the top bin's) reported as missed
        let m = metrics(0.9 * g_col, 0.5 * (g_max + 0.05), -0.06);
        let c = verify_checks(&case, &m);
        assert!(crate::report::reasons(&c).is_empty(), "{c:?}");
        let t = find(&c, "E_u whole column target");
        assert!(!t.gate && t.passed, "{t:?}");
        for name in ["largest |u − u_1d|/u_1d target", "|top-bin deviation|"] {
            let t = find(&c, name);
            assert!(!t.gate && !t.passed, "{t:?}");
        }
        assert_eq!(find(&c, "E_u whole column target").tolerance, 0.03);
        assert_eq!(find(&c, "largest |u − u_1d|/u_1d target").tolerance, 0.05);
        assert_eq!(find(&c, "|top-bin deviation|").value, 0.06);
        assert!(find(&c, "largest |u − u_1d|/u_1d target")
            .detail
            .contains("46.5 mm"));
        // above each gate: the run fails with that reason
        let m = metrics(g_col * 1.01, 0.01, 0.0);
        let r = crate::report::reasons(&verify_checks(&case, &m));
        assert_eq!(r.len(), 1, "{r:?}");
        assert!(r[0].starts_with("E_u whole column"), "{r:?}");
        let m = metrics(0.01, g_max * 1.01, 0.0);
        let r = crate::report::reasons(&verify_checks(&case, &m));
        assert_eq!(r.len(), 1, "{r:?}");
        assert!(r[0].starts_with("largest |u − u_1d|/u_1d"), "{r:?}");
        // a non-finite metric fails its gate
        let m = metrics(f64::NAN, 0.01, 0.0);
        assert_eq!(crate::report::reasons(&verify_checks(&case, &m)).len(), 1);
        // the targets at 2 mm are the tighter ones
        let fine = case
            .with_overrides(&["sph.particle_spacing=0.002"])
            .unwrap();
        let c = verify_checks(&fine, &metrics(0.02, 0.04, 0.02));
        assert_eq!(find(&c, "E_u whole column target").tolerance, 0.015);
        assert_eq!(find(&c, "largest |u − u_1d|/u_1d target").tolerance, 0.03);
        assert!(find(&c, "|top-bin deviation|").passed);
    }

    #[test]
    fn converge_targets_by_spacing() {
        let (coarse, fine) = (metrics(0.02, 0.04, -0.05), metrics(0.01, 0.02, -0.02));
        let rows = [
            CostRow {
                scheme: "default",
                dp: 0.004,
                metrics: &coarse,
                cost: 1.0,
            },
            CostRow {
                scheme: "default",
                dp: 0.002,
                metrics: &fine,
                cost: 1.0,
            },
        ];
        let c = converge_checks(&rows);
        assert!(c.iter().all(|c| !c.gate));
        assert_eq!(find(&c, "E_u whole column at d_p = 4 mm").tolerance, 0.03);
        assert_eq!(find(&c, "E_u whole column at d_p = 2 mm").tolerance, 0.015);
        assert_eq!(
            find(&c, "largest |u − u_1d|/u_1d at d_p = 2 mm").tolerance,
            0.03
        );
        // the top-bin target only at 2 mm
        assert!(find(&c, "|top-bin deviation| at d_p = 2 mm").passed);
        assert!(!c
            .iter()
            .any(|c| c.name == "|top-bin deviation| at d_p = 4 mm"));
    }

    #[test]
    fn e_u_targets_by_spacing() {
        assert_eq!(e_u_target_at(0.004), Some(0.05));
        assert_eq!(e_u_target_at(0.002), Some(0.03));
        assert_eq!(e_u_target_at(0.005), None);
        assert_eq!(e_u_target(0.005), 0.05);
        assert_eq!(e_u_target(0.004), 0.05);
        assert_eq!(e_u_target(0.002), 0.03);
        assert_eq!(e_u_target(0.001), 0.03);
        assert_eq!(target_at(&E_U_COLUMN_TARGETS, 0.002), Some(0.015));
        assert_eq!(target_for(&MAX_DEVIATION_TARGETS, 0.005), 0.05);
        assert_eq!(target_for(&MAX_DEVIATION_TARGETS, 0.001), 0.03);
    }
}
