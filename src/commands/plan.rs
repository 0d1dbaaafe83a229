//! `roughbed plan <study>`: write the independent runs of a study to a plan
//! file, for `roughbed run-plan` (one process per run, e.g. a job array)
//! and `roughbed collect` (docs/usage.md §3.2).

use std::path::PathBuf;

use anyhow::Context;

use super::{converge, sweep, verify, InputError, Verbosity};

#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  roughbed plan verify --quick --out out/verify-plan/plan.json
  roughbed plan converge --spacings 0.004,0.002 --schemes default,paper --out conv/plan.json
  roughbed plan sweep --sph --set sph.particle_spacing=0.004 --out sweep/plan.json

Then, for I in 0..N-1 (separate processes, machines or Slurm array tasks):
  roughbed run-plan out/verify-plan/plan.json --index I
and at the end:
  roughbed collect out/verify-plan/plan.json
The plan's directory is the study's output directory: the runs' files and
results/run-<I>.json go there, and collect writes report.md, summary.json
and the figures there, as the study itself does.")]
pub struct Args {
    #[command(subcommand)]
    pub study: StudyCmd,
}

/// The study to plan, with the options of its own command.
#[derive(Debug, clap::Subcommand)]
pub enum StudyCmd {
    /// The runs of `roughbed verify`.
    Verify(PlanVerify),
    /// The runs of `roughbed converge`.
    Converge(PlanConverge),
    /// The runs of `roughbed sweep` (none without --sph).
    Sweep(PlanSweep),
}

/// Where the plan goes.
#[derive(Debug, clap::Args)]
pub struct PlanOut {
    /// The plan file to write (JSON); its directory is the study's output directory.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct PlanVerify {
    #[command(flatten)]
    pub study: verify::Study,
    #[command(flatten)]
    pub out: PlanOut,
}

#[derive(Debug, clap::Args)]
pub struct PlanConverge {
    #[command(flatten)]
    pub study: converge::Study,
    #[command(flatten)]
    pub out: PlanOut,
}

#[derive(Debug, clap::Args)]
pub struct PlanSweep {
    #[command(flatten)]
    pub study: sweep::Study,
    #[command(flatten)]
    pub out: PlanOut,
}

pub fn run(args: Args, v: Verbosity) -> anyhow::Result<()> {
    let out = match &args.study {
        StudyCmd::Verify(a) => &a.out.out,
        StudyCmd::Converge(a) => &a.out.out,
        StudyCmd::Sweep(a) => &a.out.out,
    };
    // `--out dir/` names a directory that does not exist yet
    let trailing = out
        .to_str()
        .is_some_and(|t| t.ends_with('/') || t.ends_with(std::path::MAIN_SEPARATOR));
    if out.is_dir() || trailing {
        return Err(InputError(format!(
            "--out {}: {} a directory; give the path of the plan file, e.g. {}",
            out.display(),
            if out.is_dir() { "is" } else { "names" },
            out.join("plan.json").display()
        ))
        .into());
    }
    let plan = match &args.study {
        StudyCmd::Verify(a) => {
            let (case, opts) = a.study.options(None)?;
            let planned = ::verify::studies::verify::plan(&case, &opts)?;
            super::warned(&case, planned, v).0
        }
        StudyCmd::Converge(a) => {
            let (case, schemes) = a.study.options()?;
            let s = &a.study;
            let planned =
                ::verify::studies::converge::plan(&case, &s.spacings, &schemes, s.start_scale)?;
            super::warned(&case, planned, v).0
        }
        StudyCmd::Sweep(a) => {
            let (case, parameters) = a.study.options()?;
            let s = &a.study;
            ::verify::studies::sweep::plan(&case, &parameters, s.sph, s.start_scale)?.0
        }
    };
    let text = plan.to_json()?;
    super::write_file(out, text.as_bytes()).context("cannot write the plan")?;
    if v != Verbosity::Quiet {
        let n = plan.runs.len();
        println!(
            "plan: {} ({} study, {n} run(s))",
            out.display(),
            plan.study.name()
        );
        for (i, r) in plan.runs.iter().enumerate() {
            println!("  run {i}: {}", r.label);
        }
        if n > 0 {
            println!(
                "next: roughbed run-plan {} --index I   for I = 0..{}",
                out.display(),
                n - 1
            );
        }
        println!("then: roughbed collect {}", out.display());
    }
    Ok(())
}
