//! `roughbed rating`: stage–discharge (rating) curve of a case — the steady
//! column at a list or range of depths, or the normal depth for a list of
//! discharges — as a table, CSV and SVG plot (docs/usage.md §1.7).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use column::{ColumnError, PointError, RatingPoint, Spacing};
use physics::Case;
use plot::{ProfilePlot, RefLine, Series};
use serde::Serialize;

use super::{out_dir, write_file, CaseArgs, InputError, Verbosity};

const EXAMPLES: &str = "\
Examples:
  roughbed rating --depths 0.02..0.2                      20 depths (default --count)
  roughbed rating --depths 0.02..0.2 --count 1000         a 1000-point curve
  roughbed rating --depths 0.02..0.2 --step 0.01          every 1 cm
  roughbed rating --depths 0.03,0.05,0.08                 a list of depths
  roughbed rating --discharge 0.005,0.01,0.02,0.05        normal depth for each q
  roughbed rating cases/gravel-reach.toml --depths 0.3..3 --out out/gravel-rating
  roughbed rating --depths 0.02..0.2 --json               points as JSON

Depths are free-surface levels H above the datum (flow.depth), discharges
are per unit width (m^2/s); the slope and the bed come from the case. Every
point is an independent steady solve (run in parallel); a point equals
`roughbed column --depth H` exactly. Writes DIR/rating.csv (columns
depth_in_m,q_in_m2_per_s,U_in_m_per_s,u_star_in_m_per_s,froude,f,
chezy_in_m1_2_per_s,manning_in_s_per_m1_3,u_surface_in_m_per_s; docs/usage.md
§4.1) and DIR/rating.svg (depth on the vertical axis);
DIR defaults to out/rating-<case>.";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
#[command(group(clap::ArgGroup::new("points").required(true).args(["depths", "discharge"])))]
pub struct Args {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Depths H (m): a range LO..HI (divided by --count or --step) or a
    /// comma-separated list.
    #[arg(long, value_name = "LO..HI|H1,H2,...", allow_hyphen_values = true)]
    pub depths: Option<String>,
    /// Number of depths in a range, both ends included.
    #[arg(long, value_name = "N", conflicts_with = "step")]
    pub count: Option<usize>,
    /// Depth increment of a range (m).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// Discharges per unit width (m^2/s), comma-separated: the normal depth
    /// of each.
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    pub discharge: Option<String>,
    /// Output directory for rating.csv and rating.svg (default out/rating-<case>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the points as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Default number of depths in a range without --count or --step.
const DEFAULT_COUNT: usize = 20;

#[derive(Serialize)]
struct Output<'a> {
    case: &'a str,
    slope: f64,
    /// "depths" or "discharges": what was given.
    given: &'static str,
    points: &'a [RatingPoint],
}

pub fn run(args: Args, v: Verbosity) -> anyhow::Result<()> {
    let case = args.case.load()?;
    let start = Instant::now();
    let (points, given) = match (&args.depths, &args.discharge) {
        (Some(spec), None) => {
            let depths = parse_depths(spec, args.count, args.step)?;
            let pts =
                column::rating_curve(&case, &depths).map_err(|e| point_error(e, "--depths"))?;
            (pts, "depths")
        }
        (None, Some(list)) => {
            if args.count.is_some() || args.step.is_some() {
                return Err(InputError(
                    "--count and --step divide a --depths range; they do not apply to \
                     --discharge"
                        .into(),
                )
                .into());
            }
            let qs = parse_list(list, "--discharge", "m^2/s")?;
            let pts = column::rating_for_discharges(&case, &qs)
                .map_err(|e| point_error(e, "--discharge"))?;
            (pts, "discharges")
        }
        _ => {
            return Err(InputError(
                "give either --depths (a range or list of depths) or --discharge (a list of \
                 discharges), not both"
                    .into(),
            )
            .into())
        }
    };
    let elapsed = start.elapsed();
    let dir = out_dir(args.out.as_deref(), "rating", &case)?;
    let csv = dir.join("rating.csv");
    let svg = dir.join("rating.svg");
    if let Some(p) = args.case.input_file() {
        super::refuse_overwriting_inputs(&[csv.clone(), svg.clone()], &[("the case file", p)])
            .context("--out")?;
    }
    write_file(&csv, column::rating::to_csv(&points).as_bytes())?;
    write_plot(&svg, &case, &points, given == "discharges")?;
    if args.json {
        let out = Output {
            case: &case.name,
            slope: case.flow.slope,
            given,
            points: &points,
        };
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else if v != Verbosity::Quiet {
        print!("{}", table(&case, &points, given));
        println!(
            "{} points in {:.1} ms; wrote {} and {}",
            points.len(),
            elapsed.as_secs_f64() * 1e3,
            csv.display(),
            svg.display()
        );
    }
    Ok(())
}

/// A failed point as a CLI error: no solution or a bad value is bad input
/// (exit 2) naming the flag, anything else a numerical failure (exit 3).
pub(crate) fn point_error(e: PointError, flag: &str) -> anyhow::Error {
    match e.error {
        ColumnError::NoRoot { .. } | ColumnError::InvalidArgument { .. } => {
            InputError(format!("{flag}: {e}")).into()
        }
        _ => anyhow::Error::new(e).context(format!("rating curve ({flag})")),
    }
}

/// Numbers of a comma-separated list, each finite and > 0.
pub(crate) fn parse_list(text: &str, flag: &str, unit: &str) -> anyhow::Result<Vec<f64>> {
    let mut out = Vec::new();
    for item in text.split(',') {
        let item = item.trim();
        let x: f64 = item.parse().map_err(|_| {
            InputError(format!(
                "{flag} {text}: `{item}` is not a number; expected a comma-separated list of \
                 values > 0 ({unit})"
            ))
        })?;
        if !(x.is_finite() && x > 0.0) {
            return Err(InputError(format!(
                "{flag} {text}: {item} is out of range: every value must be a finite number > 0 \
                 ({unit})"
            ))
            .into());
        }
        out.push(x);
    }
    Ok(out)
}

/// `LO..HI` with --count / --step, or a list.
fn parse_depths(spec: &str, count: Option<usize>, step: Option<f64>) -> anyhow::Result<Vec<f64>> {
    let Some((lo, hi)) = spec.split_once("..") else {
        if count.is_some() || step.is_some() {
            return Err(InputError(format!(
                "--depths {spec}: --count and --step need a range LO..HI, e.g. --depths 0.02..0.2"
            ))
            .into());
        }
        return parse_list(spec, "--depths", "m");
    };
    let num = |s: &str| -> anyhow::Result<f64> {
        s.trim().parse::<f64>().map_err(|_| {
            InputError(format!(
                "--depths {spec}: `{}` is not a number; expected LO..HI in m, e.g. 0.02..0.2",
                s.trim()
            ))
            .into()
        })
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    let spacing = match step {
        Some(d) => Spacing::Step(d),
        None => Spacing::Count(count.unwrap_or(DEFAULT_COUNT)),
    };
    column::rating::depth_points(lo, hi, spacing).map_err(|e| {
        let flag = match spacing {
            Spacing::Count(_) if count.is_some() => "--count",
            Spacing::Step(_) => "--step",
            _ => "--depths",
        };
        InputError(format!("{flag} (--depths {spec}): {e}")).into()
    })
}

/// The rating table.
fn table(case: &Case, points: &[RatingPoint], given: &str) -> String {
    let mut t = format!(
        "roughbed rating: {} — {}\n  slope S0 = {:e}, bed z_b = {} m, {} from the {given} given\n",
        case.name,
        case.description,
        case.flow.slope,
        case.bed.level,
        if given == "depths" {
            "q"
        } else {
            "normal depths"
        }
    );
    t.push_str(&format!(
        "  {:>10} {:>12} {:>9} {:>9} {:>7} {:>8} {:>8} {:>8} {:>9}\n",
        "H (m)", "q (m^2/s)", "U (m/s)", "u* (m/s)", "Fr", "f", "C", "n", "u_s (m/s)"
    ));
    for p in points {
        t.push_str(&format!(
            "  {:>10.5} {:>12.5e} {:>9.4} {:>9.5} {:>7.4} {:>8.5} {:>8.3} {:>8.5} {:>9.4}\n",
            p.depth, p.q, p.u_mean, p.u_star, p.froude, p.f, p.chezy, p.manning, p.u_surface
        ));
    }
    t
}

/// Reference lines of a stage–discharge plot: the datum, the bed and the
/// drag-zone top.
pub(crate) fn bed_lines(case: &Case) -> Vec<RefLine> {
    let mut v = vec![RefLine::new("bed z_b", case.bed.level)];
    if case.bed.roughness_height > 0.0 && case.bed.drag_coefficient > 0.0 {
        v.push(RefLine::new("drag-zone top", case.drag_top()));
    }
    if case.bed.level < 0.0 {
        v.push(RefLine::new("datum z = 0", 0.0));
    }
    v
}

/// Stage–discharge plot: q on the horizontal, depth on the vertical axis.
fn write_plot(
    path: &Path,
    case: &Case,
    points: &[RatingPoint],
    markers: bool,
) -> anyhow::Result<()> {
    let mut plot = ProfilePlot::new(
        format!("Rating curve — {}, S0 = {}", case.name, case.flow.slope),
        "discharge per unit width q (m²/s)",
        "free-surface level H above the datum (m)",
    );
    let z: Vec<f64> = points.iter().map(|p| p.depth).collect();
    let q: Vec<f64> = points.iter().map(|p| p.q).collect();
    plot.series
        .push(Series::line("1-D column", q.clone(), z.clone()).with_color(1));
    if markers || points.len() <= 30 {
        plot.series
            .push(Series::markers("solved points", q, z).with_color(2));
    }
    plot.ref_lines = bed_lines(case);
    plot.include_zero = true;
    let svg = plot.svg().map_err(|e| anyhow::anyhow!("{e}"))?;
    write_file(path, svg.as_bytes()).with_context(|| "rating plot".to_string())
}
