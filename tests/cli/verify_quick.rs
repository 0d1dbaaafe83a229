//! SPH verification in CI (docs/validation.md): the quick cross-check of the
//! paper case at d_p = 4 mm, run through the real binary (`roughbed verify
//! --quick`, the README's main job) plus one extra start and one broken
//! configuration through the harness library.
//!
//! * the default scheme reproduces the 1-D reference (E_u within the CI bound
//!   of the case, `verify.e_u`), the plane-flux total stress matches the
//!   linear law ρgS0(H − z) (E_τ ≤ `verify.e_tau`), the flow is steady, and
//!   `verify` exits 0;
//! * the whole-column metrics (docs/validation.md §1) are reported, finite
//!   and within their regression gates `verify.e_u_column` and
//!   `verify.max_deviation`; the top bin lies in the surface layer the band
//!   metric leaves out;
//! * the paper's plain scheme on the same run is at least 8× worse in E_u
//!   and carries at least 10× the pressure-pair share of mid-depth shear —
//!   the counter-example the default scheme fixes;
//! * the SPS closure carries far less modelled stress than the mixing length
//!   (ratio < 0.2 at mid-depth), and its run follows the 1-D SPS transient
//!   within `verify.e_u_closure`;
//! * started from above (1.15× the 1-D profile) the default scheme ends with
//!   the same averaged profile as from below (0.85×, the default start);
//! * a deliberately wrong SPH configuration (bed drag switched off in SPH
//!   but not in the 1-D reference) fails verification with the E_u reason.
//! * the bundled k-ε case (`verify --quick kazemi2017-keps`) passes its own
//!   gates, and its SPH k-ε follows the column's k-ε in u, k and ν_t.
//!
//! Averaging starts no earlier than the time the 1-D spin-up needs to relax
//! from the start to within 1 % (agreement is earned, not inherited).

use std::path::Path;

use physics::{Case, TurbulenceModel};
use serde_json::Value;
use verify::measure::Reference;
use verify::report::closure_label;
use verify::run::{Options, Run, Window};
use verify::schemes::quick_case;

use crate::util::roughbed;

fn quiet(_: &str, _: &sph::Progress) {}

/// A child process that is killed if the test fails before waiting for it.
struct KillOnDrop(std::process::Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        if let Ok(None) = self.0.try_wait() {
            self.0.kill().ok();
            self.0.wait().ok();
        }
    }
}

fn metric(run: &Value, key: &str) -> f64 {
    run["metrics"][key]
        .as_f64()
        .unwrap_or_else(|| panic!("metric {key} missing in {run}"))
}

/// The run of `summary.json` labelled `label`.
fn run<'a>(summary: &'a Value, label: &str) -> &'a Value {
    summary["runs"]
        .as_array()
        .expect("summary.json lists its runs")
        .iter()
        .find(|r| r["label"] == label)
        .unwrap_or_else(|| panic!("no run `{label}` in {summary}"))
}

/// The columns `names` of a CSV file of the harness (a header line, then
/// numbers), each read by its header name.
fn read_columns<const N: usize>(path: &std::path::Path, names: [&str; N]) -> [Vec<f64>; N] {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header line").split(',').collect();
    let at = names.map(|n| {
        header
            .iter()
            .position(|h| *h == n)
            .unwrap_or_else(|| panic!("{}: no column {n} in {header:?}", path.display()))
    });
    let mut out = names.map(|_| Vec::new());
    for line in lines {
        let cols: Vec<&str> = line.split(',').collect();
        for (col, &i) in out.iter_mut().zip(&at) {
            col.push(cols[i].parse().unwrap());
        }
    }
    out
}

/// The default scheme reproduces the 1-D reference: E_u and the plane-flux
/// E_τ within the case's CI gates, the flow steady, and `verify` exits 0.
fn default_scheme_meets_the_gates(
    case: &Case,
    def: &Value,
    summary: &Value,
    status: std::process::ExitStatus,
) {
    let e_u = metric(def, "e_u");
    assert!(
        e_u <= case.verify.e_u,
        "E_u = {e_u} above the CI bound {}",
        case.verify.e_u
    );
    let e_tau = metric(def, "e_tau_total");
    assert!(
        e_tau <= case.verify.e_tau,
        "E_tau (plane flux) = {e_tau} above {}",
        case.verify.e_tau
    );
    assert_eq!(
        def["metrics"]["steady"],
        Value::Bool(true),
        "default-scheme flow not steady"
    );
    assert!(
        status.success(),
        "verify --quick failed: {:?}",
        summary["failures"]
    );
}

/// The whole-column metrics (the whole column 0 < z < H, surface layer
/// included) are finite and within their regression gates, the top bin
/// lies in the surface layer the band metric leaves out, and the report
/// and its figure show them.
fn whole_column_metrics_are_reported(case: &Case, def: &Value, summary: &Value, dir: &Path) {
    let e_col = metric(def, "e_u_column");
    assert!(
        e_col.is_finite() && e_col <= case.verify.e_u_column,
        "whole-column E_u = {e_col} above the regression gate {}",
        case.verify.e_u_column
    );
    let (dev, dev_z) = (metric(def, "max_deviation"), metric(def, "max_deviation_z"));
    assert!(
        dev.is_finite() && dev <= case.verify.max_deviation,
        "largest deviation {dev} at z = {dev_z} m above the regression gate {}",
        case.verify.max_deviation
    );
    let depth = case.flow.depth;
    assert!(dev_z > 0.0 && dev_z < depth, "max_deviation_z = {dev_z}");
    let (top, top_z) = (
        metric(def, "surface_deviation"),
        metric(def, "surface_deviation_z"),
    );
    assert!(
        top.is_finite() && top.abs() <= dev,
        "top-bin deviation {top}"
    );
    assert!(
        top_z > case.surface_band() && top_z < depth,
        "top bin at z = {top_z} m is not in the surface layer {} .. {depth} m",
        case.surface_band()
    );
    assert!(metric(def, "bins_column") > metric(def, "bins"));
    assert_eq!(summary["units"]["max_deviation_z"], "m");
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for needle in [
        "E_u whole column 0 < z < H (regression gate)",
        "E_u whole column target",
        "h_deviation.svg",
    ] {
        assert!(report.contains(needle), "report.md lacks {needle}");
    }
    assert!(dir.join("h_deviation.svg").is_file());
}

/// The paper's plain scheme on the same start and time is the
/// counter-example the default scheme fixes: at least 8× its E_u and 10×
/// its pressure-pair share of mid-depth shear. Measured
/// (kernel-gradient-corrected default, docs/validation.md §3): E_u 0.027 vs
/// 0.356 (1/13) and pressure share ≈ 0 vs 0.61; the bounds are the measured
/// ratios with a margin of 1.6× (E_u) and 6× (share).
fn paper_scheme_is_the_counter_example(def: &Value, paper: &Value) {
    let (e_u, e_paper) = (metric(def, "e_u"), metric(paper, "e_u"));
    assert!(
        e_u <= e_paper / 8.0,
        "default E_u {e_u} not an eighth of the paper scheme's {e_paper}"
    );
    let (s_def, s_paper) = (
        metric(def, "pressure_share_mid"),
        metric(paper, "pressure_share_mid"),
    );
    assert!(
        s_def.abs() <= s_paper / 10.0,
        "default pressure share {s_def} not a tenth of the paper scheme's {s_paper}"
    );
}

/// SPS carries far less modelled stress at mid-depth than the mixing length
/// (ratio < 0.2) and follows the 1-D transient of its own closure within
/// `verify.e_u_closure` (docs/validation.md §5a); against the mixing-length
/// reference it is far off (the modelling result, not a verification
/// failure).
fn sps_follows_its_own_closure(case: &Case, def: &Value, sps: &Value) {
    let ratio = metric(sps, "model_stress_mid") / metric(def, "model_stress_mid");
    assert!(
        ratio < 0.2,
        "SPS / mixing-length modelled stress at mid-depth = {ratio}"
    );
    let own = metric(sps, "e_u_closure");
    assert!(
        own.is_finite() && own <= case.verify.e_u_closure,
        "SPS vs the 1-D SPS transient: E_u {own} > {}",
        case.verify.e_u_closure
    );
    assert!(metric(sps, "e_u") > 2.0 * own);
}

/// Start independence: the averaged profile of the binary's default run
/// (from 0.85×, its `profile.csv`) and of the run from 1.15× differ by no
/// more than the CI bounds on E_u (band) and on the whole-column E_u — two
/// runs that each satisfy one against the same reference must not differ
/// from each other by more.
fn profile_is_independent_of_the_start(case: &Case, profile_csv: &Path, u_up: &[f64]) {
    let [z, u_low] = read_columns(profile_csv, ["z_in_m", "u_in_m_per_s"]);
    assert_eq!(z.len(), u_up.len(), "the two runs' bins differ");
    let compare = |top: f64| {
        // bins with samples in both runs (a top bin can be empty in one)
        let keep: Vec<usize> = (0..z.len())
            .filter(|&k| z[k] > 0.0 && z[k] < top && u_low[k].is_finite() && u_up[k].is_finite())
            .collect();
        let a: Vec<f64> = keep.iter().map(|&k| u_up[k]).collect();
        let b: Vec<f64> = keep.iter().map(|&k| u_low[k]).collect();
        verify::metrics::relative_l2(&a, &b).unwrap()
    };
    let (diff, diff_col) = (compare(case.surface_band()), compare(case.flow.depth));
    assert!(
        diff <= case.verify.e_u,
        "profiles from 0.85x and 1.15x differ by {diff} (relative L2, 0 < z < H - 2h)"
    );
    assert!(
        diff_col <= case.verify.e_u_column,
        "profiles from 0.85x and 1.15x differ by {diff_col} over the whole column"
    );
}

/// One `verify --quick` of the binary (its three runs) and one run from
/// 1.15× through the library, side by side; the checks above read their
/// outputs (each SPH run costs minutes, so they are shared).
#[test]
fn quick_verify_default_paper_sps_and_start_independence() {
    let dir = std::env::temp_dir().join(format!("roughbed-verify-quick-{}", std::process::id()));
    // The binary's three runs share the cores with the 1.15x run below,
    // which goes side by side on one thread (results do not depend on it).
    let mut child = KillOnDrop(
        roughbed()
            .args(["verify", "--quick", "--quiet", "--out"])
            .arg(&dir)
            .spawn()
            .unwrap(),
    );
    let case = quick_case(&Case::paper()).unwrap();
    let high = Reference::new(&case, 1.15, case.sph.t_end).unwrap();
    let window = Window::after_relaxation(&case, &high);
    let one_thread = Options {
        threads: Some(1),
        ..Default::default()
    };
    let up = Run::of_study("default from 1.15x", &case, 1.15, window, None)
        .cross_check(&high, &one_thread, &mut quiet)
        .unwrap();
    println!("default scheme from 1.15x: {:?}", up.metrics);
    let status = child.0.wait().unwrap();
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    println!("{}", serde_json::to_string_pretty(&summary).unwrap());
    let ml = closure_label(TurbulenceModel::MixingLength);
    let sps = closure_label(TurbulenceModel::Sps);
    let def = run(&summary, &format!("{ml} (default scheme)"));
    let paper = run(&summary, &format!("{ml} (paper scheme)"));
    let sps = run(&summary, &format!("{sps} (default scheme)"));

    default_scheme_meets_the_gates(&case, def, &summary, status);
    whole_column_metrics_are_reported(&case, def, &summary, &dir);
    paper_scheme_is_the_counter_example(def, paper);
    sps_follows_its_own_closure(&case, def, sps);
    profile_is_independent_of_the_start(
        &case,
        &dir.join("sph-default").join("profile.csv"),
        &up.output.profile.u,
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn verification_fails_when_sph_drag_is_switched_off() {
    let case = quick_case(&Case::paper()).unwrap();
    let reference = Reference::new(&case, 1.0, 0.0).unwrap();
    // SPH without bed drag, 1-D with it: the SPH flow accelerates away from
    // the reference. A short run is enough to see it: averaged over
    // 0.5–1 s, E_u is about three times the gate (0.12, q 9 % high).
    let wrong = case.with_overrides(&["bed.drag_coefficient=0"]).unwrap();
    let window = Window {
        average_from: 0.5,
        t_end: 1.0,
    };
    let r = Run::of_study("no drag", &wrong, 1.0, window, None)
        .cross_check(&reference, &Options::default(), &mut quiet)
        .unwrap();
    let checks = verify::targets::verify_checks(&case, &r.metrics);
    let reasons = verify::report::reasons(&checks);
    println!("drag off: {:?}; reasons {reasons:?}", r.metrics);
    assert!(
        reasons.iter().any(|s| s.starts_with("E_u")),
        "expected an E_u failure, got {reasons:?}"
    );
    assert!(r.metrics.q_ratio > 1.0 + case.verify.e_u);
}

/// The bundled k-ε case (`cases/kazemi2017-keps.toml`) through the binary:
/// `verify --quick kazemi2017-keps` passes the case's own gates (exit 0),
/// its report and gates name the closure, and the SPH k-ε follows the
/// column's k-ε, the same closure solved by two independent
/// discretisations (docs/validation.md §8a). One run serves all checks.
///
/// Tolerances: E_u ≤ 0.05 against the column's k-ε (steady and the
/// transient from the same start) is the verification target of the
/// closure (measured 0.037, dominated by the top particle row of the drag
/// zone, the kernel-width limit of §1); q within 2 % (measured +0.8 %); the
/// plane-flux total within the case's E_τ gate; and the transported fields
/// themselves between the drag-zone top and the surface band (H − 2h): k
/// within 10 % (measured −5 … +2 %) and ν_t within 15 % (measured
/// −10 … −4 %) of the column's.
#[test]
fn the_k_epsilon_case_follows_the_column_k_epsilon_and_passes_its_gates() {
    let dir = std::env::temp_dir().join(format!("roughbed-verify-keps-{}", std::process::id()));
    let o = roughbed()
        .args([
            "verify",
            "-q",
            "--quick",
            "kazemi2017-keps",
            "--no-paper",
            "--no-sps",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("k-ε (default scheme)"), "{report}");
    // the gate names the closure too, not only the run
    assert!(report.contains("E_u (k-ε, default scheme)"), "{report}");
    for other in [
        "mixing length (default scheme)",
        "mixing length, default scheme",
    ] {
        assert!(!report.contains(other), "{report}");
    }

    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let keps = closure_label(TurbulenceModel::KEpsilon);
    let r = run(&summary, &format!("{keps} (default scheme)"));
    let e_u = metric(r, "e_u");
    assert!(e_u <= 0.05, "E_u vs the column's k-ε = {e_u}");
    let e_u_closure = metric(r, "e_u_closure");
    assert!(e_u_closure <= 0.05, "E_u vs its transient = {e_u_closure}");
    let q_ratio = metric(r, "q_ratio");
    assert!((q_ratio - 1.0).abs() < 0.02, "q / q_1d = {q_ratio}");
    let case = quick_case(&Case::bundled("kazemi2017-keps", &[]).unwrap().unwrap()).unwrap();
    let e_tau = metric(r, "e_tau_total");
    assert!(e_tau <= case.verify.e_tau, "E_τ = {e_tau}");
    assert_eq!(r["metrics"]["steady"], Value::Bool(true), "not steady");

    let steady = column::solve_steady(&case).unwrap();
    let t = steady.turbulence.as_ref().expect("k-ε fields");
    let at = |v: &[f64], z: f64| {
        let i = t.z.partition_point(|&x| x < z).clamp(1, t.z.len() - 1);
        let s = (z - t.z[i - 1]) / (t.z[i] - t.z[i - 1]);
        v[i - 1] + s * (v[i] - v[i - 1])
    };
    let [z_mean, k, nut] = read_columns(
        &dir.join("sph-default").join("profile.csv"),
        ["z_mean_in_m", "k_in_m2_per_s2", "nut_in_m2_per_s"],
    );
    let band = case.surface_band();
    let mut checked = 0;
    for i in 0..z_mean.len() {
        let z = z_mean[i];
        if !(z > case.drag_top() && z < band) {
            continue;
        }
        let (k, nut) = (k[i] / at(&t.k, z), nut[i] / at(&t.nut, z));
        assert!((k - 1.0).abs() < 0.10, "z = {z}: k / k_1d = {k}");
        assert!((nut - 1.0).abs() < 0.15, "z = {z}: ν_t / ν_t,1d = {nut}");
        checked += 1;
    }
    assert!(checked >= 6, "{checked} bins in the band");
    std::fs::remove_dir_all(&dir).ok();
}
