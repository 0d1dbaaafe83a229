//! Fuzzing both solvers: random valid and mutated cases go to the
//! column model (`column::solve_steady`, the inverse problems) and to very
//! short SPH runs (`sph::run`, a few dozen steps, with checkpoint and VTK
//! output). Every input must give either a result with no NaN in anything
//! returned or written, or an `Err` with a clear message — never a panic and
//! never a hang (each SPH run has a watchdog on the stop flag). Each test
//! prints `<name>: N inputs tried, 0 failures`.
//!
//! The parser alone is fuzzed in `crates/physics/tests/fuzz_case.rs`; random
//! *valid* column cases are in `crates/column/tests/properties.rs`. Here the
//! cases are mutations of the bundled cases over every numeric key of the
//! solvers, including the ends of the allowed ranges and invalid values.
//! Seeded (proptest's deterministic ChaCha RNG), no failure persistence.
//! One module of about 600 lines: the two fuzzers share the harness, the
//! key tables and the output checks.

use std::cell::Cell;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use physics::Case;
use proptest::prelude::*;

thread_local! {
    /// Inputs tried by the fuzz test running on this thread.
    static TRIED: Cell<usize> = const { Cell::new(0) };
}

/// Run `cases` random inputs through `body` and print how many were tried.
fn fuzz<S: Strategy>(name: &str, cases: u32, strategy: S, body: impl Fn(S::Value))
where
    S::Value: std::fmt::Debug,
{
    let config = ProptestConfig {
        cases,
        failure_persistence: None,
        // a failing input is reported as found: shrinking SPH runs is slow
        max_shrink_iters: 0,
        ..ProptestConfig::default()
    };
    let mut runner = proptest::test_runner::TestRunner::new_with_rng(
        config,
        proptest::test_runner::TestRng::deterministic_rng(
            proptest::test_runner::RngAlgorithm::ChaCha,
        ),
    );
    let before = TRIED.with(Cell::get);
    runner
        .run(&strategy, |v| {
            TRIED.with(|t| t.set(t.get() + 1));
            body(v);
            Ok(())
        })
        .unwrap();
    let n = TRIED.with(Cell::get) - before;
    println!("{name}: {n} inputs tried, 0 failures");
}

/// The two bundled base cases the fuzzers vary.
fn bases() -> [Case; 2] {
    ["kazemi2017", "laminar"].map(|n| Case::bundled(n, &[]).unwrap().unwrap())
}

/// An error message must say something, and not an unexplained NaN.
fn clear(m: &str) {
    assert!(!m.trim().is_empty(), "empty error message");
    assert!(
        !m.contains("NaN") && !m.contains("nan "),
        "unclear message: {m}"
    );
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

// ---------------------------------------------------------------- column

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

// ---------------------------------------------------------------- SPH

/// One SPH input: base case, particle spacing as a fraction of the coarsest
/// allowed (10 per depth), domain length in spacings, scheme choices,
/// numeric mutations, initial profile amplitude, and wild extra overrides.
#[derive(Debug, Clone)]
struct SphInput {
    base: usize,
    spacing_frac: f64,
    length_cells: usize,
    kernel: usize,
    wall: usize,
    gradient: usize,
    model: usize,
    smoothing: f64,
    delta: f64,
    shifting: f64,
    cfl: f64,
    sound: f64,
    slope: f64,
    u0: f64,
    wild: Vec<(usize, usize)>,
}

fn sph_input() -> impl Strategy<Value = SphInput> {
    (
        (
            0usize..2,
            0.7f64..1.0,
            8usize..40,
            0usize..2,
            0usize..2,
            0usize..3,
            0usize..4,
        ),
        (
            1.0f64..3.0,
            0.0f64..1.0,
            0.0f64..3.0,
            0.02f64..1.0,
            0.5f64..2.5,
            -6.0f64..-1.0,
            0.0f64..2.0,
        ),
        prop::collection::vec((0usize..WILD_SPH.len(), 0usize..4), 0..3),
    )
        .prop_map(
            |(
                (base, spacing_frac, length_cells, kernel, wall, gradient, model),
                (smoothing, delta, shifting, cfl, sound, slope, u0),
                wild,
            )| SphInput {
                base,
                spacing_frac,
                length_cells,
                kernel,
                wall,
                gradient,
                model,
                smoothing,
                delta,
                shifting,
                cfl,
                sound,
                slope,
                u0,
                wild,
            },
        )
}

/// Extra overrides: ends of ranges and invalid values of SPH-only keys.
const WILD_SPH: &[(&str, [&str; 4])] = &[
    ("sph.average_from", ["0", "0.001", "1e5", "-1"]),
    ("sph.sample_every", ["1e-9", "0.0005", "1000", "0"]),
    ("sph.split_fraction", ["0", "1", "0.5", "2"]),
    ("sph.init_scale", ["0", "10", "nan", "-1"]),
    ("sph.density_diffusion", ["0", "1", "1.5", "inf"]),
    ("sph.smoothing_ratio", ["1", "3", "0.5", "\"h\""]),
    ("flow.viscosity", ["1e-8", "1e-2", "0", "1e-3"]),
    ("bed.drag_coefficient", ["0", "100", "-0.1", "5"]),
];

/// Simulated time of a run: about 30 steps at the CFL limit of the case.
const STEPS: f64 = 30.0;

fn sph_case(inp: &SphInput) -> Result<Case, String> {
    let base = bases()[inp.base].clone();
    let height = base.column_height();
    let dp = inp.spacing_frac * height / 10.0;
    let c0 = base.sph.sound_speed * inp.sound;
    let h = inp.smoothing * dp;
    let dt = inp.cfl * h / c0;
    let t_end = STEPS * dt;
    let mut sets = vec![
        format!("sph.particle_spacing={dp:e}"),
        format!("sph.length={:e}", inp.length_cells as f64 * dp),
        format!("sph.kernel={}", ["cubic", "wendland"][inp.kernel]),
        format!("sph.wall={}", ["adami", "dbc"][inp.wall]),
        format!(
            "sph.pressure_gradient={}",
            ["paper", "difference", "hydrostatic-split"][inp.gradient]
        ),
        format!(
            "turbulence.model={}",
            ["mixing-length", "sps", "laminar", "k-epsilon"][inp.model]
        ),
        format!("sph.smoothing_ratio={}", inp.smoothing),
        format!("sph.density_diffusion={}", inp.delta),
        format!("sph.shifting={}", inp.shifting),
        format!("sph.cfl={}", inp.cfl),
        format!("sph.sound_speed={c0:e}"),
        format!("flow.slope={:e}", 10f64.powf(inp.slope)),
        "sph.init=rest".into(),
        format!("sph.t_end={t_end:e}"),
        format!("sph.average_from={:e}", 0.3 * t_end),
        format!("sph.sample_every={:e}", t_end / 10.0),
        format!("sph.checkpoint_every={:e}", t_end / 2.0),
    ];
    for &(k, v) in &inp.wild {
        let (key, vals) = WILD_SPH[k];
        sets.push(format!("{key}={}", vals[v]));
    }
    let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
    let case = base.with_overrides(&refs).map_err(|e| e.to_string())?;
    case.check_sph().map_err(|e| e.to_string())?;
    Ok(case)
}

fn tmp_dir(k: usize) -> PathBuf {
    let d = std::env::temp_dir().join(format!("roughbed-fuzz-sph-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn check_sph_output(case: &Case, out: &sph::RunOutput, dir: &std::path::Path) {
    let p = &out.profile;
    for k in 0..p.z.len() {
        if p.samples[k] == 0 {
            continue; // an empty bin has no average (written as NaN)
        }
        let row = [
            p.z[k],
            p.z_mean[k],
            p.u[k],
            p.w[k],
            p.rho[k],
            p.p[k],
            p.tau_model[k],
            p.tau_visc[k],
            p.tau_reynolds[k],
            p.tau_total[k],
            p.drag[k],
            p.u_rms[k],
            p.w_rms[k],
            p.nut[k],
        ];
        assert!(all_finite(&row), "non-finite profile bin {k}: {row:?}");
        if case.turbulence.model == physics::TurbulenceModel::KEpsilon {
            // the transported k and ε (docs/sph.md §9) stay finite and positive
            assert!(
                p.k[k] > 0.0 && p.epsilon[k] > 0.0,
                "bin {k}: k {} ε {}",
                p.k[k],
                p.epsilon[k]
            );
            assert!(p.k[k].is_finite() && p.epsilon[k].is_finite());
        }
    }
    let f = &out.plane_flux;
    if p.samples.iter().any(|&n| n > 0) {
        for v in [&f.z, &f.pressure, &f.laminar, &f.turbulent, &f.total] {
            assert!(all_finite(v), "non-finite plane flux {v:?}");
        }
    }
    for h in &out.history {
        assert!(
            all_finite(&[h.t, h.q, h.kinetic_energy, h.u_max, h.density_spread, h.dt]),
            "non-finite history row {h:?}"
        );
    }
    let s = &out.stats;
    assert!(all_finite(&[s.dt, s.t]) && s.t >= case.sph.t_end);
    assert!(s.steps > 0 && s.fluid_particles > 0);
    if out
        .history
        .iter()
        .filter(|h| h.t >= case.sph.average_from)
        .count()
        >= 3
    {
        assert!(out.trend.is_finite() && out.q_mean.is_finite());
    }
    // written results: the checkpoint reads back, VTK snapshots have no NaN
    let snap = sph::checkpoint::read(dir, case).expect("own checkpoint refused");
    assert_eq!(snap.step, s.total_steps);
    for e in std::fs::read_dir(dir.join("vtk")).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "vtp") {
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(
                vtp_floats(&text).all(f64::is_finite),
                "NaN in {}",
                path.display()
            );
        }
    }
}

/// Every floating-point value of the binary (base64) data arrays of a .vtp
/// snapshot (docs/usage.md §2.4).
fn vtp_floats(doc: &str) -> impl Iterator<Item = f64> + '_ {
    use base64::Engine;
    doc.split("<DataArray ").skip(1).flat_map(|part| {
        let (attrs, rest) = part.split_once('>').unwrap();
        let data = rest.split_once("</DataArray>").unwrap().0;
        let raw = base64::engine::general_purpose::STANDARD
            .decode(data)
            .expect("base64 data array");
        let body = raw[8..].to_vec();
        let v: Vec<f64> = if attrs.contains("type=\"Float64\"") {
            body.chunks(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                .collect()
        } else if attrs.contains("type=\"Float32\"") {
            body.chunks(4)
                .map(|c| f64::from(f32::from_le_bytes(c.try_into().unwrap())))
                .collect()
        } else {
            Vec::new()
        };
        v
    })
}

#[test]
fn sph_solver_fuzz() {
    let counter = Cell::new(0usize);
    let (ok, refused, errs) = (Cell::new(0usize), Cell::new(0usize), Cell::new(0usize));
    fuzz("SPH solver fuzz (short runs)", 64, sph_input(), |inp| {
        let case = match sph_case(&inp) {
            Ok(c) => c,
            Err(m) => {
                clear(&m);
                refused.set(refused.get() + 1);
                return;
            }
        };
        let k = counter.get();
        counter.set(k + 1);
        let dir = tmp_dir(k);
        // watchdog: a run that does not end in 30 s is stopped and fails
        let stop = Arc::new(AtomicBool::new(false));
        let done = Arc::new(AtomicBool::new(false));
        let watchdog = {
            let (stop, done) = (stop.clone(), done.clone());
            std::thread::spawn(move || {
                let t0 = Instant::now();
                while !done.load(Ordering::Relaxed) {
                    if t0.elapsed() > Duration::from_secs(30) {
                        stop.store(true, Ordering::Relaxed);
                        return;
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
            })
        };
        let height = case.column_height();
        let u0 = inp.u0;
        // a smooth initial profile, u0 at the surface (m/s)
        let table: Vec<(f64, f64)> = (0..=50)
            .map(|i| {
                let s = i as f64 / 50.0;
                (case.bed.level + s * height, u0 * s.sqrt())
            })
            .collect();
        let opts = sph::RunOptions {
            init_profile: if u0 > 0.1 { Some(table) } else { None },
            checkpoint_dir: Some(dir.clone()),
            vtk_every: Some(case.sph.t_end / 2.0),
            vtk_dir: Some(dir.join("vtk")),
            threads: Some(1),
            stop: Some(stop),
            ..Default::default()
        };
        std::fs::create_dir_all(dir.join("vtk")).unwrap();
        let result = sph::run(&case, &opts, &mut |_| {});
        done.store(true, Ordering::Relaxed);
        watchdog.join().unwrap();
        match result {
            Ok(out) => {
                assert!(
                    !out.interrupted,
                    "{inp:?}: still running after 30 s (hang?)"
                );
                check_sph_output(&case, &out, &dir);
                ok.set(ok.get() + 1);
            }
            Err(e) => {
                let m = e.to_string();
                clear(&m);
                if let sph::SphError::BlowUp { .. } = e {
                    assert!(m.contains("Hint:"), "{m}");
                }
                errs.set(errs.get() + 1);
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    });
    println!(
        "  ({} ran, {} stopped with a clear error, {} refused by the case checks)",
        ok.get(),
        errs.get(),
        refused.get()
    );
    // a solver that always fails (or a case check that refuses everything)
    // must not pass
    let accepted = ok.get() + errs.get();
    assert!(accepted >= 16, "only {accepted} of 64 inputs accepted");
    assert!(
        ok.get() as f64 >= MIN_SPH_SUCCESS * accepted as f64,
        "only {} of {accepted} accepted SPH inputs ran (minimum {:.0} %)",
        ok.get(),
        100.0 * MIN_SPH_SUCCESS
    );
}

/// Minimum share of the accepted SPH inputs that must run without an error
/// (the rest may blow up with a clear message: the mutations include
/// δ-SPH off, low sound speeds and the paper scheme with DBC walls; this
/// seed: 30 of 43 ran).
const MIN_SPH_SUCCESS: f64 = 0.5;
