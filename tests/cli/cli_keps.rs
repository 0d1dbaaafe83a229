//! `turbulence.model = "k-epsilon"` through the real binary: the column
//! commands run it (table, JSON, spin-up, regime warning), the SPH commands
//! refuse it with exit code 2 naming the key, the value and the closures
//! SPH supports (docs/physics.md §2.1, docs/column.md §7).

use crate::util::{fails, run, stderr, stdout};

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

#[test]
fn sph_commands_refuse_k_epsilon() {
    for cmd in [
        vec!["sph", "--t-end", "0.01"],
        vec!["verify", "--quick"],
        vec!["converge"],
    ] {
        let mut args = cmd.clone();
        args.extend(["--set", KEPS, "--set", "sph.particle_spacing=0.004"]);
        fails(
            &args,
            2,
            &[
                "turbulence.model",
                "\"k-epsilon\"",
                "1-D column model only",
                "\"mixing-length\", \"sps\" and \"laminar\"",
            ],
        );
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
