//! SPH verification in CI (issues 5 and 6): the quick cross-check of the
//! paper case at d_p = 4 mm.
//!
//! * the default scheme reproduces the 1-D reference (E_u within the CI bound
//!   of the case, `verify.e_u`), the plane-flux total stress matches the
//!   linear law ρgS0(H − z) (E_τ ≤ `verify.e_tau`), and the flow is steady;
//! * it does so from below (0.7× the 1-D profile) and from above (1.3×),
//!   ending with the same averaged profile (the result does not depend on
//!   the start);
//! * the paper's plain scheme on the same run is at least 3× worse in E_u
//!   and carries at least 3× the pressure-pair share of mid-depth shear —
//!   the counter-example the default scheme fixes;
//! * a deliberately wrong SPH configuration (bed drag switched off in SPH
//!   but not in the 1-D reference) fails verification with the E_u reason.
//!
//! Averaging starts no earlier than the time the 1-D spin-up needs to relax
//! from the start to within 1 % (agreement is earned, not inherited).

use physics::Case;
use verify::harness::{self, Reference, RunPlan, PAPER_SCHEME, QUICK_SPACING};

fn quick_case() -> Case {
    Case::paper()
        .with_overrides(&[&format!("sph.particle_spacing={QUICK_SPACING}")])
        .unwrap()
}

fn plan(label: &str, case: &Case, start: f64, reference: &Reference) -> RunPlan {
    let (average_from, t_end) = harness::timing(case, reference);
    RunPlan {
        label: label.into(),
        case: case.clone(),
        start_scale: start,
        average_from,
        t_end,
        threads: None,
        out_dir: None,
    }
}

fn quiet(_: &str, _: &sph::Progress) {}

#[test]
fn quick_cross_check_default_scheme_paper_scheme_and_start_independence() {
    let case = quick_case();
    let low = Reference::new(&case, 0.7, case.sph.t_end).unwrap();
    let high = Reference::new(&case, 1.3, case.sph.t_end).unwrap();
    // the averaging window starts after the 1-D relaxation time from each start
    let (avg_low, _) = harness::timing(&case, &low);
    assert!(avg_low >= low.relaxation_time);

    let def =
        harness::cross_check(&plan("default 0.7", &case, 0.7, &low), &low, &mut quiet).unwrap();
    let m = &def.metrics;
    println!("default scheme from 0.7x: {m:?}");
    assert!(
        m.e_u <= case.verify.e_u,
        "E_u = {} above the CI bound {}",
        m.e_u,
        case.verify.e_u
    );
    assert!(
        m.e_tau_total <= case.verify.e_tau,
        "E_tau (plane-flux total) = {} above {}",
        m.e_tau_total,
        case.verify.e_tau
    );
    assert!(
        m.steady,
        "default-scheme flow not steady: trend {} over the averaging window",
        m.trend
    );

    // start independence: from above the reference the same profile results.
    let up =
        harness::cross_check(&plan("default 1.3", &case, 1.3, &high), &high, &mut quiet).unwrap();
    println!("default scheme from 1.3x: {:?}", up.metrics);
    let (lo, hi) = (0.0, case.flow.depth - 2.0 * case.smoothing_length());
    let sel = |r: &harness::RunResult| -> Vec<f64> {
        r.output
            .profile
            .z
            .iter()
            .zip(&r.output.profile.u)
            .filter(|(z, _)| **z > lo && **z < hi)
            .map(|(_, u)| *u)
            .collect()
    };
    let diff = verify::metrics::relative_l2(&sel(&up), &sel(&def)).unwrap();
    // Tolerance: the CI bound on E_u — two runs that each satisfy it against
    // the same reference must not differ from each other by more.
    assert!(
        diff <= case.verify.e_u,
        "profiles from 0.7x and 1.3x differ by {diff} (relative L2)"
    );

    // the paper's plain formulation on the same run, for the record
    let paper_case = case.with_overrides(PAPER_SCHEME).unwrap();
    let paper =
        harness::cross_check(&plan("paper 0.7", &paper_case, 0.7, &low), &low, &mut quiet).unwrap();
    println!("paper scheme from 0.7x: {:?}", paper.metrics);
    assert!(
        m.e_u <= paper.metrics.e_u / 3.0,
        "default E_u {} not a third of the paper scheme's {}",
        m.e_u,
        paper.metrics.e_u
    );
    assert!(
        m.pressure_share_mid <= paper.metrics.pressure_share_mid / 3.0,
        "default pressure share {} not a third of the paper scheme's {}",
        m.pressure_share_mid,
        paper.metrics.pressure_share_mid
    );
}

#[test]
fn verification_fails_when_sph_drag_is_switched_off() {
    let case = quick_case();
    let reference = Reference::new(&case, 1.0, 0.0).unwrap();
    // SPH without bed drag, 1-D with it: the SPH flow accelerates away from
    // the reference. A short run is enough to see it.
    let wrong = case.with_overrides(&["bed.drag_coefficient=0"]).unwrap();
    let p = RunPlan {
        label: "no drag".into(),
        case: wrong,
        start_scale: 1.0,
        average_from: 2.0,
        t_end: 4.0,
        threads: None,
        out_dir: None,
    };
    let r = harness::cross_check(&p, &reference, &mut quiet).unwrap();
    let checks = harness::checks(&case, &r.metrics);
    let reasons = verify::report::reasons(&checks);
    println!("drag off: {:?}; reasons {reasons:?}", r.metrics);
    assert!(
        reasons.iter().any(|s| s.starts_with("E_u")),
        "expected an E_u failure, got {reasons:?}"
    );
    assert!(r.metrics.q_ratio > 1.0 + case.verify.e_u);
}
