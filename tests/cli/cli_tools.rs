//! `roughbed rating` and `roughbed calibrate` through the real binary:
//! values against `roughbed column` (an independent invocation of the same
//! solver), file headers, exit codes and one-line errors naming the flag,
//! the value and the allowed range.

use crate::util::{self, run, stderr, stdout_json, tmp_dir};

/// Bad input ([`util::rejects`]) in a message of one line.
fn rejects(args: &[&str], needles: &[&str]) {
    let err = util::rejects(args, needles);
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Each rating point equals `roughbed column --depth H` (same solver, other
/// process: the values must be identical, the JSON round trip is exact);
/// the CSV has the documented header and one finite row per point.
#[test]
fn rating_points_equal_column_and_files_are_written() {
    let dir = tmp_dir("tools-rating");
    let d = dir.to_str().unwrap();
    let v = stdout_json(&[
        "rating",
        "--depths",
        "0.02..0.2",
        "--count",
        "4",
        "--out",
        d,
        "--json",
    ]);
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 4);
    for (p, h) in pts.iter().zip(["0.02", "0.08", "0.14", "0.2"]) {
        assert!((num(&p["depth"]) - h.parse::<f64>().unwrap()).abs() < 1e-15);
        let c = stdout_json(&[
            "column",
            "--json",
            "--depth",
            &format!("{}", num(&p["depth"])),
        ]);
        for k in [
            "q",
            "U",
            "u_star",
            "froude",
            "f",
            "chezy",
            "manning",
            "u_surface",
        ] {
            assert_eq!(p[k], c[k], "H = {h}, key {k}");
        }
    }
    let csv = std::fs::read_to_string(dir.join("rating.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "depth_in_m,q_in_m2_per_s,U_in_m_per_s,u_star_in_m_per_s,froude,f,\
             chezy_in_m1_2_per_s,manning_in_s_per_m1_3,u_surface_in_m_per_s"
        )
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 4);
    assert!(rows
        .iter()
        .all(|r| r.len() == 9 && r.iter().all(|x| x.is_finite())));
    let svg = std::fs::read_to_string(dir.join("rating.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("Rating curve"),
        "{}",
        &svg[..80]
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// --step and a list give the same depths as the equivalent --count; the
/// discharge mode returns the depths whose q was asked for (normal depth to
/// 1e-12 of the bracket, 1e-8 m allowed).
#[test]
fn step_list_and_discharge_modes_agree() {
    let dir = tmp_dir("tools-modes");
    let d = dir.to_str().unwrap();
    let a = stdout_json(&[
        "rating",
        "--depths",
        "0.03..0.09",
        "--step",
        "0.02",
        "--out",
        d,
        "--json",
    ]);
    let b = stdout_json(&[
        "rating",
        "--depths",
        "0.03,0.05,0.07,0.09",
        "--out",
        d,
        "--json",
    ]);
    assert_eq!(a["points"].as_array().unwrap().len(), 4);
    for (p, r) in a["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["points"].as_array().unwrap())
    {
        assert!((num(&p["depth"]) - num(&r["depth"])).abs() < 1e-15);
        assert!((num(&p["q"]) / num(&r["q"]) - 1.0).abs() < 1e-12);
    }
    let qs: Vec<String> = b["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| format!("{:.15e}", num(&p["q"])))
        .collect();
    let c = stdout_json(&["rating", "--discharge", &qs.join(","), "--out", d, "--json"]);
    assert_eq!(c["given"], "discharges");
    for (p, h) in c["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip([0.03, 0.05, 0.07, 0.09])
    {
        assert!((num(&p["depth"]) - h).abs() < 1e-8, "{p}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn rating_rejects_bad_input() {
    // clap's usage error (several lines), still exit 2
    let o = run(&["rating"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--depths"), "{}", stderr(&o));
    rejects(
        &["rating", "--depths", "0.02..0.2", "--step", "0"],
        &["--step", "must be > 0"],
    );
    rejects(
        &["rating", "--depths", "0.2..0.02"],
        &["depth range end", "0.02"],
    );
    rejects(
        &["rating", "--depths", "0.001,0.05"],
        &["--depths", "depth 0.001 m (point 1 of 2)", "drag-zone top"],
    );
    rejects(
        &["rating", "--depths", "0.02,abc"],
        &["`abc` is not a number"],
    );
    rejects(
        &["rating", "--discharge", "0.01,-1"],
        &["--discharge", "> 0"],
    );
    rejects(
        &["rating", "--depths", "0.02..0.2", "--count", "1"],
        &["--count", "2 <= count"],
    );
}

/// Calibrating C_d to the discharge `roughbed column` gives at C_d = 0.8
/// recovers 0.8 (root to 1e-12 of the range; q converged to ~1e-10, so
/// 1e-6 relative is safe and still fails for a wrong root); the written
/// calibrated case reproduces the gauged q through `roughbed column`.
#[test]
fn calibrate_recovers_a_known_drag_coefficient() {
    let dir = tmp_dir("tools-cal");
    let d = dir.to_str().unwrap();
    let truth = stdout_json(&[
        "column",
        "--json",
        "--depth",
        "0.07",
        "--set",
        "bed.drag_coefficient=0.8",
    ]);
    let q = format!("{:.15e}", num(&truth["q"]));
    let v = stdout_json(&[
        "calibrate",
        "--key",
        "bed.drag_coefficient",
        "--discharge",
        &q,
        "--depth",
        "0.07",
        "--out",
        d,
        "--json",
    ]);
    assert_eq!(v["key"], "bed.drag_coefficient");
    assert!((num(&v["value"]) / 0.8 - 1.0).abs() < 1e-6, "{v}");
    let cal = dir.join("calibrated.toml");
    let again = stdout_json(&["column", cal.to_str().unwrap(), "--json"]);
    assert!((num(&again["q"]) / num(&truth["q"]) - 1.0).abs() < 1e-8);
    assert_eq!(num(&again["depth"]), 0.07);
    let csv = std::fs::read_to_string(dir.join("calibration.csv")).unwrap();
    assert!(csv.starts_with(
        "depth_in_m,q_measured_in_m2_per_s,q_model_in_m2_per_s,residual_in_m2_per_s,relative\n"
    ));
    assert!(dir.join("calibration.svg").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// A gauged CSV made of `roughbed column` discharges at z_m = −2 mm is fitted
/// back to −2 mm (least squares located to ~1e-8 of the range; 1e-6 m is
/// 0.02 % of the 5.7 mm range), and each residual is the model q minus the
/// gauged q.
#[test]
fn calibrate_gauged_csv_fits_the_zero_reference() {
    let dir = tmp_dir("tools-gauged");
    let mut text = String::from("# synthetic gaugings, z_m = -0.002\ndepth,discharge\n");
    for h in ["0.03", "0.05", "0.08"] {
        let c = stdout_json(&[
            "column",
            "--json",
            "--depth",
            h,
            "--set",
            "turbulence.zero_reference=-0.002",
        ]);
        text.push_str(&format!("{h},{:.15e}\n", num(&c["q"])));
    }
    let file = dir.join("g.csv");
    std::fs::write(&file, text).unwrap();
    let v = stdout_json(&[
        "calibrate",
        "--key",
        "turbulence.zero_reference",
        "--gauged",
        file.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert!((num(&v["value"]) + 0.002).abs() < 1e-6, "{v}");
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 3);
    for p in pts {
        let r = num(&p["q_model"]) - num(&p["q_measured"]);
        // serde_json's float parsing may be off by an ulp of q
        assert!(
            (num(&p["residual"]) - r).abs() < 1e-15 * num(&p["q_measured"]),
            "{p}"
        );
        assert!(num(&p["relative"]).abs() < 1e-7, "{p}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn calibrate_rejects_bad_input_and_unreachable_data() {
    rejects(
        &[
            "calibrate",
            "--key",
            "flow.depth",
            "--discharge",
            "0.02",
            "--depth",
            "0.05",
        ],
        &[
            "--key flow.depth",
            "bed.drag_coefficient",
            "turbulence.zero_reference",
        ],
    );
    rejects(
        &[
            "calibrate",
            "--key",
            "bed.drag_coefficient",
            "--discharge",
            "5",
            "--depth",
            "0.05",
        ],
        &[
            "no value of bed.drag_coefficient in [0.000000e0, 1.000000e2]",
            "nearest achievable q is",
        ],
    );
    rejects(
        &[
            "calibrate",
            "--key",
            "bed.drag_coefficient",
            "--discharge",
            "0.02",
            "--depth",
            "-1",
        ],
        &["`depth` = -1", "allowed"],
    );
    rejects(
        &[
            "calibrate",
            "--key",
            "bed.drag_coefficient",
            "--gauged",
            "/nonexistent/g.csv",
        ],
        &["cannot read gaugings file /nonexistent/g.csv"],
    );
    let dir = tmp_dir("tools-badcsv");
    let f = dir.join("bad.csv");
    std::fs::write(&f, "depth,discharge\n0.05,0.02\n0.06,oops\n").unwrap();
    rejects(
        &[
            "calibrate",
            "--key",
            "bed.drag_coefficient",
            "--gauged",
            f.to_str().unwrap(),
        ],
        &["bad.csv:3", "expected a number"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The bundled gravel reach takes its bed from the grain size: the column
/// JSON lists the derived keys with the values of the rule of
/// docs/physics.md §3.1 (R_k = d_s/2, z_b = −d_s/3, z_m = z_b + 0.1875 d_s
/// for d_s = 0.06 m, computed here), and an explicit key is not listed.
#[test]
fn grain_size_derivation_is_shown() {
    let v = stdout_json(&["column", "gravel-reach", "--json"]);
    let d = &v["derived"];
    assert!(
        (num(&d["bed.roughness_height"]) - 0.03).abs() < 1e-12,
        "{d}"
    );
    assert!((num(&d["bed.level"]) + 0.02).abs() < 1e-12, "{d}");
    assert!((num(&d["turbulence.zero_reference"]) - (-0.02 + 0.1875 * 0.06)).abs() < 1e-12);
    assert!(
        num(&v["q"]) > 1.0 && num(&v["q"]) < 10.0,
        "field scale: {}",
        v["q"]
    );
    let v = stdout_json(&[
        "column",
        "gravel-reach",
        "--json",
        "--set",
        "bed.level=-0.03",
    ]);
    assert!(v["derived"].get("bed.level").is_none(), "{}", v["derived"]);
    assert!((num(&v["derived"]["turbulence.zero_reference"]) - (-0.03 + 0.01125)).abs() < 1e-12);
    // the paper case gives every bed key: nothing derived
    assert!(stdout_json(&["column", "--json"]).get("derived").is_none());
}

/// `roughbed cases NAME --resolved` prints every key, marks the derived
/// ones, and its output is itself a valid case giving the same q.
#[test]
fn cases_resolved_prints_a_runnable_case() {
    let o = run(&["cases", "gravel-reach", "--resolved"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        text.contains("# bed.level: derived from bed.grain_diameter = 0.06 m"),
        "{text}"
    );
    assert!(text.contains("level = -0.02"), "{text}");
    let dir = tmp_dir("tools-resolved");
    let f = dir.join("resolved.toml");
    std::fs::write(&f, &text).unwrap();
    let a = stdout_json(&["column", f.to_str().unwrap(), "--json"]);
    let b = stdout_json(&["column", "gravel-reach", "--json"]);
    assert_eq!(a["q"], b["q"]);
    std::fs::remove_dir_all(&dir).ok();
}

/// `--resolved` says where every value came from: the case file and line,
/// `--set`, the grain-size derivation, or the paper-case default.
#[test]
fn cases_resolved_names_the_origin_of_every_key() {
    let o = run(&[
        "cases",
        "gravel-reach",
        "--resolved",
        "--set",
        "flow.slope=0.003",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    for want in [
        "depth = 1.5  # bundled case gravel-reach:",
        "slope = 0.003  # --set flow.slope=0.003",
        "viscosity = 0.000001  # default (paper case)",
        "level = -0.02  # derived from bed.grain_diameter = 0.06 m",
    ] {
        assert!(text.contains(want), "`{want}` missing in\n{text}");
    }
    // every key line carries its origin
    for line in text.lines() {
        let t = line.trim();
        if t.contains(" = ") && !t.starts_with('#') {
            assert!(t.contains("  # "), "no origin on `{t}`");
        }
    }
    let o = run(&["cases", "--set", "flow.slope=0.003"]);
    assert_eq!(o.status.code(), Some(2), "--set without --resolved");
}
