//! Each closure's SPH implementation against the column under the same
//! closure, where the column is the right reference (docs/validation.md
//! §5a, §8a): k-ε, and SPS-Smagorinsky at C_s = 0.5.
//!
//! **k-ε** (§8a): the paper
//! case with `turbulence.model = "k-epsilon"` at the CI size of `verify
//! --quick` (d_p = 4 mm), the SPH run started from 0.85 × the column's k-ε
//! steady state (u s, k s², ε s³) and averaged over the quick window, the
//! same closure solved by two independent discretisations.
//!
//! Tolerances: E_u ≤ 0.05 against the column's k-ε (steady and the
//! transient from the same start) is the verification target of the
//! closure (docs/validation.md §8a; measured 0.039, dominated by the top
//! particle row of the drag zone, the kernel-width limit of §1); q within
//! 2 % (measured +0.8 %); the plane-flux total within the case's E_τ gate
//! (measured 0.003); and the transported fields themselves between the
//! drag-zone top and H − 2h: k within 10 % (measured −5 … +2 %) and ν_t
//! within 15 % (measured −10 … −4 %) of the column's.
//!
//! **SPS** (§5a): at the case's C_s = 0.15 the SPH run carries most of its
//! stress in resolved fluctuations the 1-D SPS column cannot have, so the
//! comparison there is a modelling result (regression-gated in
//! `verify_quick`). At C_s = 0.5 the modelled stress dominates and the
//! column is the reference for the operator itself: E_u against the 1-D
//! SPS transient from the same start (0.85 × the mixing-length profile)
//! over the same window ≤ 0.05, the target of the closure's verification
//! (measured 0.012 at 4 mm and 0.0037 at 2 mm).

use physics::Case;
use verify::studies::verify::{plan, verify, VerifyOptions};

#[test]
fn sph_k_epsilon_follows_the_column_k_epsilon_at_4_mm() {
    let case = Case::paper()
        .with_overrides(&["turbulence.model=k-epsilon"])
        .unwrap();
    let out_dir = std::env::temp_dir().join(format!("roughbed-keps-sph-{}", std::process::id()));
    let o = verify(
        &case,
        &VerifyOptions {
            quick: true,
            start_scale: 0.85,
            out_dir: out_dir.clone(),
            threads: None,
            paper: false,
            sps: false,
        },
        &mut |_, _| {},
    )
    .unwrap();
    let r = &o.runs[0];
    let m = &r.metrics;
    assert_eq!(r.label, "k-ε (default scheme)");
    assert!(m.e_u <= 0.05, "E_u vs the column's k-ε = {}", m.e_u);
    assert!(
        m.e_u_closure <= 0.05,
        "E_u vs its transient = {}",
        m.e_u_closure
    );
    assert!((m.q_ratio - 1.0).abs() < 0.02, "q / q_1d = {}", m.q_ratio);
    assert!(
        m.e_tau_total <= case.verify.e_tau,
        "E_τ = {}",
        m.e_tau_total
    );
    assert!(m.steady, "not steady: trend {}", m.trend);

    let t = o.reference.steady.turbulence.as_ref().expect("k-ε fields");
    let at = |v: &[f64], z: f64| {
        let i = t.z.partition_point(|&x| x < z).clamp(1, t.z.len() - 1);
        let s = (z - t.z[i - 1]) / (t.z[i] - t.z[i - 1]);
        v[i - 1] + s * (v[i] - v[i - 1])
    };
    let pr = &r.output.profile;
    let band = o.case.surface_band();
    let mut checked = 0;
    for i in 0..pr.z.len() {
        let z = pr.z_mean[i];
        if !(z > o.case.drag_top() && z < band) {
            continue;
        }
        let (k, nut) = (pr.k[i] / at(&t.k, z), pr.nut[i] / at(&t.nut, z));
        assert!((k - 1.0).abs() < 0.10, "z = {z}: k / k_1d = {k}");
        assert!((nut - 1.0).abs() < 0.15, "z = {z}: ν_t / ν_t,1d = {nut}");
        checked += 1;
    }
    assert!(checked >= 6, "{checked} bins in the band");
    let _ = std::fs::remove_dir_all(out_dir);
}

#[test]
fn sph_sps_follows_the_column_sps_at_cs_0_5_at_4_mm() {
    let case = Case::paper()
        .with_overrides(&["turbulence.smagorinsky=0.5"])
        .unwrap();
    let opts = VerifyOptions {
        quick: true,
        start_scale: 0.85,
        out_dir: std::env::temp_dir(),
        threads: None,
        paper: false,
        sps: true,
    };
    let (plan, reference) = plan(&case, &opts).unwrap();
    // the SPS run alone (the mixing-length run is verify_quick's)
    let sps = plan
        .runs
        .iter()
        .find(|r| r.case.turbulence.model == physics::TurbulenceModel::Sps)
        .expect("an SPS run");
    assert_eq!(sps.case.turbulence.smagorinsky, 0.5);
    let sps = verify::run::Run {
        out_dir: None,
        ..sps.clone()
    };
    let r = sps
        .cross_check(&reference, &Default::default(), &mut |_, _| {})
        .unwrap();
    let m = &r.metrics;
    assert!(
        m.e_u_closure <= 0.05,
        "E_u vs the 1-D SPS transient = {}",
        m.e_u_closure
    );
}
