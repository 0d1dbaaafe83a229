//! `roughbed sph`: run the 2-D SPH model with a progress bar, checkpoints,
//! averaged profiles (CSV), plane-flux stresses, history, VTK snapshots.
//! Ctrl-C writes a final checkpoint and the averages so far.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::Context;
use verify::run::files::{
    is_vtk_output, recorded_interval, MIN_WINDOW_SAMPLES, STANDALONE_FILES, VTK_DIR,
};
use verify::run::{Against, Measured, Options, Resume, Run, Start, Window};

mod cost;

use super::progress::SphBars;
use super::{out_dir, write_file, CaseArgs, InputError, Verbosity};
use cost::{bytes, machine_memory, Cost};

/// Heights at which `roughbed sph --init column` tabulates its start
/// (n + 1 equally spaced from the bed level to the surface).
const START_SAMPLES: usize = 400;

/// Exit code of a run stopped by Ctrl-C (128 + SIGINT).
const EXIT_INTERRUPTED: i32 = 130;

const EXAMPLES: &str = "\
Examples:
  roughbed sph --set sph.particle_spacing=0.004 --t-end 5      quick paper-case run
  roughbed sph --init column --init-scale 0.7                  start from 0.7 x the 1-D profile
  roughbed sph cases/laminar.toml --vtk-every 0.1              laminar film with ParaView snapshots
  roughbed sph --resume out/sph-kazemi2017 --t-end 30          continue a run (its case is in the checkpoint)
  roughbed sph --resume out/a --out out/b --t-end 30           continue into another directory (out/a untouched)
  roughbed sph --out out/a --force                             start over where an earlier run's files are

Writes into --out (default out/sph-<case>): profile.csv (time-averaged bins:
z, z_mean, u, w, rho, p, tau_model, tau_visc, tau_reynolds, tau_total, drag,
u_rms, w_rms, samples, nut, and k, epsilon with k-epsilon; SI units in the
header), planeflux.csv (x-momentum flux
through horizontal planes by pair-force kind), history.csv (q, kinetic
energy, max|u|, density spread, dt), windows.csv (<u> per bin per time
window), summary.json, checkpoint.bin and vtk/particles_*.vtp with
vtk/particles.pvd (the snapshots with their physical times, for ParaView).
An --out directory holding another run's files is refused unless the run
resumes there (--resume) or --force deletes those files first.
Steadiness is judged only over an averaging window of at least half the
relaxation time of the flow (docs/usage.md §2.1), otherwise \"not judged\".
Exit code 2 on bad input or a refused checkpoint, 3 on a blow-up, 130 when
interrupted (Ctrl-C; the command that continues the run is printed).";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Physical end time (s); default sph.t_end of the case.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub t_end: Option<f64>,
    /// Output directory (default out/sph-<case>, or the --resume directory).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Initial state: rest or column (init-scale x the steady 1-D profile);
    /// same as --set sph.init=...
    #[arg(long, value_name = "rest|column")]
    pub init: Option<String>,
    /// Scale of the 1-D profile for --init column; same as --set sph.init_scale=...
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub init_scale: Option<f64>,
    /// Resume from the checkpoint in DIR. Without CASE the case stored in the
    /// checkpoint is used (--set options apply on top); a CASE and --set
    /// options must give the same case. With --out elsewhere, DIR is only read.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Write a VTK snapshot every T seconds of simulated time. A resumed run
    /// whose directory holds a snapshot series continues it at the series'
    /// interval without this option.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub vtk_every: Option<f64>,
    /// With --resume: write no snapshots in this run, although the run being
    /// resumed wrote a series.
    #[arg(long, conflicts_with = "vtk_every")]
    pub no_vtk: bool,
    /// Worker threads, at least 1 (default: all cores).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Start over in an --out directory that holds another run's files:
    /// delete those files first (without --force such a directory is
    /// refused; --resume continues the run in it instead). Also runs a case
    /// whose memory estimate exceeds the machine's memory.
    #[arg(long)]
    pub force: bool,
}

/// The files of an earlier run in `dir` (its outputs, and `vtk/` when it
/// holds snapshots).
fn earlier_run_files(dir: &std::path::Path) -> Vec<String> {
    let mut found: Vec<String> = STANDALONE_FILES
        .iter()
        .filter(|f| dir.join(f).exists())
        .map(|f| f.to_string())
        .collect();
    if let Ok(entries) = std::fs::read_dir(dir.join(VTK_DIR)) {
        if entries
            .flatten()
            .any(|e| is_vtk_output(&e.file_name().to_string_lossy()))
        {
            found.push("vtk/".into());
        }
    }
    found
}

/// Delete the files of an earlier run in `dir` (`--force`): its outputs and
/// snapshots; other files are left alone.
fn clear_earlier_run(dir: &std::path::Path) -> anyhow::Result<()> {
    for f in STANDALONE_FILES {
        let p = dir.join(f);
        if p.exists() {
            std::fs::remove_file(&p)
                .with_context(|| format!("--force: cannot delete {}", p.display()))?;
        }
    }
    let vtk = dir.join(VTK_DIR);
    if let Ok(entries) = std::fs::read_dir(&vtk) {
        for e in entries.flatten() {
            if is_vtk_output(&e.file_name().to_string_lossy()) {
                std::fs::remove_file(e.path())
                    .with_context(|| format!("--force: cannot delete {}", e.path().display()))?;
            }
        }
        // the directory goes too when nothing else is in it
        let _ = std::fs::remove_dir(&vtk);
    }
    Ok(())
}

pub fn run(args: Args, v: Verbosity) -> anyhow::Result<()> {
    super::check_threads(args.threads)?;
    if let Some(t) = args.t_end {
        if !(t.is_finite() && t > 0.0) {
            return Err(InputError(format!(
                "--t-end {t}: out of range: allowed --t-end > 0 (s)"
            ))
            .into());
        }
    }
    if let Some(e) = args.vtk_every {
        if !(e.is_finite() && e > 0.0) {
            return Err(InputError(format!(
                "--vtk-every {e}: out of range: allowed --vtk-every > 0 (s)"
            ))
            .into());
        }
    }
    // what the checkpoint to resume from holds (checked before anything runs)
    let info = match &args.resume {
        Some(r) => {
            let file = r.join(sph::checkpoint::FILE);
            if !file.is_file() {
                return Err(InputError(format!(
                    "--resume {}: no checkpoint there ({} not found); start the run with --out {} first",
                    r.display(),
                    file.display(),
                    r.display()
                ))
                .into());
            }
            Some(sph::checkpoint::info(r)?)
        }
        None => None,
    };
    let mut case = match info.as_ref().map(|i| &i.case) {
        // `--resume DIR` without a case file: the case the run started with
        Some(stored) if args.case.case.is_none() => {
            let sets: Vec<&str> = args.case.set.iter().map(String::as_str).collect();
            let c = stored.with_overrides(&sets)?;
            c.check_sph()?;
            c
        }
        _ => args.case.load_for_sph()?,
    };
    let mut sets = Vec::new();
    if let Some(i) = &args.init {
        // the values of sph.init, spelt by the case schema
        let names: Vec<String> = physics::Init::ALL.iter().map(|v| v.name()).collect();
        if !names.contains(i) {
            let expected = names.join("` or `");
            return Err(InputError(format!("--init {i}: expected `{expected}`")).into());
        }
        sets.push(format!("sph.init={i}"));
    }
    if let Some(s) = args.init_scale {
        sets.push(format!("sph.init_scale={s}"));
    }
    if !sets.is_empty() {
        let s: Vec<&str> = sets.iter().map(String::as_str).collect();
        case = case.with_overrides(&s)?;
    }
    let t_end = args.t_end.unwrap_or(case.sph.t_end);
    if let (Some(i), Some(r)) = (&info, &args.resume) {
        if t_end <= i.t {
            let given = match args.t_end {
                Some(t) => format!("--t-end {t} s"),
                None => format!("sph.t_end = {t_end} s"),
            };
            return Err(InputError(format!(
                "--resume {}: {given} is not later than the time of its checkpoint, t = {} s \
                 (step {}): nothing to run; give --t-end later than {} s to extend the run",
                r.display(),
                i.t,
                i.step,
                i.t
            ))
            .into());
        }
    }
    let vtk_every = vtk_interval(&args, info.as_ref(), v)?;
    let out = match (&args.out, &args.resume) {
        (Some(o), _) => out_dir(Some(o), "sph", &case)?,
        (None, Some(r)) => out_dir(Some(r), "sph", &case)?,
        (None, None) => out_dir(None, "sph", &case)?,
    };
    let resuming_here = args.resume.as_ref().is_some_and(|r| {
        matches!(
            (std::fs::canonicalize(r), std::fs::canonicalize(&out)),
            (Ok(a), Ok(b)) if a == b
        )
    });
    if let Some(p) = args.case.input_file() {
        let outputs: Vec<PathBuf> = STANDALONE_FILES.iter().map(|f| out.join(f)).collect();
        super::refuse_overwriting_inputs(&outputs, &[("the case file", p)]).context("--out")?;
    }
    // an earlier run's files are never replaced or mixed with this run's:
    // continue that run (--resume) or start over (--force)
    if resuming_here && args.force {
        return Err(InputError(format!(
            "--force with --resume {}: would delete the checkpoint this run resumes from; \
             drop --force to continue the run, or give --out NEW_DIR to continue it elsewhere",
            out.display()
        ))
        .into());
    }
    if !resuming_here {
        let found = earlier_run_files(&out);
        if !found.is_empty() {
            if args.force {
                clear_earlier_run(&out)?;
            } else {
                let dir = shell_word(&out.to_string_lossy());
                return Err(InputError(format!(
                    "--out {}: holds the files of another run ({}); refusing to replace or mix \
                     them: continue that run with `roughbed sph --resume {dir} --t-end T`, \
                     start over in it with --force (deletes those files), or give another --out",
                    out.display(),
                    found.join(", ")
                ))
                .into());
            }
        }
    }
    // checkpoints go to the output directory; a --resume directory elsewhere
    // is only read: its checkpoint is checked against the case and copied
    if let Some(r) = &args.resume {
        if !resuming_here {
            let from = r.join(sph::checkpoint::FILE);
            let bytes =
                std::fs::read(&from).with_context(|| format!("cannot read {}", from.display()))?;
            sph::checkpoint::decode(&case, &bytes, &from.display().to_string())?;
            write_file(&out.join(sph::checkpoint::FILE), &bytes)?;
        }
    }
    // the 1-D steady state: seeds --init column and is the reference for q
    let need_profile = case.sph.init == physics::Init::Column && args.resume.is_none();
    let steady = match column::solve_steady(&case) {
        Ok(s) => Some(s),
        Err(e) if need_profile => {
            return Err(anyhow::Error::new(e).context("1-D column solve for --init column"))
        }
        Err(_) => None,
    };
    // what the run will cost, before it starts: refuse what the machine
    // cannot hold, warn about what takes hours
    let t_from = info.as_ref().map_or(0.0, |i| i.t);
    let u_max = steady.as_ref().map_or(0.0, |s| s.summary.u_max);
    let cost = Cost::of(&case, t_end - t_from, u_max, args.threads);
    if v != Verbosity::Quiet {
        eprintln!("{}", cost.line());
    }
    if cost.wall_seconds > 3600.0 && v != Verbosity::Quiet {
        eprintln!(
            "warning: the estimated wall time is {} (more than an hour); Ctrl-C stops the \
             run with a checkpoint, --resume continues it",
            super::progress::hms(cost.wall_seconds)
        );
    }
    if let Some(total) = machine_memory() {
        if cost.memory_bytes > total && !args.force {
            return Err(InputError(format!(
                "this run needs about {} of memory ({} particles), more than this machine's {}; \
                 raise sph.particle_spacing (the particle count goes as 1/d_p^2) or shorten \
                 sph.length, or give --force to try anyway",
                bytes(cost.memory_bytes),
                cost.particles,
                bytes(total)
            ))
            .into());
        }
    }
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // a second handler in the same process (tests) is not an error here
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::Relaxed));
    }
    super::warn_sph_settings(&case, steady.as_ref(), v);
    if t_end <= case.sph.average_from && v != Verbosity::Quiet {
        // legitimate for a spin-up to be resumed later with a longer --t-end
        eprintln!(
            "warning: --t-end {t_end} s is not later than sph.average_from = {} s: nothing \
             will be averaged (profile.csv holds no samples); resume with a later --t-end \
             or lower sph.average_from",
            case.sph.average_from
        );
    }
    // `roughbed sph` tabulates the start at 401 equally spaced heights
    let run = Run {
        label: case.name.clone(),
        case: case.clone(),
        start: if need_profile {
            Start::Scaled {
                scale: case.sph.init_scale,
                samples: Some(START_SAMPLES),
            }
        } else {
            Start::Rest
        },
        window: Window {
            average_from: case.sph.average_from,
            t_end,
        },
        out_dir: Some(out.clone()),
    };
    let opts = Options {
        threads: args.threads,
        resume: if args.resume.is_some() {
            Resume::Always
        } else {
            Resume::Never
        },
        vtk_every,
        stop: Some(stop.clone()),
        ..Default::default()
    };
    let q1 = steady.as_ref().map(|s| s.summary.q);
    let mut bars = SphBars::new(v).with_reference(q1);
    let result = run.execute(Against::Own(steady.as_ref()), &opts, &mut |l, p| {
        bars.update(l, p)
    });
    bars.finish();
    let done = result.map_err(|e| match e {
        verify::HarnessError::Sph { source, .. } => {
            anyhow::Error::new(source).context(format!("SPH run of case `{}`", case.name))
        }
        e => anyhow::Error::new(e),
    })?;
    let Measured::Standalone(sum) = done.measured else {
        unreachable!("a run on its own is measured on its own")
    };
    let res = &done.output;
    let t_run = res.stats.t;
    let (window, min_window) = (sum.averaging_window, sum.min_steadiness_window);
    let (averaged, steadiness, share, nu_num) = (
        sum.averaged(),
        sum.steadiness,
        sum.pressure_share_mid_depth,
        sum.nu_numerical_mid_depth,
    );
    if v != Verbosity::Quiet {
        let st = &res.stats;
        println!(
            "{}: t = {:.3} s{}, {} steps, {} fluid + {} wall particles, {:.2} M particle-steps/s, dt = {:.3e} s ({} limit)",
            case.name,
            st.t,
            if res.interrupted { " (interrupted)" } else { "" },
            st.total_steps,
            st.fluid_particles,
            st.wall_particles,
            st.particle_steps_per_second / 1e6,
            st.dt,
            st.dt_limit
        );
        if averaged {
            let rel = q1.map_or(String::new(), |q| {
                format!(" = {:.3} x the 1-D q", res.q_mean / q)
            });
            let judgement = match steadiness {
                "steady" => "steady".to_string(),
                "not steady" => "NOT steady".to_string(),
                _ => format!(
                    "steadiness not judged: the {window:.3} s window ({} samples) is shorter \
                     than {}",
                    sum.samples,
                    match min_window {
                        Some(m) => format!(
                            "{m:.3} s (half the relaxation time of the flow) or \
                             {MIN_WINDOW_SAMPLES} samples"
                        ),
                        None => "needed (no 1-D relaxation time)".into(),
                    }
                ),
            };
            println!(
                "mean q over the averaging window {:.5e} m^2/s{rel}; trend {:+.4} ({judgement})",
                res.q_mean, res.trend,
            );
            println!(
                "pressure-pair share of the mid-depth stress {:.1} % (numerical viscosity {:.2e} m^2/s)",
                100.0 * share,
                nu_num
            );
        } else if res.interrupted {
            println!(
                "nothing averaged yet: the run was stopped at t = {t_run:.3} s, before 3 samples \
                 after sph.average_from = {} s",
                case.sph.average_from
            );
        } else {
            println!(
                "nothing averaged: the run ended at t = {t_run:.3} s, before 3 samples after \
                 sph.average_from = {} s (no mean q, the profile holds no samples); resume with a \
                 later --t-end",
                case.sph.average_from
            );
        }
        println!("wrote {}", out.display());
    }
    if res.interrupted {
        // the checkpoint holds the case: --resume alone continues the run
        let mut cmd = format!(
            "roughbed sph --resume {}",
            shell_word(&out.to_string_lossy())
        );
        if let Some(t) = args.t_end {
            cmd.push_str(&format!(" --t-end {t}"));
        }
        if args.no_vtk {
            cmd.push_str(" --no-vtk");
        } else if let Some(e) = args.vtk_every {
            cmd.push_str(&format!(" --vtk-every {e}"));
        }
        if let Some(n) = args.threads {
            cmd.push_str(&format!(" --threads {n}"));
        }
        eprintln!(
            "interrupted at t = {t_run:.4} s: checkpoint and averages so far written to {}; \
             continue with:\n  {cmd}",
            out.display()
        );
        std::process::exit(EXIT_INTERRUPTED);
    }
    Ok(())
}

/// `s` quoted for a POSIX shell when it needs it.
pub(in crate::commands) fn shell_word(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The numbers of the snapshots `particles_NNNNN.vtp` in `dir`.
fn snapshot_numbers(dir: &Path) -> Vec<u64> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_prefix("particles_")?
                .strip_suffix(".vtp")?
                .parse()
                .ok()
        })
        .collect()
}

/// The snapshot interval of this run: `--vtk-every`; on `--resume` of a
/// run that wrote a series, that series' interval (recorded in its
/// `particles.pvd`) unless `--no-vtk`, so that resuming does not silently
/// end the series. A series without a record, or another interval whose
/// snapshot numbers would overwrite the series' files, is refused.
fn vtk_interval(
    args: &Args,
    info: Option<&sph::checkpoint::Info>,
    v: Verbosity,
) -> anyhow::Result<Option<f64>> {
    let (Some(resume), Some(info)) = (&args.resume, info) else {
        return Ok(args.vtk_every);
    };
    let dir = resume.join("vtk");
    let numbers = snapshot_numbers(&dir);
    if args.no_vtk || numbers.is_empty() {
        return Ok(args.vtk_every);
    }
    let recorded = recorded_interval(&dir);
    match (args.vtk_every, recorded) {
        (None, Some(e)) => {
            if v != Verbosity::Quiet {
                eprintln!(
                    "note: continuing the VTK series of {} every {e} s (--vtk-every T to change \
                     the interval, --no-vtk to write no snapshots)",
                    dir.display()
                );
            }
            Ok(Some(e))
        }
        (None, None) => Err(InputError(format!(
            "--resume {}: {} holds {} VTK snapshot(s) but no record of their interval (no \
             `vtk_every` line in particles.pvd, e.g. the run was killed before writing it): \
             give --vtk-every T to continue the series, or --no-vtk to write no snapshots",
            resume.display(),
            dir.display(),
            numbers.len()
        ))
        .into()),
        (Some(e), Some(r)) if e != r => {
            // the first number this run writes is that of the first multiple
            // of e after the checkpoint's time (the driver's cadence)
            let first = (info.t / e).floor() as u64 + 1;
            let same_dir = args.out.as_ref().is_none_or(|o| {
                matches!((std::fs::canonicalize(o), std::fs::canonicalize(resume)), (Ok(a), Ok(b)) if a == b)
            });
            match numbers.iter().filter(|&&k| k >= first).max() {
                Some(k) if same_dir => Err(InputError(format!(
                    "--vtk-every {e}: the VTK series in {} is every {r} s; at {e} s this run \
                     would number its snapshots from {first} and overwrite particles_{k:05}.vtp \
                     of the series: resume with --vtk-every {r} (or without --vtk-every), or \
                     into another --out",
                    dir.display()
                ))
                .into()),
                _ => Ok(Some(e)),
            }
        }
        (Some(e), _) => Ok(Some(e)),
    }
}

#[cfg(test)]
mod tests {
    /// The help's value name of `--init` lists the values of `sph.init`, as
    /// the case schema spells them (clap takes a constant there).
    #[test]
    fn init_value_name_lists_the_case_values() {
        let cmd = <super::Args as clap::Args>::augment_args(clap::Command::new("sph"));
        let init = cmd
            .get_arguments()
            .find(|a| a.get_id() == "init")
            .expect("--init");
        let shown: Vec<String> = init
            .get_value_names()
            .expect("a value name")
            .iter()
            .map(|s| s.to_string())
            .collect();
        let names: Vec<String> = physics::Init::ALL.iter().map(|v| v.name()).collect();
        assert_eq!(shown, vec![names.join("|")]);
    }
}
