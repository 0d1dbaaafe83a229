//! `roughbed column`, `spinup` and `cases` through the real binary: the CLI
//! contract of docs/usage.md §1 (JSON keys, CSV header, exit codes, one
//! clear message naming the key and the allowed range, never a panic).

use crate::util::{rejects, run, stderr, stdout, stdout_json};

#[test]
fn json_has_the_contract_keys_and_finite_values() {
    let v = stdout_json(&["column", "--json"]);
    for k in [
        "q",
        "U",
        "u_star",
        "tau_b",
        "f",
        "chezy",
        "manning",
        "froude",
        "reynolds",
        "u_surface",
        "iterations",
    ] {
        let x = &v[k];
        assert!(x.is_number(), "key {k}: {x}");
        assert!(x.as_f64().unwrap().is_finite(), "key {k}");
    }
    // the paper case: q ≈ 0.0177 m²/s, U ≈ 0.34 m/s (docs/column.md)
    assert!((v["q"].as_f64().unwrap() - 0.017726).abs() < 1e-4);
    assert!((v["U"].as_f64().unwrap() - 0.3408).abs() < 1e-3);
}

#[test]
fn human_summary_by_default() {
    let o = run(&["column"]);
    assert!(o.status.success());
    let s = stdout(&o);
    assert!(s.contains("discharge q") && s.contains("Manning n"), "{s}");
}

#[test]
fn profile_csv_header_and_rows() {
    let dir = std::env::temp_dir().join(format!("roughbed-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("profile.csv");
    let o = run(&[
        "column",
        "cases/laminar.toml",
        "--out",
        path.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "z_in_m,u_in_m_per_s,dudz_in_per_s,lm_in_m,nut_in_m2_per_s,tau_turb_in_pa,\
             tau_visc_in_pa,tau_total_in_pa,drag_in_m_per_s2"
        )
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 201); // 200 cells → 201 faces
    assert!(rows
        .iter()
        .all(|r| r.len() == 9 && r.iter().all(|x| x.is_finite())));
    assert_eq!(rows[0][1], 0.0); // u = 0 at the bed
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn set_overrides_are_applied() {
    let a = stdout_json(&["column", "--json", "--set", "flow.depth=0.1"]);
    let b = stdout_json(&["column", "--json", "--depth", "0.1"]);
    assert_eq!(a["q"], b["q"]);
    assert_eq!(a["depth"].as_f64(), Some(0.1));
    let lam = stdout_json(&["column", "--json", "--set", "turbulence.model=laminar"]);
    assert!(lam["q"].as_f64() > a["q"].as_f64());
}

#[test]
fn normal_depth_and_slope_round_trip() {
    let base = stdout_json(&["column", "--json"]);
    let q = base["q"].as_f64().unwrap();
    let qs = format!("{q:.12e}");
    let d = stdout_json(&["column", "--json", "--discharge", &qs]);
    assert!((d["depth"].as_f64().unwrap() - 0.05).abs() < 1e-8, "{d}");
    let s = stdout_json(&["column", "--json", "--discharge", &qs, "--depth", "0.05"]);
    assert!((s["slope"].as_f64().unwrap() - 0.004).abs() < 1e-10, "{s}");
}

#[test]
fn invalid_input_is_rejected_with_key_and_range() {
    rejects(
        &["column", "--set", "flow.dept=0.1"],
        &["unknown key `flow.dept`", "flow.depth"],
    );
    rejects(
        &["column", "--set", "flow.depth=-0.05"],
        &["flow.depth", "0 < flow.depth"],
    );
    rejects(
        &["column", "--set", "bed.roughness_height=0.1"],
        &["bed.roughness_height", "drag zone", "R_k <"],
    );
    rejects(
        &["column", "--set", "turbulence.zero_reference=0.06"],
        &["turbulence.zero_reference", "< 0.05"],
    );
    rejects(
        &["column", "--set", "flow.slope=steep"],
        &["flow.slope", "expected a number"],
    );
    rejects(&["column", "no/such/case.toml"], &["no/such/case.toml"]);
    rejects(&["column", "--discharge", "-1"], &["--discharge", "> 0"]);
    rejects(&["column", "--discharge", "abc"], &["--discharge"]);
    rejects(
        &["column", "--depth", "-0.01"],
        &["flow.depth", "0 < flow.depth"],
    );
    rejects(
        &["column", "--discharge", "1e-9"],
        &["--discharge", "no normal depth"],
    );
    rejects(
        &["spinup", "--theta", "2"],
        &["--theta", "0.5 <= theta <= 1"],
    );
    rejects(&["spinup", "--from-scale", "-1"], &["--from-scale"]);
    rejects(&["cases", "nope"], &["nope", "kazemi2017"]);
}

#[test]
fn bad_case_file_names_file_and_line() {
    let dir = std::env::temp_dir().join(format!("roughbed-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        "name = \"bad\"\n[flow]\ndepth = 0.05\nslop = 0.001\n",
    )
    .unwrap();
    rejects(
        &["column", path.to_str().unwrap()],
        &["bad.toml:4", "flow.slop", "flow.slope"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn spinup_reports_time_to_steady_and_writes_history() {
    let dir = std::env::temp_dir().join(format!("roughbed-spin-{}", std::process::id()));
    let o = run(&[
        "spinup",
        "cases/laminar.toml",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let t = v["t_steady"].as_f64().unwrap();
    // laminar spin-up: the slowest eigenmode carries 96/π⁴ of the discharge
    // deficit and decays at ν π²/(4 H'²), so q is within 1 % after
    // t = ln(100 · 96/π⁴) / (ν π²/(4 H'²)) = 1.861 s (H' = 0.01 m, ν = 1e-4);
    // backward Euler with Δt = T/400 and 200 cells is within 2 % of it
    let pi = std::f64::consts::PI;
    let rate = 1e-4 * pi * pi / (4.0 * 0.01f64.powi(2));
    let expected = (100.0 * 96.0 / pi.powi(4)).ln() / rate;
    assert!((t / expected - 1.0).abs() < 0.02, "{t} vs {expected}");
    let hist = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    assert!(hist.starts_with("t_in_s,q_in_m2_per_s,u_surface_in_m_per_s,q_rel\n"));
    let prof = std::fs::read_to_string(dir.join("profiles.csv")).unwrap();
    let header: Vec<&str> = prof.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 11, "{header:?}");
    assert_eq!(header[0], "z_in_m");
    assert_eq!(header[1], "u_in_m_per_s_at_0.0000_s");
    assert!(header[10].starts_with("u_in_m_per_s_at_") && header[10].ends_with("_s"));
    assert!(dir.join("profiles.csv").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cases_lists_bundled_cases() {
    let o = run(&["cases"]);
    assert!(o.status.success());
    let s = stdout(&o);
    assert!(s.contains("kazemi2017") && s.contains("laminar"), "{s}");
    let o = run(&["cases", "laminar"]);
    assert!(stdout(&o).contains("[flow]"));
}

#[test]
fn help_has_examples() {
    for cmd in ["column", "spinup", "cases"] {
        let o = run(&[cmd, "--help"]);
        assert!(o.status.success());
        assert!(stdout(&o).contains("Examples:"), "{cmd}");
    }
}
