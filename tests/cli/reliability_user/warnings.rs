//! Values that imply something else are warned: a grain-size override
//! gives the bed geometry it implies, a contradictory bed and unit slips
//! are warned with their likely cause, and a calibration says how far its
//! fit can be trusted.

use std::path::Path;

use super::write;
use crate::util::{read, run, stderr, stdout, stdout_json, tmp, tmp_dir};

/// Without it, `roughbed column --set bed.grain_diameter=0.06 ...` keeps the
/// paper's 24 mm bed geometry (q = 4.519 m^2/s, Manning n falling as the
/// grain grows) while a case file or the Python module with the same grain
/// size derives it (q = 3.393): two answers 33 % apart, and no word about
/// which bed values were used.
#[test]
fn a_grain_size_override_rederives_the_bed_geometry_it_implies() {
    let d = tmp_dir("relu-grain");
    // the keys the Python module writes for column(depth=1.5, slope=0.002,
    // grain_diameter=0.06): a case file of only those keys
    let file = write(
        &d,
        "g.toml",
        "[flow]\ndepth = 1.5\nslope = 0.002\n[bed]\ngrain_diameter = 0.06\n",
    );
    let sets = [
        "--set",
        "bed.grain_diameter=0.06",
        "--set",
        "flow.depth=1.5",
        "--set",
        "flow.slope=0.002",
    ];
    let mut a = vec!["column", "--json"];
    a.extend_from_slice(&sets);
    let by_set = stdout_json(&a);
    let by_file = stdout_json(&["column", file.to_str().unwrap(), "--json"]);
    assert_eq!(by_set["q"], by_file["q"], "the two fronts disagree");
    let q = by_set["q"].as_f64().unwrap();
    assert!((q - 3.393).abs() < 5e-3, "q = {q}");
    // the output says which values were derived, in JSON and in the table
    for (k, v) in [
        ("bed.roughness_height", 0.03),
        ("bed.level", -0.02),
        ("turbulence.zero_reference", -0.00875),
    ] {
        let got = by_set["derived"][k].as_f64().unwrap_or(f64::NAN);
        assert!((got - v).abs() < 1e-12, "{k} = {got}");
    }
    let mut a = vec!["column"];
    a.extend_from_slice(&sets);
    let table = stdout(&run(&a));
    assert!(
        table.contains("from bed.grain_diameter = 0.06 m")
            && table.contains("bed.roughness_height = 0.03"),
        "{table}"
    );
    // a coarser bed is rougher: Manning n grows with the grain size
    let n_paper = stdout_json(&[
        "column",
        "--json",
        "--set",
        "flow.depth=1.5",
        "--set",
        "flow.slope=0.002",
    ])["manning"]
        .as_f64()
        .unwrap();
    assert!(by_set["manning"].as_f64().unwrap() > n_paper);
    // a geometry key given by --set wins over the rule
    let mut a = vec!["column", "--json", "--set", "bed.roughness_height=0.02"];
    a.extend_from_slice(&sets);
    let j = stdout_json(&a);
    assert!(j["derived"].get("bed.roughness_height").is_none(), "{j}");
    assert!(j["derived"].get("bed.level").is_some(), "{j}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Without it, a grain diameter of 0.08 m with a drag zone of 0.2 m (2.5
/// grain sizes) is accepted without a word, and the user designs with a bed
/// that no gravel has.
#[test]
fn contradictory_bed_input_is_warned() {
    let o = run(&[
        "column",
        "--set",
        "bed.grain_diameter=0.08",
        "--set",
        "bed.roughness_height=0.2",
        "--set",
        "flow.depth=1.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    for n in [
        "warning: bed.roughness_height = 0.2 m",
        "2.500 x bed.grain_diameter = 0.08 m",
        "likely wrong",
    ] {
        assert!(err.contains(n), "missing `{n}`: {err}");
    }
    // the bundled cases are consistent: no warning
    for c in ["kazemi2017", "gravel-reach", "laminar"] {
        let o = run(&["column", c]);
        assert!(
            o.status.success() && !stderr(&o).contains("warning"),
            "{c}: {}",
            stderr(&o)
        );
    }
}

/// Without it, a unit slip gives a plausible-looking design with exit 0:
/// a viscosity in centistokes (Manning n = 3.69), a dynamic viscosity, a
/// depth meant in millimetres (a 50 m flow), a slope meant in percent.
#[test]
fn unit_slips_are_warned_with_their_likely_cause() {
    for (args, needles) in [
        (
            vec!["column", "--set", "flow.viscosity=1"],
            vec!["flow.viscosity = 1 (--set", "centistokes", "1e-6 m^2/s"],
        ),
        (
            vec!["column", "--set", "flow.viscosity=1e-3"],
            vec!["flow.viscosity = 0.001", "dynamic viscosity"],
        ),
        (
            vec!["column", "--depth", "50"],
            vec![
                "flow.depth - bed.level = 50.008",
                "millimetres",
                "flow.depth = 0.05",
            ],
        ),
        (
            vec!["column", "--set", "flow.slope=0.1"],
            vec!["flow.slope = 0.1", "percent", "flow.slope = 1e-3"],
        ),
        (
            vec![
                "rating",
                "--set",
                "flow.density=1",
                "--depths",
                "0.03,0.05",
                "--out",
            ],
            vec!["flow.density = 1", "g/cm^3", "1000 kg/m^3"],
        ),
    ] {
        let mut args = args.clone();
        let out = tmp("relu-slip-rating");
        if args.last() == Some(&"--out") {
            args.push(out.to_str().unwrap());
        }
        let o = run(&args);
        let err = stderr(&o);
        assert!(o.status.success(), "{args:?}: {err}");
        assert!(
            err.contains("outside the range of rivers and flumes"),
            "{args:?}: {err}"
        );
        for n in needles {
            assert!(err.contains(n), "{args:?}: missing `{n}` in {err}");
        }
        let _ = std::fs::remove_dir_all(&out);
    }
    // -q silences the warnings, not the result
    let o = run(&["column", "-q", "--set", "flow.viscosity=1"]);
    assert!(
        o.stderr.is_empty() && stdout(&o).starts_with("q = "),
        "{}",
        stderr(&o)
    );
}

/// Without it, a calibration to bad gaugings (a duplicate depth with 3x the
/// discharge, a gauging 8x low) gives C_d 4.5 with an rms misfit of 94 %
/// and no word, and `calibrated.toml` is trusted; a fit that makes Manning
/// n a third of what gravel of that size has is not questioned.
#[test]
fn calibration_reports_its_uncertainty_and_flags_bad_gaugings() {
    let d = tmp_dir("relu-calib-bad");
    let good = "depth,discharge\n0.4,0.327\n0.6,0.644\n0.8,1.04\n1.0,1.51\n1.25,2.19\n1.5,2.96\n2.0,4.79\n";
    let bad = format!("{good}1.0,4.53\n1.25,0.274\n");
    let (g, b) = (write(&d, "good.csv", good), write(&d, "bad.csv", &bad));
    let fit = |file: &Path, out: &str| {
        let o = run(&[
            "calibrate",
            "gravel-reach",
            "--key",
            "bed.drag_coefficient",
            "--gauged",
            file.to_str().unwrap(),
            "--json",
            "--out",
            d.join(out).to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (j, stderr(&o))
    };
    // the good gaugings: a narrow interval around the value, no outlier
    let (j, err) = fit(&g, "good");
    let u = &j["uncertainty"];
    let (x, se) = (
        j["value"].as_f64().unwrap(),
        u["standard_error"].as_f64().unwrap(),
    );
    let (lo, hi) = (
        u["interval_95"][0].as_f64().unwrap(),
        u["interval_95"][1].as_f64().unwrap(),
    );
    assert!(se > 0.0 && lo < x && x < hi && (hi - lo) < 0.5 * x, "{u}");
    // Student's t for 6 degrees of freedom: 2.447 standard errors each side
    assert!(((hi - x) / se - 2.447).abs() < 1e-3, "{u}");
    assert_eq!(u["outliers"].as_array().unwrap().len(), 0, "{u}");
    assert!(!err.contains("warning"), "{err}");
    // the bad ones: outliers named, the poor fit said, the interval wide
    let (j, err) = fit(&b, "bad");
    let u = &j["uncertainty"];
    let out: Vec<u64> = u["outliers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert!(
        out.contains(&8),
        "the 8x low gauging (index 8) not flagged: {u}"
    );
    for n in [
        "is an outlier",
        "H = 1.25 m, q = 0.274",
        "rms relative misfit",
        "not to be trusted",
    ] {
        assert!(err.contains(n), "missing `{n}`: {err}");
    }
    let toml = read(&d.join("bad/calibrated.toml"));
    assert!(
        toml.contains("# warning: ") && toml.contains("95 % interval"),
        "{toml}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Without it, a gauged discharge far above what gravel of the case's size
/// passes is fitted by a drag coefficient near zero and the resulting
/// Manning n (a third of Strickler's for that grain size) goes unquestioned.
#[test]
fn an_implausible_fitted_bed_is_warned() {
    let d = tmp("relu-calib-n");
    let o = run(&[
        "calibrate",
        "gravel-reach",
        "--set",
        "bed.grain_diameter=0.08",
        "--key",
        "bed.drag_coefficient",
        "--discharge",
        "8",
        "--depth",
        "1.5",
        "--out",
        d.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("Manning n") && err.contains("implausible for a bed of that grain size"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}
