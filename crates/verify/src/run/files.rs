//! The files of one run, written in one place: profile.csv, planeflux.csv
//! and history.csv for every run; summary.json, a study run's
//! ([`write_study_run`]: label, metrics, window, case) or a standalone
//! run's ([`write_standalone_run`]: steadiness, shares, settings, with
//! windows.csv and the ParaView collection `vtk/particles.pvd`).

use std::path::Path;

use physics::Case;
use serde::Serialize;

use super::Run;
use crate::error::{write, HarnessError};
use crate::measure::{nu_numerical_mid, pressure_share_mid, RunMetrics};

/// Directory of the VTK snapshots inside a run's directory.
pub const VTK_DIR: &str = "vtk";

/// The files a standalone run writes into its directory (besides `vtk/`).
pub const STANDALONE_FILES: [&str; 6] = [
    sph::checkpoint::FILE,
    "profile.csv",
    "planeflux.csv",
    "history.csv",
    "windows.csv",
    "summary.json",
];

/// Steadiness is judged over a window of at least
/// [`column::min_steadiness_window`] (half the relaxation time of the flow)
/// and at least this many samples (docs/usage.md §2.1).
pub const MIN_WINDOW_SAMPLES: usize = 10;

/// The averaging window actually run (s) and its samples: the span of the
/// history rows at or after `sph.average_from`.
pub fn averaged_window(case: &Case, history: &[sph::HistoryRow]) -> (f64, usize) {
    let t: Vec<f64> = history
        .iter()
        .filter(|h| h.t >= case.sph.average_from)
        .map(|h| h.t)
        .collect();
    let window = match (t.first(), t.last()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    (window, t.len())
}

/// The CSV files every run writes.
fn write_csvs(dir: &Path, output: &sph::RunOutput) -> Result<(), HarnessError> {
    write(&dir.join("profile.csv"), &output.profile.to_csv())?;
    write(&dir.join("planeflux.csv"), &output.plane_flux.to_csv())?;
    write(&dir.join("history.csv"), &sph::history_csv(&output.history))
}

/// The files of a study run: the CSVs and summary.json with its label,
/// metrics, statistics, window and case.
pub fn write_study_run(
    dir: &Path,
    run: &Run,
    metrics: &RunMetrics,
    output: &sph::RunOutput,
) -> Result<(), HarnessError> {
    write_csvs(dir, output)?;
    let summary = serde_json::json!({
        "label": run.label,
        "metrics": metrics,
        "stats": output.stats,
        "trend": output.trend,
        "steady": output.steady,
        "q_mean": output.q_mean,
        "start_scale": run.start.scale(),
        "average_from": run.window.average_from,
        "t_end": run.window.t_end,
        "case": run.case,
        "units": crate::studies::summary_units(),
    });
    write(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary).expect("serialisable"),
    )
}

/// The files of a standalone run: the CSVs, windows.csv (⟨u⟩ per bin per
/// time window), `vtk/particles.pvd` when the directory holds snapshots,
/// and summary.json ([`Standalone`]).
pub fn write_standalone_run(
    dir: &Path,
    summary: &Standalone,
    output: &sph::RunOutput,
    vtk_every: Option<f64>,
) -> Result<(), HarnessError> {
    write_csvs(dir, output)?;
    write(
        &dir.join("windows.csv"),
        &sph::windows_csv(&output.windows, &output.profile.z, output.stats.t),
    )?;
    let vtk = dir.join(VTK_DIR);
    if vtk.is_dir() {
        write_pvd(&vtk, vtk_every)?;
    }
    write(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(summary).expect("serialisable"),
    )
}

/// summary.json of a standalone run, and what `roughbed sph` prints.
#[derive(Debug, Clone, Serialize)]
pub struct Standalone {
    /// Case name.
    pub case: String,
    /// Case hash (hex).
    pub case_hash: String,
    /// End time asked for (s).
    pub t_end: f64,
    /// Stopped before `t_end`.
    pub interrupted: bool,
    /// `null` when not judged (see `steadiness`).
    pub steady: Option<bool>,
    /// "steady", "not steady", "not judged" or "nothing averaged".
    pub steadiness: &'static str,
    /// Length of the averaging window actually run (s).
    pub averaging_window: f64,
    /// Shortest window over which steadiness is judged (s).
    pub min_steadiness_window: Option<f64>,
    /// Relative discharge trend over the averaging window (-).
    pub trend: f64,
    /// m^2/s
    pub q_mean: f64,
    /// m^2/s
    pub q_1d: Option<f64>,
    /// Run statistics.
    pub stats: sph::RunStats,
    /// Share of the plane-flux total carried by pressure pairs over the
    /// mid-depth band (docs/validation.md §1, [`pressure_share_mid`]).
    pub pressure_share_mid_depth: f64,
    /// m^2/s, mean over the same band ([`nu_numerical_mid`]).
    pub nu_numerical_mid_depth: f64,
    /// Units of the dimensional entries above.
    pub units: Units,
    /// The case's SPH settings.
    pub scheme: physics::case::SphSettings,
    /// The case's closure.
    pub turbulence: physics::case::Turbulence,
    /// History rows in the averaging window (not in summary.json).
    #[serde(skip)]
    pub samples: usize,
}

impl Standalone {
    /// The summary of `output`, a run of `case` to `t_end`, with the
    /// case's steady 1-D state `steady` if known: steadiness is judged
    /// only over a window of at least its [`column::min_steadiness_window`]
    /// and [`MIN_WINDOW_SAMPLES`] samples (docs/usage.md §2.1).
    pub fn of(
        case: &Case,
        steady: Option<&column::Steady>,
        t_end: f64,
        output: &sph::RunOutput,
    ) -> Standalone {
        let (window, samples) = averaged_window(case, &output.history);
        let min_window = steady
            .map(|s| column::min_steadiness_window(case, &s.summary))
            .filter(|t| t.is_finite());
        let averaged = samples >= 3 && output.q_mean.is_finite();
        let judged = averaged
            && output.trend.is_finite()
            && samples >= MIN_WINDOW_SAMPLES
            && min_window.is_some_and(|m| window >= m);
        let steadiness = match (averaged, judged) {
            (false, _) => "nothing averaged",
            (true, false) => "not judged",
            (true, true) if output.steady => "steady",
            (true, true) => "not steady",
        };
        // the mid-depth band means of docs/validation.md §1, the same
        // numbers a study reports
        let pf = &output.plane_flux;
        let (share, nu_num) = if averaged {
            (
                pressure_share_mid(case, pf).unwrap_or(f64::NAN),
                nu_numerical_mid(case, pf),
            )
        } else {
            (f64::NAN, f64::NAN)
        };
        Standalone {
            case: case.name.clone(),
            case_hash: format!("{:016x}", case.hash()),
            t_end,
            interrupted: output.interrupted,
            steady: judged.then_some(output.steady),
            steadiness,
            averaging_window: window,
            min_steadiness_window: min_window,
            trend: output.trend,
            q_mean: output.q_mean,
            q_1d: steady.map(|s| s.summary.q),
            stats: output.stats.clone(),
            pressure_share_mid_depth: share,
            nu_numerical_mid_depth: nu_num,
            units: UNITS,
            scheme: case.sph.clone(),
            turbulence: case.turbulence.clone(),
            samples,
        }
    }

    /// At least 3 samples were averaged.
    pub fn averaged(&self) -> bool {
        self.steadiness != "nothing averaged"
    }
}

/// The unit of every dimensional entry of a standalone summary.json (the
/// others are dimensionless: trend, share, counts); `stats` mirrors the
/// `stats` entry.
#[derive(Debug, Clone, Serialize)]
pub struct Units {
    t_end: &'static str,
    averaging_window: &'static str,
    min_steadiness_window: &'static str,
    q_mean: &'static str,
    q_1d: &'static str,
    nu_numerical_mid_depth: &'static str,
    stats: StatsUnits,
}

#[derive(Debug, Clone, Serialize)]
struct StatsUnits {
    wall_seconds: &'static str,
    particle_steps_per_second: &'static str,
    dt: &'static str,
    t: &'static str,
}

const UNITS: Units = Units {
    t_end: "s",
    averaging_window: "s",
    min_steadiness_window: "s",
    q_mean: "m^2/s",
    q_1d: "m^2/s",
    nu_numerical_mid_depth: "m^2/s",
    stats: StatsUnits {
        wall_seconds: "s",
        particle_steps_per_second: "1/s",
        dt: "s",
        t: "s",
    },
};

/// Whether `name` is one of the snapshot files a run writes into `vtk/`.
pub fn is_vtk_output(name: &str) -> bool {
    name == "particles.pvd"
        || (name.starts_with("particles_") && (name.ends_with(".vtp") || name.ends_with(".vtk")))
}

/// The line of `particles.pvd` that records the interval of the series.
const PVD_EVERY: &str = "<!-- roughbed sph vtk_every = ";

/// The interval of the snapshot series recorded in `dir/particles.pvd`.
pub fn recorded_interval(dir: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("particles.pvd")).ok()?;
    text.lines()
        .find_map(|l| l.trim().strip_prefix(PVD_EVERY))
        .and_then(|l| l.strip_suffix(" s -->"))
        .and_then(|l| l.parse::<f64>().ok())
        .filter(|e| e.is_finite() && *e > 0.0)
}

/// `vtk/particles.pvd`: a ParaView collection of every snapshot in `dir`
/// with its physical time (read from the snapshot's title line), so that
/// ParaView's time axis is in seconds, also across resumed runs; and the
/// interval of the series (this run's, else the one recorded before), for
/// the next resume.
fn write_pvd(dir: &Path, every: Option<f64>) -> Result<(), HarnessError> {
    let mut snaps: Vec<(f64, String)> = Vec::new();
    let entries = std::fs::read_dir(dir).map_err(|source| HarnessError::Io {
        path: dir.display().to_string(),
        source,
    })?;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        // .vtp snapshots, and legacy .vtk ones
        if name == "particles.pvd" || !is_vtk_output(&name) {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(e.path()) else {
            continue;
        };
        // the time is on the second line: "roughbed sph t = T s", as an XML
        // comment in .vtp files
        let t = text
            .lines()
            .nth(1)
            .map(|l| l.trim_start_matches("<!-- ").trim_end_matches(" -->"))
            .and_then(|l| l.strip_prefix("roughbed sph t = "))
            .and_then(|l| l.trim_end_matches(" s").trim().parse::<f64>().ok());
        if let Some(t) = t {
            snaps.push((t, name));
        }
    }
    snaps.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    let mut x = String::from("<?xml version=\"1.0\"?>\n");
    if let Some(e) = every.or_else(|| recorded_interval(dir)) {
        x.push_str(&format!("{PVD_EVERY}{e} s -->\n"));
    }
    x.push_str("<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n");
    for (t, name) in &snaps {
        x.push_str(&format!(
            "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{name}\"/>\n"
        ));
    }
    x.push_str("  </Collection>\n</VTKFile>\n");
    write(&dir.join("particles.pvd"), &x)
}
