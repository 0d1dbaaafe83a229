//! `roughbed calibrate`: the value of one bed or turbulence key that
//! reproduces a gauged discharge at a gauged depth, or the least-squares
//! value for a CSV of gaugings (docs/usage.md §1.8, method in
//! docs/column.md §5).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use column::{Calibration, Gauging, Key, RatingPoint};
use physics::Case;
use plot::{ProfilePlot, Series};
use serde::Serialize;

use super::column::input_or_numerical;
use super::rating::{bed_lines, point_error};
use super::{out_dir, write_file, CaseArgs, InputError, Verbosity};

const EXAMPLES: &str = "\
Examples:
  roughbed calibrate --key bed.drag_coefficient --discharge 0.02 --depth 0.05
  roughbed calibrate cases/gravel-reach.toml --key bed.drag_coefficient --discharge 3.0 --depth 1.5
  roughbed calibrate cases/gravel-reach.toml --key turbulence.zero_reference --gauged gaugings.csv
  roughbed calibrate --key bed.roughness_height --gauged gaugings.csv --json

Keys: bed.drag_coefficient (searched in [0, 100]), bed.roughness_height (in
[0, 0.999 (H_min - z_b)]), turbulence.zero_reference (in [z_b, z_b + 0.999
(H_min - z_b)]), H_min the lowest gauged depth. The slope and every other key
come from the case. The gaugings file is CSV with a header naming the columns
depth (or H, m) and discharge (or q, m^2/s per unit width); lines starting
with # are comments. Writes DIR/calibration.csv (depth_in_m,
q_measured_in_m2_per_s,q_model_in_m2_per_s,residual_in_m2_per_s,relative;
docs/usage.md §4.1), DIR/calibration.svg (fitted rating curve and the
gaugings) and DIR/calibrated.toml (the case with the fitted value); DIR
defaults to out/calibrate-<case>. Data that no value in the range
reproduces are refused (exit 2) with the range and the nearest achievable q.";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
#[command(group(clap::ArgGroup::new("data").required(true).args(["discharge", "gauged"])))]
pub struct Args {
    #[command(flatten)]
    pub case: CaseArgs,
    /// The key to calibrate: bed.drag_coefficient, bed.roughness_height or
    /// turbulence.zero_reference.
    #[arg(long, value_name = "KEY")]
    pub key: String,
    /// Gauged discharge per unit width Q (m^2/s), with --depth.
    #[arg(
        long,
        value_name = "Q",
        allow_negative_numbers = true,
        requires = "depth"
    )]
    pub discharge: Option<f64>,
    /// Gauged free-surface level H above the datum (m), with --discharge.
    #[arg(
        long,
        value_name = "H",
        allow_negative_numbers = true,
        requires = "discharge"
    )]
    pub depth: Option<f64>,
    /// CSV of gaugings (depth, discharge): least-squares fit.
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["discharge", "depth"])]
    pub gauged: Option<PathBuf>,
    /// Output directory (default out/calibrate-<case>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the result as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Output<'a> {
    case: &'a str,
    #[serde(flatten)]
    calibration: &'a Calibration,
}

pub fn run(args: Args, v: Verbosity) -> anyhow::Result<()> {
    let case = args.case.load()?;
    let key = Key::parse(&args.key).ok_or_else(|| {
        let keys: Vec<&str> = Key::ALL.iter().map(|k| k.name()).collect();
        InputError(format!(
            "--key {}: cannot calibrate this key; allowed: {}",
            args.key,
            keys.join(", ")
        ))
    })?;
    // the zero reference belongs to the mixing length; k-ε does not use it
    // (docs/physics.md §2.1), so q cannot depend on it
    if key == Key::ZeroReference && case.turbulence.model == physics::TurbulenceModel::KEpsilon {
        return Err(InputError(format!(
            "--key {}: not used by turbulence.model = \"k-epsilon\" (it is the zero of the \
             mixing length); with k-epsilon calibrate bed.drag_coefficient or \
             bed.roughness_height",
            key.name()
        ))
        .into());
    }
    let start = Instant::now();
    let (cal, data) = match (&args.gauged, args.discharge, args.depth) {
        (Some(path), None, None) => {
            let data = read_gaugings(path)?;
            let cal = column::calibrate_gauged(&case, key, &data)
                .map_err(|e| input_or_numerical(e, "--gauged"))?;
            (cal, data)
        }
        (None, Some(q), Some(h)) => {
            let cal = column::calibrate_point(&case, key, q, h)
                .map_err(|e| input_or_numerical(e, "--discharge/--depth"))?;
            (cal, vec![Gauging { depth: h, q }])
        }
        _ => {
            return Err(InputError(
                "give --discharge Q and --depth H together, or --gauged FILE.csv".into(),
            )
            .into())
        }
    };
    let elapsed = start.elapsed();
    // the calibrated case, re-validated, at the deepest gauging (inside the
    // range of R_k and z_m for every gauging)
    let deepest = data.iter().map(|g| g.depth).fold(f64::MIN, f64::max);
    let calibrated = case
        .with_overrides(&[
            &format!("{}={}", key.name(), cal.value),
            &format!("flow.depth={deepest}"),
        ])
        .context("calibrated case")?;
    let warnings = fit_warnings(&case, key, &cal, &calibrated);
    super::print_warnings(&warnings, v);
    let dir = out_dir(args.out.as_deref(), "calibrate", &case)?;
    let csv = dir.join("calibration.csv");
    let toml_path = dir.join("calibrated.toml");
    let svg = dir.join("calibration.svg");
    // the case file and the gaugings are never replaced by the outputs
    let mut inputs: Vec<(&str, &Path)> = Vec::new();
    if let Some(p) = args.case.input_file() {
        inputs.push(("the case file", p));
    }
    if let Some(p) = &args.gauged {
        inputs.push(("the gaugings file (--gauged)", p));
    }
    super::refuse_overwriting_inputs(&[csv.clone(), toml_path.clone(), svg.clone()], &inputs)
        .context("--out")?;
    write_file(&csv, points_csv(&cal).as_bytes())?;
    let mut header = format!(
        "# {} = {} fitted by `roughbed calibrate` to {} gauging(s) at slope {} (rms relative \
         misfit {:.3e});\n",
        key.name(),
        cal.value,
        data.len(),
        cal.slope,
        cal.rms_relative,
    );
    if let Some(u) = &cal.uncertainty {
        header.push_str(&format!(
            "# standard error {:.3e}, 95 % interval {:.6e} .. {:.6e}\n",
            u.standard_error, u.interval_95.0, u.interval_95.1
        ));
    }
    for w in &warnings {
        header.push_str(&format!("# warning: {w}\n"));
    }
    let toml = format!(
        "{header}# flow.depth is the deepest gauging.\n{}",
        calibrated.to_toml()
    );
    write_file(&toml_path, toml.as_bytes())?;
    let curve = fitted_curve(&calibrated, &data)?;
    write_plot(&svg, &calibrated, &cal, &curve)?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&Output {
                case: &case.name,
                calibration: &cal,
            })?
        );
    } else if v != Verbosity::Quiet {
        print!("{}", table(&case, key, &cal));
        println!(
            "{} steady solves in {:.1} ms; wrote {}, {} and {}",
            cal.solves,
            elapsed.as_secs_f64() * 1e3,
            csv.display(),
            svg.display(),
            toml_path.display()
        );
    }
    Ok(())
}

/// Gaugings from a CSV file with a header naming `depth` (or `H`) and
/// `discharge` (or `q`); `#` comments and blank lines skipped.
pub fn read_gaugings(path: &Path) -> anyhow::Result<Vec<Gauging>> {
    // a missing input file is bad input (exit 2), as for a case file
    let text = std::fs::read_to_string(path).map_err(|e| {
        InputError(format!(
            "--gauged: cannot read gaugings file {}: {e}",
            path.display()
        ))
    })?;
    parse_gaugings(&text, &path.display().to_string()).map_err(|m| InputError(m).into())
}

fn parse_gaugings(text: &str, origin: &str) -> Result<Vec<Gauging>, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((hline, header)) = lines.next() else {
        return Err(format!(
            "{origin}: no gaugings; expected a header `depth,discharge` and one line per \
             gauging"
        ));
    };
    let names: Vec<String> = header
        .split(',')
        .map(|s| s.trim().to_ascii_lowercase())
        .collect();
    let find = |alts: &[&str]| names.iter().position(|n| alts.contains(&n.as_str()));
    let (Some(ih), Some(iq)) = (find(&["depth", "h"]), find(&["discharge", "q"])) else {
        return Err(format!(
            "{origin}:{hline}: header `{header}` must name the columns `depth` (or `H`, m) and \
             `discharge` (or `q`, m^2/s per unit width)"
        ));
    };
    let mut out = Vec::new();
    for (n, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |i: usize, name: &str, unit: &str| -> Result<f64, String> {
            let cell = cells.get(i).copied().unwrap_or("");
            match cell.parse::<f64>() {
                Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
                Ok(_) => Err(format!(
                    "{origin}:{n}: {name} = {cell}: out of range: must be a finite number > 0 \
                     ({unit})"
                )),
                Err(_) => Err(format!(
                    "{origin}:{n}: {name} = `{cell}`: expected a number ({unit})"
                )),
            }
        };
        out.push(Gauging {
            depth: get(ih, "depth", "m")?,
            q: get(iq, "discharge", "m^2/s")?,
        });
    }
    if out.is_empty() {
        return Err(format!(
            "{origin}: a header but no gaugings; add one line `depth,discharge` per gauging"
        ));
    }
    Ok(out)
}

/// One row of calibration.csv ([`physics::table`]).
#[derive(Debug, Default, Serialize)]
struct PointCsvRow {
    /// gauged H (m)
    #[serde(rename = "depth_in_m", serialize_with = "physics::table::e9")]
    depth: f64,
    /// gauged q (m²/s)
    #[serde(
        rename = "q_measured_in_m2_per_s",
        serialize_with = "physics::table::e9"
    )]
    q_measured: f64,
    /// model q at the calibrated value (m²/s)
    #[serde(rename = "q_model_in_m2_per_s", serialize_with = "physics::table::e9")]
    q_model: f64,
    /// q_model − q_measured (m²/s)
    #[serde(rename = "residual_in_m2_per_s", serialize_with = "physics::table::e9")]
    residual: f64,
    /// q_model / q_measured − 1 (-)
    #[serde(serialize_with = "physics::table::e9")]
    relative: f64,
}

fn points_csv(cal: &Calibration) -> String {
    let rows: Vec<PointCsvRow> = cal
        .points
        .iter()
        .map(|p| PointCsvRow {
            depth: p.depth,
            q_measured: p.q_measured,
            q_model: p.q_model,
            residual: p.residual,
            relative: p.relative,
        })
        .collect();
    physics::table::to_csv(&rows)
}

fn table(case: &Case, key: Key, cal: &Calibration) -> String {
    let mut t = format!(
        "roughbed calibrate: {} — {}\n  {} = {:.6e} {}   (searched {:.6e} .. {:.6e}; was {}; \
         slope S0 = {:e})\n",
        case.name,
        case.description,
        key.name(),
        cal.value,
        key.unit(),
        cal.range.0,
        cal.range.1,
        key.get(case),
        cal.slope
    );
    t.push_str(&format!(
        "  {:>10} {:>13} {:>13} {:>13} {:>9}\n",
        "H (m)", "q gauged", "q model", "residual", "relative"
    ));
    for p in &cal.points {
        t.push_str(&format!(
            "  {:>10.5} {:>13.6e} {:>13.6e} {:>13.4e} {:>+9.4}\n",
            p.depth, p.q_measured, p.q_model, p.residual, p.relative
        ));
    }
    t.push_str(&format!(
        "  rms relative misfit sqrt(mean ln(q_model/q)^2) = {:.4e}\n",
        cal.rms_relative
    ));
    if let Some(u) = &cal.uncertainty {
        t.push_str(&format!(
            "  standard error {:.4e} {}, 95 % interval {:.6e} .. {:.6e}; {} outlying \
             gauging(s) (residual beyond {} robust sigma = {:.3e})\n",
            u.standard_error,
            key.unit(),
            u.interval_95.0,
            u.interval_95.1,
            u.outliers.len(),
            column::calibrate::OUTLIER_SIGMAS,
            u.robust_sigma
        ));
    }
    t
}

/// rms relative misfit above which the fitted model does not describe the
/// gaugings (the gaugings of `cases/gravel-reach-gaugings.csv` fit to 2.7 %).
const POOR_FIT: f64 = 0.2;

/// Manning n of the fitted bed outside this multiple of Strickler's
/// d_s^(1/6)/21.1 is implausible for a bed of that grain size (the paper's
/// spheres and the gravel example give 0.9-1.0 x Strickler).
const STRICKLER_RANGE: (f64, f64) = (0.5, 2.5);

/// Warnings about a fit (docs/usage.md §1.8): outlying gaugings, a poor
/// fit, a fitted bed that no bed of the case's grain size has.
fn fit_warnings(case: &Case, key: Key, cal: &Calibration, calibrated: &Case) -> Vec<String> {
    let mut w = Vec::new();
    if let Some(u) = &cal.uncertainty {
        for &i in &u.outliers {
            let p = &cal.points[i];
            w.push(format!(
                "gauging {} (H = {} m, q = {} m^2/s) is an outlier: residual \
                 q_model/q - 1 = {:+.1} %, more than {} robust standard deviations ({:.3e} in \
                 ln q) from the others; check it (a misread level or discharge?) and refit \
                 without it",
                i + 1,
                p.depth,
                p.q_measured,
                100.0 * p.relative,
                column::calibrate::OUTLIER_SIGMAS,
                u.robust_sigma
            ));
        }
    }
    if cal.points.len() >= 2 && cal.rms_relative > POOR_FIT {
        w.push(format!(
            "rms relative misfit {:.1} % > {:.0} %: one value of {} does not describe these \
             gaugings; the fitted value and calibrated.toml are not to be trusted",
            100.0 * cal.rms_relative,
            100.0 * POOR_FIT,
            key.name()
        ));
    }
    if calibrated.turbulence.model != physics::TurbulenceModel::Laminar {
        if let Ok(st) = column::solve_steady(calibrated) {
            let n = st.summary.manning;
            let ds = calibrated.bed.grain_diameter;
            let strickler = ds.powf(1.0 / 6.0) / 21.1;
            let r = n / strickler;
            if !(STRICKLER_RANGE.0..=STRICKLER_RANGE.1).contains(&r) {
                w.push(format!(
                    "the fitted bed gives Manning n = {n:.4} at H = {} m, {r:.2} x Strickler's \
                     d_s^(1/6)/21.1 = {strickler:.4} for bed.grain_diameter = {ds} m (plausible \
                     {} to {} x): implausible for a bed of that grain size; check the gaugings, \
                     the slope and bed.grain_diameter",
                    calibrated.flow.depth, STRICKLER_RANGE.0, STRICKLER_RANGE.1
                ));
            }
        }
    }
    // the fitted value against the rest of the bed (docs/physics.md §3.2)
    let before = case.plausibility_warnings();
    w.extend(
        calibrated
            .plausibility_warnings()
            .into_iter()
            .filter(|x| !before.contains(x)),
    );
    w
}

/// The calibrated rating curve over the gauged depths (and 20 % beyond),
/// 60 points.
fn fitted_curve(case: &Case, data: &[Gauging]) -> anyhow::Result<Vec<RatingPoint>> {
    let lo = data.iter().map(|g| g.depth).fold(f64::MAX, f64::min);
    let hi = data.iter().map(|g| g.depth).fold(f64::MIN, f64::max);
    let (floor, _) = column::rating::depth_limits(case);
    let span = (hi - lo).max(0.2 * hi);
    let a = (lo - 0.2 * span).max(floor * 1.0001 + 1e-9).max(1e-9);
    let b = hi + 0.2 * span;
    let depths = column::rating::depth_points(a, b, column::Spacing::Count(60))
        .map_err(|e| input_or_numerical(e, "fitted curve"))?;
    column::rating_curve(case, &depths).map_err(|e| point_error(e, "fitted curve"))
}

fn write_plot(
    path: &Path,
    case: &Case,
    cal: &Calibration,
    curve: &[RatingPoint],
) -> anyhow::Result<()> {
    let mut plot = ProfilePlot::new(
        format!(
            "Calibrated rating curve — {}, {} = {:.4}",
            case.name, cal.key, cal.value
        ),
        "discharge per unit width q (m²/s)",
        "free-surface level H above the datum (m)",
    );
    plot.series.push(
        Series::line(
            format!("1-D column, {} = {:.4}", cal.key, cal.value),
            curve.iter().map(|p| p.q).collect(),
            curve.iter().map(|p| p.depth).collect(),
        )
        .with_color(1),
    );
    plot.series.push(
        Series::markers(
            "gauged",
            cal.points.iter().map(|p| p.q_measured).collect(),
            cal.points.iter().map(|p| p.depth).collect(),
        )
        .with_color(2),
    );
    plot.ref_lines = bed_lines(case);
    plot.include_zero = true;
    let svg = plot.svg().map_err(|e| anyhow::anyhow!("{e}"))?;
    write_file(path, svg.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaugings_parse_with_header_aliases_and_comments() {
        let g = parse_gaugings("# site A\nq, H\n0.5, 0.3\n\n1.2,0.6\n", "g.csv").unwrap();
        assert_eq!(
            g,
            vec![
                Gauging { depth: 0.3, q: 0.5 },
                Gauging { depth: 0.6, q: 1.2 }
            ]
        );
        let m = parse_gaugings("depth,flow\n0.3,0.5\n", "g.csv").unwrap_err();
        assert!(m.starts_with("g.csv:1:") && m.contains("discharge"), "{m}");
        let m = parse_gaugings("depth,discharge\n0.3,-1\n", "g.csv").unwrap_err();
        assert!(
            m.starts_with("g.csv:2:") && m.contains("out of range"),
            "{m}"
        );
        let m = parse_gaugings("depth,discharge\n0.3,x\n", "g.csv").unwrap_err();
        assert!(m.contains("expected a number"), "{m}");
        assert!(parse_gaugings("depth,discharge\n", "g.csv").is_err());
    }
}
