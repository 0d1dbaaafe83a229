//! `turbulence.model = "k-epsilon"` through the real binary: the column
//! commands run it (table, JSON, spin-up, regime warning), and `roughbed
//! sph` runs it from the column's k and ε, writing their bin averages
//! (docs/physics.md §2.1, docs/column.md §7, docs/sph.md §9).

use crate::util::{fails, read, run, stderr, stdout, tmp_dir};

const KEPS: &str = "turbulence.model=k-epsilon";

#[test]
fn column_prints_the_design_table() {
    let o = run(&["column", "--set", KEPS]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for needle in [
        "closure k-epsilon",
        "discharge q (z_b..H)",
        "Manning n",
        "k-epsilon wall cell",
    ] {
        assert!(out.contains(needle), "missing `{needle}` in:\n{out}");
    }
}

#[test]
fn column_json_has_finite_outputs_and_the_wall_function() {
    let o = run(&["column", "--set", KEPS, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("valid JSON");
    let q = v["q"].as_f64().unwrap();
    assert!(q.is_finite() && q > 0.0);
    // the mixing-length q of the paper case is 1.7726e-2; k-ε is ~23 % lower
    assert!((q / 1.7726e-2 - 1.0).abs() < 0.3, "{q}");
    let k = &v["k_epsilon"];
    assert!(k["wall_yplus_bed"].as_f64().unwrap() >= 30.0, "{k}");
    assert!(k["k_max"].as_f64().unwrap() > 0.0);
    // a mixing-length run has no k_epsilon block
    let o = run(&["column", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v.get("k_epsilon").is_none());
}

#[test]
fn spinup_runs_to_steady() {
    let o = run(&["spinup", "--set", KEPS, "--from-scale", "0.7", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let (q_end, q_s) = (
        v["q_end"].as_f64().unwrap(),
        v["q_steady"].as_f64().unwrap(),
    );
    assert!((q_end / q_s - 1.0).abs() <= 0.01, "{v}");
    assert!(v["t_steady"].as_f64().unwrap() > 0.0);
    let o = run(&["spinup", "--set", KEPS]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("time to steady"));
}

#[test]
fn low_reynolds_number_warns() {
    let o = run(&["column", "laminar", "--set", KEPS]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("warning: turbulence.model = \"k-epsilon\"") && err.contains("log layer"),
        "{err}"
    );
}

/// A short run from the column's k-ε state: k and ε are averaged per bin
/// (finite, positive, k of the order of the column's bulk k ≈ 3·10⁻³ m²/s²
/// at 0.85 × the steady state), where other closures write nan.
#[test]
fn sph_runs_k_epsilon_and_writes_k_and_epsilon() {
    let dir = tmp_dir("keps-sph");
    let o = run(&[
        "sph",
        "--set",
        KEPS,
        "--set",
        "sph.particle_spacing=0.004",
        "--set",
        "sph.average_from=0",
        "--init",
        "column",
        "--init-scale",
        "0.85",
        "--t-end",
        "0.05",
        "--out",
        dir.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = read(&dir.join("profile.csv"));
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (ik, ie, inut, is) = (
        col("k_in_m2_per_s2"),
        col("epsilon_in_m2_per_s3"),
        col("nut_in_m2_per_s"),
        col("samples"),
    );
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap())
                .collect::<Vec<f64>>()
        })
        // a bin no particle visited (the top one at 4 mm) is nan throughout
        .filter(|r| r[is] > 0.0)
        .collect();
    assert!(rows.len() > 10);
    for r in &rows {
        assert!(r[ik] > 1e-4 && r[ik] < 2e-2, "k = {}", r[ik]);
        assert!(r[ie] > 0.0 && r[ie].is_finite(), "ε = {}", r[ie]);
        assert!(r[inut] > 0.0 && r[inut] < 1e-3, "ν_t = {}", r[inut]);
    }
}

#[test]
fn misspelt_model_lists_k_epsilon() {
    fails(
        &["column", "--set", "turbulence.model=kepsilon"],
        2,
        &["turbulence.model", "\"k-epsilon\""],
    );
}

#[test]
fn calibrate_refuses_the_zero_reference_and_fits_the_drag() {
    fails(
        &[
            "calibrate",
            "--set",
            KEPS,
            "--key",
            "turbulence.zero_reference",
            "--discharge",
            "0.015",
            "--depth",
            "0.05",
        ],
        2,
        &["turbulence.zero_reference", "not used by", "k-epsilon"],
    );
    let dir = std::env::temp_dir().join(format!("roughbed-keps-cal-{}", std::process::id()));
    let o = run(&[
        "calibrate",
        "--set",
        KEPS,
        "--key",
        "bed.drag_coefficient",
        "--discharge",
        "0.015",
        "--depth",
        "0.05",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}
