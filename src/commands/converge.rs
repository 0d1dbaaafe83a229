//! `roughbed converge`: refinement study (docs/validation.md, docs/usage.md §3.1).

use std::path::{Path, PathBuf};

use verify::plan::Outcome;
use verify::schemes::Scheme;
use verify::studies::converge::ConvergeOutcome;

use super::{out_dir, CaseArgs, InputError, Verbosity};

#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  roughbed converge                                   # d_p = 4, 2, 1 mm, default scheme
  roughbed converge --spacings 0.004,0.002 --schemes default,paper
  roughbed converge --schemes default,paper,wendland-only=sph.shifting=0

A scheme is `default`, `paper` (the paper's plain form, default c0 and integrator),
`paper-c16` (the plain form with the paper's c0 = 16 m/s, the predictor-corrector and CFL 0.2),
`default-c16` (the default scheme with the predictor-corrector and CFL 0.2), or
NAME=KEY=VALUE[;KEY=VALUE...] (case overrides); see docs/validation.md.
Exit status 4 when the errors of the default scheme do not decrease under refinement
(other schemes are reported, not gated).")]
pub struct Args {
    #[command(flatten)]
    pub study: Study,
    /// Output directory (default out/converge-<case>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores), shared by the SPH runs, which go side by side
    /// (one per thread; results do not depend on it)
    #[arg(long)]
    pub threads: Option<usize>,
}

/// What the study runs: the options `roughbed converge` and `roughbed plan
/// converge` share.
#[derive(Debug, clap::Args)]
pub struct Study {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Particle spacings (m), coarsest first.
    #[arg(long, value_delimiter = ',', default_values_t = vec![0.004, 0.002, 0.001])]
    pub spacings: Vec<f64>,
    /// Schemes to compare.
    #[arg(long, value_delimiter = ',', default_values_t = vec!["default".to_string()])]
    pub schemes: Vec<String>,
    /// Start scale of the SPH runs (× the steady 1-D profile).
    #[arg(long, default_value_t = 0.85, allow_negative_numbers = true)]
    pub start_scale: f64,
}

impl Study {
    /// The checked case and schemes (exit 2 on bad input; the SPH
    /// settings are warned about with the plan's reference,
    /// [`super::warned`]).
    pub fn options(&self) -> anyhow::Result<(physics::Case, Vec<Scheme>)> {
        super::check_start_scale(self.start_scale)?;
        let case = self.case.load_for_sph()?;
        if self.spacings.is_empty() || self.spacings.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
            return Err(InputError(
                "--spacings: give positive spacings in m, e.g. 0.004,0.002".into(),
            )
            .into());
        }
        let schemes: Vec<Scheme> = self
            .schemes
            .iter()
            .map(|s| parse_scheme(s))
            .collect::<Result<_, _>>()?;
        for s in &schemes {
            let refs: Vec<&str> = s.overrides.iter().map(String::as_str).collect();
            case.with_overrides(&refs)?;
        }
        Ok((case, schemes))
    }
}

/// Print the error table and exit 4 when a gate failed (also `roughbed collect`).
pub fn report(outcome: &ConvergeOutcome, dir: &Path, v: Verbosity) -> anyhow::Result<()> {
    if v != Verbosity::Quiet {
        println!("{}", outcome.table_markdown());
        println!("report: {}", dir.join("report.md").display());
    }
    super::fail_on(&outcome.reasons(), "convergence check(s) failed")
}

fn parse_scheme(s: &str) -> anyhow::Result<Scheme> {
    match s {
        "default" => Ok(Scheme::default_scheme()),
        "paper" => Ok(Scheme::paper()),
        "paper-c16" => Ok(Scheme::paper_c16()),
        "default-c16" => Ok(Scheme::default_c16()),
        _ => {
            let Some((name, sets)) = s.split_once('=') else {
                return Err(InputError(format!(
                    "--schemes: `{s}` is not `default`, `paper`, `paper-c16`, `default-c16` or NAME=KEY=VALUE[;KEY=VALUE]"
                ))
                .into());
            };
            Ok(Scheme {
                label: name.to_string(),
                overrides: sets.split(';').map(str::to_string).collect(),
            })
        }
    }
}

pub fn run(args: Args, v: Verbosity) -> anyhow::Result<()> {
    super::check_threads(args.threads)?;
    let (case, schemes) = args.study.options()?;
    let dir = out_dir(args.out.as_deref(), "converge", &case)?;
    let t0 = std::time::Instant::now();
    let s = &args.study;
    let planned = verify::studies::converge::plan(&case, &s.spacings, &schemes, s.start_scale)?;
    let (plan, reference) = super::warned(&case, planned, v);
    match super::run_study(&plan, &reference, &dir, args.threads, t0, v)? {
        Outcome::Converge(o) => report(&o, &dir, v),
        _ => unreachable!("a converge plan"),
    }
}
