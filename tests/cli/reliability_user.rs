//! What a new user would lose or be misled by, each through the binary
//! (docs/usage.md §4, §1.2, §2): outputs never replace an earlier run or an
//! input, a grain-size override gives the bed geometry it implies, values
//! outside the range of rivers and flumes are warned with their likely
//! cause. Each test's comment says what the user would otherwise lose.
//! SPH children run on one thread and at 4 mm, for a few hundredths of a
//! second of physical time.

use std::path::{Path, PathBuf};

use crate::util::{read, rejects, run, stderr, stdout, stdout_json, tmp, tmp_dir};

/// A very short paper-case SPH run (4 mm, from rest, 0.01 s) into `out`.
fn short_sph(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "sph",
        "-q",
        "--set",
        "sph.particle_spacing=0.004",
        "--init",
        "rest",
        "--t-end",
        "0.01",
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run(&args)
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Without it, `roughbed sph --out DIR` over a finished run replaces that
/// run's checkpoint (exit 0), and the old run's VTK snapshots and `.pvd`
/// stay in DIR, mixed with the new run's outputs: the finished run is lost
/// and the snapshot series lies.
#[test]
fn sph_out_over_an_earlier_run_is_refused_unless_force() {
    let d = tmp("relu-sph-out");
    let o = short_sph(&d, &["--vtk-every", "0.005"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ck = std::fs::read(d.join("checkpoint.bin")).unwrap();
    assert!(d.join("vtk/particles.pvd").is_file());
    // a second run into the same directory: refused, nothing touched
    let o = short_sph(&d, &["--set", "sph.cfl=0.2"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    for n in ["holds the files of another run", "--resume", "--force"] {
        assert!(err.contains(n), "missing `{n}`: {err}");
    }
    assert_eq!(std::fs::read(d.join("checkpoint.bin")).unwrap(), ck);
    assert!(d.join("vtk/particles.pvd").is_file());
    // --force starts over: the old snapshots are gone, the new run is whole
    let o = short_sph(&d, &["--set", "sph.cfl=0.2", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!d.join("vtk").exists(), "old snapshots left behind");
    assert_ne!(std::fs::read(d.join("checkpoint.bin")).unwrap(), ck);
    // --force may not delete the checkpoint a --resume continues from
    let o = run(&[
        "sph",
        "-q",
        "--resume",
        d.to_str().unwrap(),
        "--t-end",
        "0.02",
        "--force",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(d.join("checkpoint.bin").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

/// Without it, `roughbed column victim.toml --out victim.toml` replaces the
/// user's case file with the profile CSV (exit 0): the case is lost.
#[test]
fn column_out_never_writes_over_its_case_file() {
    let d = tmp_dir("relu-victim");
    let case = write(&d, "victim.toml", "[flow]\ndepth = 0.06\n");
    let before = read(&case);
    let c = case.to_str().unwrap();
    rejects(
        &["column", c, "--out", c],
        &[
            "is the case file of this command",
            "refusing to write over an input",
        ],
    );
    assert_eq!(read(&case), before, "the case file was replaced");
    // a link to the case file is the case file too
    #[cfg(unix)]
    {
        let link = d.join("link.csv");
        std::os::unix::fs::symlink(&case, &link).unwrap();
        rejects(
            &["column", c, "--out", link.to_str().unwrap()],
            &["is the case file"],
        );
        assert_eq!(read(&case), before);
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Without it, a gaugings file called `calibration.csv`, or a case called
/// `calibrated.toml`, inside the `--out` directory of `roughbed calibrate`
/// is replaced by the fit's outputs: the field data or the case is lost.
#[test]
fn calibrate_never_writes_over_its_inputs() {
    let d = tmp_dir("relu-calib");
    let gaugings = write(
        &d,
        "calibration.csv",
        "depth,discharge\n0.04,0.011\n0.05,0.016\n0.06,0.022\n",
    );
    let before = read(&gaugings);
    let ds = d.to_str().unwrap();
    rejects(
        &[
            "calibrate",
            "--key",
            "bed.drag_coefficient",
            "--gauged",
            gaugings.to_str().unwrap(),
            "--out",
            ds,
        ],
        &[
            "is the gaugings file (--gauged)",
            "refusing to write over an input",
        ],
    );
    assert_eq!(read(&gaugings), before, "the gaugings were replaced");
    let case = write(&d, "calibrated.toml", "[flow]\ndepth = 0.05\n");
    let case_before = read(&case);
    rejects(
        &[
            "calibrate",
            case.to_str().unwrap(),
            "--key",
            "bed.drag_coefficient",
            "--discharge",
            "0.016",
            "--depth",
            "0.05",
            "--out",
            ds,
        ],
        &["is the case file of this command"],
    );
    assert_eq!(read(&case), case_before, "the case file was replaced");
    // elsewhere the same inputs calibrate as before
    let out = d.join("fit");
    let o = run(&[
        "calibrate",
        "-q",
        "--key",
        "bed.drag_coefficient",
        "--gauged",
        gaugings.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("calibration.csv").is_file() && out.join("calibrated.toml").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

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

/// Without it, `column -q` prints nothing at all, not even the result, and
/// every field-scale `column` call warns about an SPH sound speed that has
/// nothing to do with a 1-D design.
#[test]
fn column_quiet_prints_the_result_and_no_sph_warning() {
    let o = run(&["column", "-q", "gravel-reach"]);
    assert!(o.status.success() && o.stderr.is_empty(), "{}", stderr(&o));
    let q = stdout_json(&["column", "--json", "gravel-reach"])["q"]
        .as_f64()
        .unwrap();
    assert_eq!(stdout(&o), format!("q = {q:.6e} m^2/s\n"));
    let o = run(&["column", "-q", "--discharge", "3", "gravel-reach"]);
    assert!(stdout(&o).starts_with("H = "), "{}", stdout(&o));
    // a field-scale flow (u_max 2.7 m/s) under a 10 m/s sound speed: no SPH warning
    let o = run(&["column", "gravel-reach", "--set", "sph.sound_speed=10"]);
    assert!(o.status.success());
    assert!(!stderr(&o).contains("sound_speed"), "{}", stderr(&o));
}

/// Without it, a misspelt bundled case name (`column gravel-reech`) gets
/// only "no such file", and the user does not learn the case exists.
#[test]
fn a_misspelt_bundled_case_gets_did_you_mean() {
    rejects(
        &["column", "gravel-reech"],
        &[
            "gravel-reech",
            "did you mean the bundled case `gravel-reach`?",
        ],
    );
    rejects(
        &["column", "no-such-case.toml"],
        &["no such file", "the bundled cases are kazemi2017"],
    );
}

/// Without it, a depth that puts the surface inside a derived drag zone is
/// blamed on `bed.roughness_height` "at" a line of a generated text that the
/// user's file does not have, so the user hunts for a key they never wrote.
#[test]
fn a_refused_depth_names_where_the_blamed_key_came_from() {
    let err = rejects(
        &["column", "gravel-reach", "--depth", "0.005"],
        &[
            "bed.roughness_height",
            "derived from bed.grain_diameter = 0.06 m",
        ],
    );
    assert!(!err.contains("case `gravel-reach`:"), "{err}");
}

/// Without it, `roughbed plan ... --out dir/` (a directory that does not
/// exist yet) fails with "Not a directory (os error 20)", which does not
/// say that a plan file path is wanted.
#[test]
fn plan_out_naming_a_directory_says_a_file_is_wanted() {
    let d = tmp("relu-plan-dir");
    let dir = format!("{}/", d.display());
    rejects(
        &["plan", "verify", "--quick", "--out", &dir],
        &["names a directory", "plan.json"],
    );
    assert!(!d.exists());
}

/// Without it, `roughbed help verify` lists figures (a)-(g) while the report
/// has eight, (a)-(h), and the README gives one timing of `verify --quick`
/// without the CPU it was measured on, which a user on another CPU cannot
/// compare with.
#[test]
fn help_and_readme_claims_are_current() {
    let o = run(&["help", "verify"]);
    assert!(stdout(&o).contains("figures (a)-(h)"), "{}", stdout(&o));
    let readme = read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"));
    let i = readme
        .find("`roughbed verify --quick` on the paper case")
        .expect("results");
    let para = &readme[i..i + 600];
    assert!(
        para.contains("AMD EPYC") && para.contains("Intel"),
        "{para}"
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

/// Without it, `roughbed sph --set sph.particle_spacing=0.00002` starts
/// silently and grows to 11.5 GB in 40 s until the machine swaps; a run of
/// hours starts without a word about its cost.
#[test]
fn an_sph_run_states_its_cost_and_refuses_what_the_machine_cannot_hold() {
    let d = tmp("relu-cost");
    let o = run(&[
        "sph",
        "--set",
        "sph.particle_spacing=0.004",
        "--init",
        "rest",
        "--t-end",
        "0.01",
        "--threads",
        "1",
        "--out",
        d.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    // 50 columns x (15 fluid + 4 wall rows): the count the run reports
    assert!(err.contains("sph run: 950 particles"), "{err}");
    assert!(
        err.contains("of memory") && err.contains("estimated wall time"),
        "{err}"
    );
    assert!(!err.contains("more than an hour"), "{err}");
    // 5 micrometre spacing: 4.6e8 particles, hundreds of GB, days of work
    let e = tmp("relu-cost-huge");
    let err = rejects(
        &[
            "sph",
            "--set",
            "sph.particle_spacing=0.000005",
            "--set",
            "sph.length=0.2",
            "--out",
            e.to_str().unwrap(),
        ],
        &["more than this machine's", "--force"],
    );
    assert!(err.contains("more than an hour"), "{err}");
    assert!(!e.join("checkpoint.bin").exists());
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all(&e);
}

/// Without it, a run whose stderr is a CI log or a batch job's file prints
/// no progress at all until it ends: hours without knowing whether it runs.
#[test]
fn plain_progress_lines_when_stderr_is_not_a_terminal() {
    let d = tmp("relu-plain");
    let o = crate::util::roughbed()
        .env("ROUGHBED_PROGRESS_SECONDS", "0")
        .args([
            "sph",
            "--set",
            "sph.particle_spacing=0.004",
            "--init",
            "rest",
            "--t-end",
            "0.5",
            "--threads",
            "1",
            "--out",
            d.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("progress [kazemi2017]: t = "))
        .collect();
    assert!(!lines.is_empty(), "{err}");
    assert!(
        lines
            .iter()
            .all(|l| l.contains("% done") && l.contains("ETA")),
        "{err}"
    );
    // no terminal control characters in a log
    assert!(!err.contains('\r') && !err.contains('\u{1b}'), "{err:?}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Without it, `verify`, `run-plan` and `sweep --sph` ignore Ctrl-C (even
/// twice), only SIGTERM stops them and nothing is saved: an hour of a study
/// is lost to one keystroke. Now SIGINT and SIGTERM stop the runs with
/// their checkpoints (exit 130 and 143), no report is written from
/// unfinished runs, and the printed command continues the study from the
/// checkpoints to its end.
#[cfg(unix)]
#[test]
fn a_study_stops_on_signals_keeps_its_checkpoints_and_continues() {
    use std::process::Stdio;
    use std::time::{Duration, Instant};
    let d = tmp("relu-sigint");
    let ds = d.to_str().unwrap().to_string();
    let args: Vec<String> = [
        "verify",
        "-q",
        "--quick",
        "--start-scale",
        "1",
        "--set",
        "sph.average_from=0.02",
        "--set",
        "sph.t_end=0.3",
        "--set",
        "sph.sample_every=0.002",
        "--set",
        "sph.checkpoint_every=0.01",
        "--no-paper",
        "--no-sps",
        "--threads",
        "1",
        "--out",
        &ds,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let signal = |args: &[String], sig: i32, wait_for_checkpoint: bool| {
        let mut child = crate::util::roughbed()
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let ck = d.join("sph-default").join("checkpoint.bin");
        let t0 = Instant::now();
        if wait_for_checkpoint {
            while !ck.exists() {
                assert!(t0.elapsed() < Duration::from_secs(120), "no checkpoint");
                if let Some(st) = child.try_wait().unwrap() {
                    panic!("exited ({st}) before a checkpoint");
                }
                std::thread::sleep(Duration::from_millis(5));
            }
        } else {
            std::thread::sleep(Duration::from_millis(300));
        }
        // SAFETY: signalling our own child process.
        unsafe {
            libc::kill(child.id() as i32, sig);
        }
        let o = child.wait_with_output().unwrap();
        (o.status.code(), stderr(&o))
    };
    let (code, err) = signal(&args, libc::SIGINT, true);
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted by SIGINT"), "{err}");
    assert!(d.join("sph-default/checkpoint.bin").is_file());
    assert!(
        !d.join("report.md").exists(),
        "a report from unfinished runs"
    );
    let cmd: Vec<String> = err
        .lines()
        .skip_while(|l| !l.contains("with:"))
        .nth(1)
        .expect("the continue command")
        .split_whitespace()
        .skip(1)
        .map(String::from)
        .collect();
    assert_eq!(cmd, args, "the printed command is not the study's");
    // SIGTERM on the continued study: 143 (unless it ended first)
    let (code, err) = signal(&cmd, libc::SIGTERM, false);
    assert!(matches!(code, Some(143 | 0 | 4)), "{code:?}: {err}");
    if code == Some(143) {
        assert!(err.contains("interrupted by SIGTERM"), "{err}");
    }
    // and the printed command runs the study to its end from the checkpoint
    let o = crate::util::roughbed().args(&cmd).output().unwrap();
    assert!(matches!(o.status.code(), Some(0 | 4)), "{}", stderr(&o));
    assert!(d.join("report.md").is_file());
    let s = crate::util::read_json(&d.join("sph-default/summary.json"));
    let (steps, total) = (
        s["stats"]["steps"].as_u64().unwrap(),
        s["stats"]["total_steps"].as_u64().unwrap(),
    );
    assert!(
        steps < total,
        "the run did not resume: {steps} of {total} steps"
    );
    let _ = std::fs::remove_dir_all(&d);
}
