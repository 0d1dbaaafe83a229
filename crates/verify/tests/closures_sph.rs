//! The SPS-Smagorinsky closure's SPH implementation against the column
//! under the same closure, where the column is the right reference
//! (docs/validation.md §5a). The k-ε closure's counterpart (§8a) runs
//! through the binary with the bundled k-ε case's gates, in
//! `tests/cli/verify_quick.rs`, one run serving both.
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
use verify::studies::verify::{plan, VerifyOptions};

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
