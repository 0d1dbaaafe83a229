//! Unit tests of plan and result files.

use std::path::PathBuf;

use super::results::RunRecord;
use super::*;
use crate::measure::RunMetrics;
use crate::studies::verify;

/// A plan reads back as written (cases equal, the same JSON), a plan of
/// another format is refused naming it, and an index outside the plan
/// is refused before any work (docs/usage.md §3.2).
#[test]
fn plan_round_trips_and_refuses_other_formats_and_indices() {
    let opts = verify::VerifyOptions {
        quick: false,
        start_scale: 1.0,
        out_dir: PathBuf::new(),
        threads: None,
        paper: true,
        sps: false,
    };
    let (plan, _) = verify::plan(&Case::bundled("laminar", &[]).unwrap().unwrap(), &opts).unwrap();
    let text = plan.to_json().unwrap();
    let back = StudyPlan::from_json(&text, Path::new("p.json")).unwrap();
    assert_eq!(back.runs.len(), 2);
    assert_eq!(back.runs[1].case, plan.runs[1].case);
    assert_eq!(serde_json::to_string_pretty(&back).unwrap(), text);

    let other = text.replacen(&format!("\"format\": {FORMAT}"), "\"format\": 7", 1);
    assert_ne!(other, text);
    let e = StudyPlan::from_json(&other, Path::new("p.json")).unwrap_err();
    assert!(matches!(e, PlanError::Version { found: 7, .. }), "{e}");
    assert!(e.to_string().contains("format 7"), "{e}");
    let e = StudyPlan::from_json("[1, 2]", Path::new("p.json")).unwrap_err();
    assert!(matches!(e, PlanError::Parse { .. }), "{e}");

    let e = run_index(&plan, "h", Path::new("unused"), 2, None, &mut |_, _| {}).unwrap_err();
    assert!(matches!(e, PlanError::Index { index: 2, runs: 2 }), "{e}");
    assert!(e.to_string().contains("allowed 0 <= --index <= 1"), "{e}");
    assert!(e.is_input());
}

/// A result record with NaN (an empty bin, an undefined metric) and
/// numbers that need all 17 digits reads back bit for bit; an
/// infinite value would not, and is what `run_index` refuses.
#[test]
fn a_result_with_nan_reads_back_bit_exactly() {
    let x = 0.1 + 0.2; // 0.30000000000000004
    let profile = sph::BinProfile {
        z: vec![x, 1.0 / 3.0],
        u: vec![f64::NAN, -2.5e-300],
        ..Default::default()
    };
    let plane_flux = sph::PlaneFlux {
        nu_numerical: vec![f64::NAN, x],
        ..Default::default()
    };
    let output = sph::RunOutput {
        profile,
        plane_flux,
        windows: vec![sph::WindowProfile {
            t0: 0.0,
            t1: x,
            u: vec![f64::NAN],
            u_mean: f64::NAN,
        }],
        history: vec![sph::HistoryRow {
            t: x,
            q: f64::NAN,
            kinetic_energy: 1e-17,
            u_max: 0.0,
            density_spread: 5e-324,
            dt: 1.0 / 7.0,
            z_mean: -0.0,
        }],
        trend: f64::NAN,
        steady: false,
        q_mean: x,
        stats: sph::RunStats {
            steps: 1,
            total_steps: 1,
            wall_seconds: x,
            fluid_particles: 2,
            wall_particles: 3,
            particle_steps_per_second: f64::NAN,
            dt_limit: sph::DtLimit::Cfl,
            dt: x,
            t: x,
        },
        interrupted: false,
    };
    let metrics: RunMetrics = serde_json::from_str(
        r#"{"e_u": 0.30000000000000004, "e_u_column": null, "max_deviation": 0.25,
                "max_deviation_z": null, "surface_deviation": -0.5, "surface_deviation_z": 1.0,
                "bins_column": 4, "e_u_transient": null, "e_u_closure": null, "e_tau_total": 1e-5,
                "e_tau_bins": 0.0, "e_tau_model": null, "pressure_share_mid": 0.5,
                "pressure_stress_mid": null, "nu_numerical_mid": null, "nu_t_mid": 1.0,
                "model_stress_mid": 2.0, "q_ratio": 1.0, "trend": null, "steady": true,
                "steadiness_judged": false, "bins": 3}"#,
    )
    .unwrap();
    assert!(metrics.e_u_transient.is_nan() && metrics.e_u_closure.is_nan());
    let record = RunRecord {
        format: FORMAT,
        roughbed_version: VERSION.into(),
        plan_hash: "h".into(),
        index: 0,
        result: crate::measure::RunResult {
            label: "l".into(),
            case: Case::bundled("laminar", &[]).unwrap().unwrap(),
            start_scale: 1.0,
            average_from: x,
            metrics,
            output,
        },
    };
    let text = serde_json::to_string(&record).unwrap();
    let back: RunRecord = serde_json::from_str(&text).unwrap();
    let (b, r) = (&back.result, &record.result);
    assert_eq!(
        format!("{:?}", (&b.metrics, &b.output)),
        format!("{:?}", (&r.metrics, &r.output))
    );
    assert_eq!(b.output.history[0].t.to_bits(), x.to_bits());
    assert_eq!(b.output.profile.u[1].to_bits(), (-2.5e-300f64).to_bits());
    assert_eq!(b.average_from.to_bits(), x.to_bits());
    assert_eq!(b.case, r.case);
    // an infinite value comes back as NaN: not exact, refused by run_index
    let mut inf = record;
    inf.result.output.q_mean = f64::INFINITY;
    let text = serde_json::to_string(&inf).unwrap();
    let back: RunRecord = serde_json::from_str(&text).unwrap();
    assert!(back.result.output.q_mean.is_nan());
}
