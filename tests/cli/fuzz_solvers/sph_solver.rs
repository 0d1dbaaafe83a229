//! The SPH fuzzer: very short `sph::run`s of mutated cases (spacing,
//! length, scheme choices, numeric keys, wild overrides) under a watchdog,
//! each output checked: no NaN in its profile, plane flux, history and VTK
//! snapshots, and its checkpoint reads back.

use std::cell::Cell;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use physics::Case;
use proptest::prelude::*;

use super::{all_finite, bases, clear, fuzz};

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
