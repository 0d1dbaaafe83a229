//! A run interrupted by a checkpoint and resumed equals the uninterrupted
//! run bitwise (state, averages and history: the final checkpoints are
//! byte-identical), and bad checkpoints are refused.

use std::path::PathBuf;

use physics::Case;
use sph::RunOptions;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("roughbed-sph-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn case() -> Case {
    Case::paper()
        .with_overrides(&[
            "sph.particle_spacing=0.004",
            "sph.init=rest",
            "sph.shifting=1",
            "sph.t_end=0.12",
            "sph.average_from=0.03",
            "sph.sample_every=0.005",
            "sph.checkpoint_every=0.05",
        ])
        .unwrap()
}

#[test]
fn resume_equals_uninterrupted() {
    let c = case();
    let da = dir("a");
    let db = dir("b");
    let full = sph::run(
        &c,
        &RunOptions {
            checkpoint_dir: Some(da.clone()),
            ..Default::default()
        },
        &mut |_| {},
    )
    .unwrap();
    // first part, stop at 0.06 s (a checkpoint is written at the end)
    sph::run(
        &c,
        &RunOptions {
            t_end: Some(0.06),
            checkpoint_dir: Some(db.clone()),
            ..Default::default()
        },
        &mut |_| {},
    )
    .unwrap();
    let resumed = sph::run(
        &c,
        &RunOptions {
            checkpoint_dir: Some(db.clone()),
            resume: true,
            ..Default::default()
        },
        &mut |_| {},
    )
    .unwrap();
    let a = std::fs::read(da.join("checkpoint.bin")).unwrap();
    let b = std::fs::read(db.join("checkpoint.bin")).unwrap();
    assert!(a == b, "final checkpoints differ");
    assert_eq!(full.profile.to_csv(), resumed.profile.to_csv());
    assert_eq!(full.plane_flux.to_csv(), resumed.plane_flux.to_csv());
    assert_eq!(full.history, resumed.history);
    assert_eq!(full.stats.total_steps, resumed.stats.total_steps);

    // a different case is refused
    let other = c.with_overrides(&["sph.cfl=0.15"]).unwrap();
    let e = sph::run(
        &other,
        &RunOptions {
            checkpoint_dir: Some(db.clone()),
            resume: true,
            ..Default::default()
        },
        &mut |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("different case"), "{e}");
    // a truncated file is refused
    let p = db.join("checkpoint.bin");
    std::fs::write(&p, &b[..b.len() - 100]).unwrap();
    let e = sph::run(
        &c,
        &RunOptions {
            checkpoint_dir: Some(db.clone()),
            resume: true,
            ..Default::default()
        },
        &mut |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("truncated"), "{e}");
    let _ = std::fs::remove_dir_all(&da);
    let _ = std::fs::remove_dir_all(&db);
}

#[test]
fn stop_flag_returns_averages_so_far() {
    let c = case();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let s2 = stop.clone();
    let out = sph::run(
        &c,
        &RunOptions {
            stop: Some(stop),
            ..Default::default()
        },
        &mut |p| {
            if p.t > 0.0 {
                s2.store(true, std::sync::atomic::Ordering::Relaxed)
            }
        },
    )
    .unwrap();
    assert!(out.interrupted);
    assert!(out.stats.t < c.sph.t_end);
}
