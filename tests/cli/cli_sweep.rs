//! `roughbed sweep` through the real binary, 1-D only (docs/usage.md §1.5):
//! the closure benchmark table has the design outputs and their departures
//! from the mixing-length row, the rows of `--zero-references` and
//! `--smagorinsky`, laminar and k-ε; a z_m the bed does not allow is
//! refused with exit code 2 naming the key.

use crate::util::{fails, run, stderr, stdout, tmp};

fn out(name: &str) -> String {
    tmp(&format!("cli-sweep-{name}")).display().to_string()
}

#[test]
fn table_has_the_benchmark_columns_and_rows() {
    let dir = out("table");
    let o = run(&[
        "sweep",
        "--out",
        &dir,
        "--zero-references=-0.006,-0.001",
        "--smagorinsky",
        "0.15",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let lines: Vec<&str> = text.lines().filter(|l| l.starts_with('|')).collect();
    assert_eq!(
        lines[0],
        "| closure | q (m²/s) | Δq | U (m/s) | ΔU | f | Δf | n (s/m^⅓) | Δn | u_surface (m/s) \
         | Δu_surface | E_u 1-D vs ML |"
    );
    let closures: Vec<&str> = lines[2..]
        .iter()
        .map(|l| l.split('|').nth(1).unwrap().trim())
        .collect();
    assert_eq!(
        closures,
        [
            "mixing length z_m = -0.0035 m",
            "mixing length z_m = -0.006 m",
            "mixing length z_m = -0.001 m",
            "SPS C_s = 0.15",
            "laminar",
            "k-ε",
        ]
    );
    // the reference row: zero departures
    let first: Vec<&str> = lines[2].split('|').map(str::trim).collect();
    for i in [3, 5, 7, 9, 11] {
        assert_eq!(first[i], "+0.0 %", "{}", lines[2]);
    }
    assert!(std::path::Path::new(&dir)
        .join("closure_profiles.svg")
        .is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn json_rows_and_bad_zero_references() {
    let dir = out("json");
    let o = run(&["sweep", "--out", &dir, "--json", "--zero-references="]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("valid JSON");
    let rows = v.as_array().unwrap();
    // mixing length, SPS × 3 (the default C_s), laminar, k-ε: no variants
    assert_eq!(rows.len(), 6, "{v}");
    let ke = &rows[5];
    assert_eq!(ke["model"], "k-epsilon");
    let dq = ke["departure"]["q"].as_f64().unwrap();
    assert!((-0.3..-0.1).contains(&dq), "{ke}");
    assert!(ke["sph"].is_null() && ke["cost_sph"].is_null());
    let _ = std::fs::remove_dir_all(&dir);
    // above the drag-zone top, and not a number
    fails(
        &["sweep", "--out", &dir, "--zero-references", "0.01"],
        2,
        &["--zero-references 0.01", "turbulence.zero_reference"],
    );
    fails(
        &["sweep", "--out", &dir, "--zero-references", "x"],
        2,
        &["--zero-references x: not a number"],
    );
}
