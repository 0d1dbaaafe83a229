//! Long runs: an SPH run states its cost and refuses what the machine
//! cannot hold, prints plain progress lines into a log, and a study
//! stopped by a signal keeps its checkpoints and continues.

use crate::util::{rejects, run, stderr, tmp};

/// Without it, `roughbed sph --set sph.particle_spacing=0.00002` starts
/// silently and grows to 11.5 GB in 40 s until the machine swaps; a run of
/// hours starts without a word about its cost.
#[test]
fn an_sph_run_states_its_cost_and_refuses_what_the_machine_cannot_hold() {
    let d = tmp("relu-cost");
    let o = run(&super::sph_args(&d, "0.01"));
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
        .args(super::sph_args(&d, "0.5"))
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
