//! `roughbed sweep`: closure benchmarking (docs/usage.md §1.5).

use std::path::PathBuf;

use verify::plan::Outcome;
use verify::studies::sweep::{self, Parameters, SweepOutcome};

use super::{out_dir, CaseArgs, InputError, Verbosity};

#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  roughbed sweep                          # 1-D: mixing length (z_m, z_m ± 2 mm), SPS C_s = 0.1, 0.15, 0.2, laminar, k-ε
  roughbed sweep --smagorinsky 0.1,0.3 --zero-references=-0.006,-0.001
  roughbed sweep --sph --set sph.particle_spacing=0.004   # also run every closure but k-ε in SPH

Departures (Δq, ...) and E_u 1-D are against the mixing length with the case's z_m (the first
row); with --sph, E_u SPH vs own 1-D verifies each closure against its own 1-D transient.")]
pub struct Args {
    #[command(flatten)]
    pub study: Study,
    /// Output directory (default out/sweep-<case>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the table as JSON.
    #[arg(long)]
    pub json: bool,
    /// Worker threads (default: all cores), shared by the SPH runs, which go side by side
    /// (one per thread; results do not depend on it)
    #[arg(long)]
    pub threads: Option<usize>,
}

/// What the study runs: the options `roughbed sweep` and `roughbed plan
/// sweep` share.
#[derive(Debug, clap::Args)]
pub struct Study {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Smagorinsky constants to try.
    #[arg(long, value_delimiter = ',', default_values_t = vec![0.1, 0.15, 0.2])]
    pub smagorinsky: Vec<f64>,
    /// Mixing-length zero references z_m (m) to try besides the case's
    /// (default: the case's z_m ± 2 mm where valid; none with an empty value).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "Z_M,..."
    )]
    pub zero_references: Option<Vec<String>>,
    /// Also run each closure but k-ε in SPH (slow).
    #[arg(long)]
    pub sph: bool,
    /// Start scale of the SPH runs.
    #[arg(long, default_value_t = 0.85, allow_negative_numbers = true)]
    pub start_scale: f64,
}

impl Study {
    /// The checked case and closure parameters (exit 2 on bad input).
    pub fn options(&self) -> anyhow::Result<(physics::Case, Parameters)> {
        super::check_start_scale(self.start_scale)?;
        let case = self.case.load()?;
        if self
            .smagorinsky
            .iter()
            .any(|c| !(c.is_finite() && *c > 0.0 && *c <= 1.0))
        {
            return Err(
                InputError("--smagorinsky: values must satisfy 0 < C_s <= 1".into()).into(),
            );
        }
        let zero_references = match &self.zero_references {
            None => sweep::default_zero_references(&case),
            Some(list) => {
                let mut out = Vec::new();
                for v in list.iter().filter(|v| !v.trim().is_empty()) {
                    let zm: f64 = v.trim().parse().map_err(|_| {
                        InputError(format!("--zero-references {v}: not a number (m)"))
                    })?;
                    sweep::mixing_length_with(&case, zm)
                        .map_err(|e| InputError(format!("--zero-references {v}: {e}")))?;
                    out.push(zm);
                }
                out
            }
        };
        Ok((
            case,
            Parameters {
                zero_references,
                smagorinsky: self.smagorinsky.clone(),
            },
        ))
    }
}

/// Print the table (as JSON with `json`); the sweep has no gates (also
/// `roughbed collect`).
pub fn report(outcome: &SweepOutcome, json: bool, v: Verbosity) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(&outcome.rows)?);
    } else if v != Verbosity::Quiet {
        println!("{}", outcome.table_markdown());
    }
    Ok(())
}

pub fn run(args: Args, v: Verbosity) -> anyhow::Result<()> {
    super::check_threads(args.threads)?;
    let (case, parameters) = args.study.options()?;
    let dir = out_dir(args.out.as_deref(), "sweep", &case)?;
    let t0 = std::time::Instant::now();
    let s = &args.study;
    let (plan, reference) = sweep::plan(&case, &parameters, s.sph, s.start_scale)?;
    match super::run_study(&plan, &reference, &dir, args.threads, t0, v)? {
        Outcome::Sweep(o) => report(&o, args.json, v),
        _ => unreachable!("a sweep plan"),
    }
}
