//! The one table of gates and targets (docs/validation.md §1).
//!
//! * **Gates** fail a run (exit status 4). Their bounds are the case's
//!   `[verify]` keys (`verify.e_u`, `verify.e_tau`, `verify.steadiness`), so
//!   a case file can tighten them; for a refinement study the gate is that
//!   the default scheme's errors decrease.
//! * **Targets** are reported with pass/miss and never fail a run: the
//!   constants below.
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

/// The spacings (m) the E_u targets are tabulated at, with their targets.
pub const E_U_TARGETS: [(f64, f64); 2] = [(0.004, E_U_4MM), (0.002, E_U_2MM)];

/// Whether two spacings are the same tabulated spacing (1e-9 m apart at most).
pub fn same_spacing(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

/// The E_u target tabulated exactly at `dp` (m), if any (refinement rows).
pub fn e_u_target_at(dp: f64) -> Option<f64> {
    E_U_TARGETS
        .iter()
        .find(|(d, _)| same_spacing(*d, dp))
        .map(|&(_, t)| t)
}

/// The E_u target of a single run at `dp` (m): the 4 mm target at 4 mm and
/// coarser, the 2 mm target below.
pub fn e_u_target(dp: f64) -> f64 {
    if dp >= E_U_TARGETS[0].0 - 1e-12 {
        E_U_4MM
    } else {
        E_U_2MM
    }
}

/// Gates and targets of a default-scheme `verify` run.
pub fn verify_checks(case: &Case, m: &RunMetrics) -> Vec<Check> {
    let v = &case.verify;
    let target_u = e_u_target(case.sph.particle_spacing);
    vec![
        Check::at_most("E_u (mixing length, default scheme)", m.e_u, v.e_u),
        Check::at_most("E_τ plane-flux total", m.e_tau_total, v.e_tau),
        Check::at_most(
            "|discharge trend| over averaging window",
            m.trend.abs(),
            v.steadiness,
        )
        .with_detail("a flow still accelerating or decaying is not converged"),
        Check::at_most("E_u target (docs/validation.md §1)", m.e_u, target_u).target(),
        Check::at_most(
            "pressure-pair share of mid-depth shear (target at 2 mm)",
            m.pressure_share_mid,
            PRESSURE_SHARE,
        )
        .target(),
    ]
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
/// gating): E_u ≤ 0.05 at 4 mm and ≤ 0.03 at 2 mm, pressure-pair share of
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
        if same_spacing(r.dp, E_U_TARGETS[1].0) {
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

    #[test]
    fn e_u_targets_by_spacing() {
        assert_eq!(e_u_target_at(0.004), Some(0.05));
        assert_eq!(e_u_target_at(0.002), Some(0.03));
        assert_eq!(e_u_target_at(0.005), None);
        assert_eq!(e_u_target(0.005), 0.05);
        assert_eq!(e_u_target(0.004), 0.05);
        assert_eq!(e_u_target(0.002), 0.03);
        assert_eq!(e_u_target(0.001), 0.03);
    }
}
