//! The column fuzzer: mutated bundled cases over every numeric key of the
//! column model to `column::solve_steady` and the inverse problems, each
//! result checked for NaN in what it returns and what `roughbed column`
//! writes.

use std::cell::Cell;
use std::time::{Duration, Instant};

use proptest::prelude::*;

use super::{all_finite, bases, clear, fuzz};

/// Numeric keys of the column model with their allowed range (docs/physics.md,
/// cases/kazemi2017.toml) and
/// whether to sample them on a log scale.
const COLUMN_KEYS: &[(&str, f64, f64, bool)] = &[
    ("flow.depth", 1e-3, 10.0, true),
    ("flow.slope", 1e-7, 0.1, true),
    ("flow.viscosity", 1e-8, 1.0, true),
    ("flow.density", 1.0, 1e5, true),
    ("flow.gravity", 0.1, 100.0, true),
    ("bed.level", -1.0, 0.05, false),
    ("bed.grain_diameter", 1e-4, 10.0, true),
    ("bed.drag_coefficient", 0.0, 100.0, false),
    ("bed.roughness_height", 0.0, 0.5, false),
    ("turbulence.kappa", 0.01, 1.0, false),
    ("turbulence.zero_reference", -1.0, 1.0, false),
    ("turbulence.smagorinsky", 0.01, 1.0, false),
    ("turbulence.ci", 0.0, 1.0, false),
    // kept below 20 000 cells so that no single solve takes seconds
    ("column.cells", 10.0, 20000.0, true),
    ("column.stretching", 0.0, 10.0, false),
    ("column.tolerance", 1e-14, 1e-2, true),
];

const WILD: &[&str] = &[
    "nan", "inf", "-inf", "-1", "0", "1e308", "-1e-300", "\"x\"", "[1]",
];

/// A value for a key: inside its range (mostly), at an end, or wild.
fn mutate(lo: f64, hi: f64, log: bool, kind: u8, unit: f64) -> String {
    match kind {
        0..=6 => {
            let v = if log && lo > 0.0 {
                (lo.ln() + unit * (hi.ln() - lo.ln())).exp()
            } else {
                lo + unit * (hi - lo)
            };
            format!("{v:e}")
        }
        7 => format!("{:e}", if unit < 0.5 { lo } else { hi }),
        _ => WILD[(unit * WILD.len() as f64) as usize % WILD.len()].to_string(),
    }
}

fn column_overrides(muts: &[(usize, u8, f64)], model: usize) -> Vec<String> {
    let mut sets: Vec<String> = muts
        .iter()
        .map(|&(k, kind, unit)| {
            let (key, lo, hi, log) = COLUMN_KEYS[k % COLUMN_KEYS.len()];
            let mut v = mutate(lo, hi, log, kind, unit);
            if key == "column.cells" && kind < 8 {
                v = format!("{}", v.parse::<f64>().unwrap().round() as i64);
            }
            format!("{key}={v}")
        })
        .collect();
    if model < 3 {
        sets.push(format!(
            "turbulence.model={}",
            ["mixing-length", "sps", "laminar"][model]
        ));
    }
    sets
}

fn check_steady(s: &column::Steady) {
    let p = &s.profile;
    for (name, v) in [
        ("z", &p.z),
        ("u", &p.u),
        ("dudz", &p.dudz),
        ("lm", &p.lm),
        ("nut", &p.nut),
        ("tau_turb", &p.tau_turb),
        ("tau_visc", &p.tau_visc),
        ("tau_total", &p.tau_total),
        ("drag", &p.drag),
    ] {
        assert!(all_finite(v), "non-finite {name} in the column profile");
    }
    let m = &s.summary;
    let bulk = [
        m.q,
        m.q_datum,
        m.u_mean,
        m.u_mean_column,
        m.u_star,
        m.u_star_datum,
        m.tau_b,
        m.tau_wall,
        m.f,
        m.chezy,
        m.manning,
        m.froude,
        m.reynolds,
        m.u_surface,
        m.u_max,
        m.residual,
        m.depth,
        m.hydraulic_depth,
        m.slope,
    ];
    assert!(all_finite(&bulk), "non-finite summary value: {m:?}");
    if let Some(l) = &m.log_law {
        assert!(
            all_finite(&[l.kappa, l.displacement, l.z_from, l.z_to, l.rms]),
            "non-finite log law {l:?}"
        );
    }
    // what `roughbed column --out` and `--json` write
    let csv = p.to_csv();
    assert!(!csv.to_lowercase().contains("nan") && !csv.contains("inf"));
    let mut json = serde_json::to_value(m).unwrap();
    if json["log_law"].is_null() {
        json.as_object_mut().unwrap().remove("log_law"); // no fit: None
    }
    let text = json.to_string();
    assert!(!text.contains("null"), "NaN in the JSON summary: {text}");
}

#[test]
fn column_solver_fuzz() {
    let strategy = (
        0usize..2,
        prop::collection::vec((0usize..COLUMN_KEYS.len(), 0u8..10, 0.0f64..1.0), 0..5),
        0usize..5,
        0u8..4,
        -8.0f64..1.0,
    );
    let cases = bases();
    let rejected = Cell::new(0usize);
    let (solved, failed) = (Cell::new(0usize), Cell::new(0usize));
    fuzz(
        "column solver fuzz (mutated cases)",
        1000,
        strategy,
        |(base, muts, model, inverse, q_exp)| {
            let sets = column_overrides(&muts, model);
            let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
            let case = match cases[base].with_overrides(&refs) {
                Ok(c) => c,
                Err(e) => {
                    clear(&e.to_string());
                    rejected.set(rejected.get() + 1);
                    return;
                }
            };
            let start = Instant::now();
            match column::solve_steady(&case) {
                Ok(s) => {
                    check_steady(&s);
                    assert!(s.summary.q > 0.0, "{sets:?}: q = {}", s.summary.q);
                    solved.set(solved.get() + 1);
                }
                Err(e) => {
                    clear(&e.to_string());
                    failed.set(failed.get() + 1);
                }
            }
            // the inverse problems on a quarter of the inputs each
            let q = 10f64.powf(q_exp);
            match inverse {
                0 => match column::normal_depth(&case, q) {
                    Ok((h, s)) => {
                        assert!(h.is_finite() && h > case.bed.level, "{sets:?}: H = {h}");
                        check_steady(&s);
                    }
                    Err(e) => clear(&e.to_string()),
                },
                1 => match column::slope_for(&case, q, case.flow.depth) {
                    Ok((s0, s)) => {
                        assert!(s0.is_finite() && s0 > 0.0, "{sets:?}: S0 = {s0}");
                        check_steady(&s);
                    }
                    Err(e) => clear(&e.to_string()),
                },
                _ => {}
            }
            let wall = start.elapsed();
            assert!(
                wall < Duration::from_secs(20),
                "{sets:?}: {wall:?} for one input (hang?)"
            );
        },
    );
    let accepted = solved.get() + failed.get();
    println!(
        "  ({} of them refused by the case validation; of the {accepted} accepted, {} solved, \
         {} failed with a clear error)",
        rejected.get(),
        solved.get(),
        failed.get()
    );
    // A solver that always fails must not pass: most mutated cases are valid
    // and nearly all valid ones must solve (this seed: 538 accepted, all solved).
    assert!(
        accepted >= 300,
        "only {accepted} of 1000 inputs accepted by the case validation"
    );
    assert!(
        solved.get() as f64 >= MIN_COLUMN_SUCCESS * accepted as f64,
        "only {} of {accepted} valid cases solved (minimum {:.0} %)",
        solved.get(),
        100.0 * MIN_COLUMN_SUCCESS
    );
}

/// Minimum share of the cases accepted by the validation that the column
/// solver must solve.
const MIN_COLUMN_SUCCESS: f64 = 0.9;
