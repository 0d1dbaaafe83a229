//! A study through a plan (docs/usage.md §3.2): `roughbed plan`, one
//! `roughbed run-plan` process per run (two at a time through `xargs -P 2`,
//! as a job array would start them) and `roughbed collect` give the report
//! of the in-process study: the same summary.json, figures and exit status.
//! And bad plan files, indices and missing results are refused with exit 2
//! and a message naming what is wrong.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

use crate::util::{fails, roughbed, stderr, tmp_dir};

/// The tiny verify study: d_p = 5 mm, started from the steady 1-D profile
/// (no spin-up), 0.1 s averaged after 0.1 s; three runs of ≈ 1–2 s each.
const TINY: &[&str] = &[
    "--start-scale",
    "1",
    "--set",
    "sph.particle_spacing=0.005",
    "--set",
    "sph.average_from=0.1",
    "--set",
    "sph.t_end=0.2",
];

/// summary.json without its wall-clock keys: the wall time of a run (and
/// the particle-steps per wall second derived from it) depends on the
/// machine's load and on how the runs were spread over processes, not on
/// the study; every other number is compared exactly.
fn without_wall_clock(v: serde_json::Value) -> serde_json::Value {
    match v {
        serde_json::Value::Object(m) => m
            .into_iter()
            .filter(|(k, _)| {
                ![
                    "wall_seconds",
                    "particle_steps_per_second",
                    "seconds_1d",
                    "seconds_sph",
                ]
                .contains(&k.as_str())
            })
            .map(|(k, v)| (k, without_wall_clock(v)))
            .collect(),
        serde_json::Value::Array(a) => a.into_iter().map(without_wall_clock).collect(),
        v => v,
    }
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    without_wall_clock(serde_json::from_str(&text).unwrap())
}

/// `roughbed run-plan PLAN --index I` for every I, two processes at a time.
fn run_all(plan: &Path, runs: usize) {
    let mut xargs = Command::new("xargs")
        .args([
            "-P",
            "2",
            "-I{}",
            env!("CARGO_BIN_EXE_roughbed"),
            "-q",
            "run-plan",
        ])
        .arg(plan)
        .args(["--index", "{}", "--threads", "1"])
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("xargs");
    let indices: String = (0..runs).map(|i| format!("{i}\n")).collect();
    xargs
        .stdin
        .take()
        .unwrap()
        .write_all(indices.as_bytes())
        .unwrap();
    let o = xargs.wait_with_output().unwrap();
    assert!(o.status.success(), "run-plan: {}", stderr(&o));
}

fn svgs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Run `study` with `args` in process into `inproc`, and write its plan
/// with the same args to `plan`; the in-process run's output (its exit
/// status and FAIL lines are what `collect` must reproduce).
fn study_and_plan(study: &str, args: &[&str], inproc: &Path, plan: &Path) -> std::process::Output {
    let out = roughbed()
        .args(["-q", study])
        .args(args)
        .arg("--out")
        .arg(inproc)
        .output()
        .unwrap();
    let o = roughbed()
        .args(["-q", "plan", study])
        .args(args)
        .arg("--out")
        .arg(plan)
        .output()
        .unwrap();
    assert!(o.status.success(), "plan: {}", stderr(&o));
    out
}

/// `roughbed collect plan`.
fn collect(plan: &Path) -> std::process::Output {
    roughbed()
        .args(["-q", "collect"])
        .arg(plan)
        .output()
        .unwrap()
}

#[test]
fn verify_through_separate_processes_equals_the_in_process_study() {
    let root = tmp_dir("plan-cli-verify");
    let (inproc, planned) = (root.join("in-process"), root.join("planned"));
    let plan = planned.join("plan.json");
    let study = study_and_plan("verify", TINY, &inproc, &plan);
    run_all(&plan, 3);
    for i in 0..3 {
        assert!(planned.join(format!("results/run-{i}.json")).is_file());
    }
    for d in ["sph-default", "sph-paper", "sph-sps"] {
        for f in ["profile.csv", "planeflux.csv", "history.csv"] {
            assert_eq!(
                std::fs::read(inproc.join(d).join(f)).unwrap(),
                std::fs::read(planned.join(d).join(f)).unwrap(),
                "{d}/{f}"
            );
        }
    }
    let collected = collect(&plan);
    // same exit status (0, or 4 with the same FAIL lines) as the study
    assert_eq!(collected.status.code(), study.status.code());
    let fail_lines = |o: &std::process::Output| -> Vec<String> {
        stderr(o)
            .lines()
            .filter(|l| l.starts_with("FAIL:"))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(fail_lines(&collected), fail_lines(&study));
    let (a, b) = (summary(&inproc), summary(&planned));
    assert_eq!(a["runs"].as_array().map(Vec::len), Some(3));
    assert_eq!(a, b, "summary.json differs beyond the wall-clock keys");
    let (fa, fb) = (svgs(&inproc), svgs(&planned));
    assert!(fa.len() >= 7, "{} figures", fa.len());
    assert!(fa == fb, "the figures differ");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn converge_through_separate_processes_equals_the_in_process_study() {
    let root = tmp_dir("plan-cli-converge");
    let (inproc, planned) = (root.join("in-process"), root.join("planned"));
    let plan = planned.join("plan.json");
    let args = [
        "--spacings",
        "0.005,0.004",
        "--start-scale",
        "1",
        "--set",
        "sph.average_from=0.1",
        "--set",
        "sph.t_end=0.2",
    ];
    let study = study_and_plan("converge", &args, &inproc, &plan);
    run_all(&plan, 2);
    let collected = collect(&plan);
    assert_eq!(collected.status.code(), study.status.code());
    let (a, b) = (summary(&inproc), summary(&planned));
    assert_eq!(a["rows"].as_array().map(Vec::len), Some(2));
    assert_eq!(a, b, "summary.json differs beyond the wall-clock keys");
    assert!(svgs(&inproc) == svgs(&planned), "convergence.svg differs");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn bad_plans_indices_and_missing_results_are_refused() {
    let root = tmp_dir("plan-cli-bad");
    let plan = root.join("plan.json");
    let p = plan.to_str().unwrap();
    let o = roughbed()
        .args(["-q", "plan", "verify"])
        .args(TINY)
        .args(["--no-sps", "--out", p])
        .output()
        .unwrap();
    assert!(o.status.success(), "plan: {}", stderr(&o));
    // a case in the plan reads back as the case planned (the plan refuses
    // itself otherwise); here: the resolved spacing is in the file
    let text = std::fs::read_to_string(&plan).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        json["runs"][1]["case"]["sph"]["particle_spacing"].as_f64(),
        Some(0.005)
    );
    assert_eq!(json["runs"][1]["case"]["sph"]["kernel"], "cubic");

    fails(
        &["run-plan", p, "--index", "2"],
        2,
        &["--index 2", "2 run(s)", "allowed 0 <= --index <= 1"],
    );
    fails(
        &["collect", p],
        2,
        &["no result of run(s) 0, 1 of 2", "run-plan"],
    );
    let missing = root.join("nope.json");
    fails(
        &["run-plan", missing.to_str().unwrap(), "--index", "0"],
        2,
        &["cannot read", "nope.json"],
    );
    let garbage = root.join("garbage.json");
    std::fs::write(&garbage, "{ not json").unwrap();
    fails(
        &["collect", garbage.to_str().unwrap()],
        2,
        &["garbage.json", "not a roughbed plan file"],
    );
    let old = root.join("old").join("plan.json");
    std::fs::create_dir_all(old.parent().unwrap()).unwrap();
    std::fs::write(
        &old,
        text.replacen(
            &format!("\"format\": {}", verify::plan::FORMAT),
            "\"format\": 99",
            1,
        ),
    )
    .unwrap();
    fails(
        &["run-plan", old.to_str().unwrap(), "--index", "0"],
        2,
        &["format 99", "write the plan again"],
    );
    // a result file that is not one is named
    let results = root.join("results");
    std::fs::create_dir_all(&results).unwrap();
    let bogus = serde_json::json!({"format": verify::plan::FORMAT, "roughbed_version": env!("CARGO_PKG_VERSION"), "index": 0});
    std::fs::write(results.join("run-0.json"), bogus.to_string()).unwrap();
    std::fs::write(results.join("run-1.json"), "{}").unwrap();
    fails(
        &["collect", p],
        2,
        &["run-0.json", "not a roughbed result file"],
    );
    fails(
        &["plan", "verify", "--out", root.to_str().unwrap()],
        2,
        &["is a directory", "plan.json"],
    );
    let _ = std::fs::remove_dir_all(&root);
}
