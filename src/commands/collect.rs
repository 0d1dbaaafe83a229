//! `roughbed collect PLAN`: the report of a study whose runs went
//! separately (`roughbed run-plan`), the same report, files and exit status
//! as the study's own command (docs/usage.md §3.2).

use std::path::PathBuf;

use verify::plan::{collect_file, plan_dir, Outcome};

use super::{converge, sweep, verify as verify_cmd, Verbosity};

#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  roughbed collect out/verify-plan/plan.json

Reads results/run-<I>.json of every run next to the plan (an error names the
missing runs), writes report.md, summary.json and the figures there and exits
as the study would: 4 when a gate of verify or converge fails.")]
pub struct Args {
    /// The plan file (from `roughbed plan`).
    #[arg(value_name = "PLAN")]
    pub plan: PathBuf,
}

pub fn run(args: Args, v: Verbosity) -> anyhow::Result<()> {
    let outcome = collect_file(&args.plan)?;
    let dir = plan_dir(&args.plan);
    match &outcome {
        Outcome::Verify(o) => verify_cmd::report(o, &dir, v),
        Outcome::Converge(o) => converge::report(o, &dir, v),
        Outcome::Sweep(o) => sweep::report(o, false, v),
    }
}
