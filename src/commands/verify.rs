//! `roughbed verify`: the main job (docs/validation.md §1, docs/usage.md §3).

use std::path::{Path, PathBuf};

use verify::plan::Outcome;
use verify::report::Report;
use verify::studies::verify::{VerifyOptions, VerifyOutcome};

use super::{out_dir, CaseArgs, Verbosity};

#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  roughbed verify --quick                 # CI-sized cross-check (d_p = 4 mm), a few minutes
  roughbed verify                         # paper resolution d_p = 2 mm
  roughbed verify --quick --set sph.kernel=cubic --set sph.smoothing_ratio=1.3
  roughbed verify cases/kazemi2017.toml --out out/my-verify --no-sps
  roughbed verify laminar --external run/Part.pvd --fluid fluid   # another code's snapshots

Writes report.md, summary.json, SVG figures (a)-(h) and one directory per SPH
run (profile.csv, planeflux.csv, history.csv, summary.json). Exit status 4
when a tolerance of [verify] fails, with one line per failure.")]
pub struct Args {
    #[command(flatten)]
    pub study: Study,
    /// Output directory (default out/verify-<case>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores), shared by the SPH runs, which go side by side
    /// (one per thread; results do not depend on it)
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub external: super::external::ExternalArgs,
}

/// The start of the SPH runs without `--start-scale` (× the steady 1-D
/// profile): below the steady state, so the runs accelerate into it.
pub const DEFAULT_START_SCALE: f64 = 0.85;

/// What the study runs: the options `roughbed verify` and `roughbed plan
/// verify` share.
#[derive(Debug, clap::Args)]
pub struct Study {
    #[command(flatten)]
    pub case: CaseArgs,
    /// CI-sized run: d_p = 4 mm.
    #[arg(long)]
    pub quick: bool,
    /// Start the SPH runs from this multiple of the steady 1-D profile (default 0.85); with
    /// --external, the multiple the external run started from, if known (the reference is
    /// then the 1-D transient from it; unknown, the steady state)
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub start_scale: Option<f64>,
    /// Skip the paper-scheme run.
    #[arg(long)]
    pub no_paper: bool,
    /// Skip the SPS run.
    #[arg(long)]
    pub no_sps: bool,
}

impl Study {
    /// The checked case and the study's options (exit 2 on bad input; the
    /// SPH settings are warned about with the plan's reference,
    /// [`super::warned`]);
    /// `out_dir` is left empty for the caller.
    pub fn options(
        &self,
        threads: Option<usize>,
    ) -> anyhow::Result<(physics::Case, VerifyOptions)> {
        let start_scale = self.start_scale.unwrap_or(DEFAULT_START_SCALE);
        super::check_start_scale(start_scale)?;
        let case = self.case.load_for_sph()?;
        let opts = VerifyOptions {
            quick: self.quick,
            start_scale,
            out_dir: PathBuf::new(),
            threads,
            paper: !self.no_paper,
            sps: !self.no_sps,
        };
        Ok((case, opts))
    }
}

/// Print the report up to the figures and exit 4 with one `FAIL:` line
/// per missed gate (also `roughbed collect`).
pub fn report(outcome: &VerifyOutcome, dir: &Path, v: Verbosity) -> anyhow::Result<()> {
    print_report(&outcome.report, dir, v)
}

/// Print `report` up to the figures and exit 4 with one `FAIL:` line per
/// missed gate (`roughbed verify`, `collect` and `verify --external`).
pub fn print_report(report: &Report, dir: &Path, v: Verbosity) -> anyhow::Result<()> {
    if v != Verbosity::Quiet {
        println!(
            "{}",
            report
                .to_markdown()
                .lines()
                .take_while(|l| !l.starts_with("## Figures"))
                .collect::<Vec<_>>()
                .join("\n")
        );
        println!("report: {}", dir.join("report.md").display());
    }
    super::fail_on(&report.reasons(), "verification check(s) failed")
}

pub fn run(args: Args, v: Verbosity) -> anyhow::Result<()> {
    super::check_threads(args.threads)?;
    if let Some(path) = args.external.external.clone() {
        return super::external::run(path, &args.external, &args.study, args.out.as_deref(), v);
    }
    let t0 = std::time::Instant::now();
    let (case, mut opts) = args.study.options(args.threads)?;
    let dir = out_dir(args.out.as_deref(), "verify", &case)?;
    opts.out_dir = dir.clone();
    let planned = verify::studies::verify::plan(&case, &opts)?;
    let (plan, reference) = super::warned(&case, planned, v);
    match super::run_study(&plan, &reference, &dir, opts.threads, t0, v)? {
        Outcome::Verify(o) => report(&o, &dir, v),
        _ => unreachable!("a verify plan"),
    }
}
