//! Outputs never replace an earlier run or an input: `sph --out` over a
//! finished run, `column --out` naming its case file, `calibrate` over its
//! gaugings or case, and a `plan --out` that names a directory.

use std::path::Path;

use super::write;
use crate::util::{read, rejects, run, stderr, tmp, tmp_dir};

/// A very short paper-case SPH run (4 mm, from rest, 0.01 s) into `out`.
fn short_sph(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = super::sph_args(out, "0.01");
    args.push("-q");
    args.extend_from_slice(extra);
    run(&args)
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
