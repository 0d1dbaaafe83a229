//! The files of an external verification besides the figures: profile.csv
//! ([`profile_csv`]), windows.csv, history.csv, report.md and summary.json.

use std::path::Path;

use physics::Case;
use serde::Serialize;
use verify::error::HarnessError;
use verify::measure::{Reference, RunResult};
use verify::report::Report;

use crate::checks::Findings;

/// One row of the external profile.csv: the columns of `roughbed sph`'s
/// profile.csv that snapshots can give, under the same names.
#[derive(Debug, Default, Serialize)]
struct ProfileRow {
    #[serde(rename = "z_in_m", serialize_with = "physics::table::e9")]
    z: f64,
    #[serde(rename = "z_mean_in_m", serialize_with = "physics::table::e9")]
    z_mean: f64,
    #[serde(rename = "u_in_m_per_s", serialize_with = "physics::table::e9")]
    u: f64,
    #[serde(rename = "w_in_m_per_s", serialize_with = "physics::table::e9")]
    w: f64,
    #[serde(rename = "rho_in_kg_per_m3", serialize_with = "physics::table::e9")]
    rho: f64,
    #[serde(
        rename = "p_in_pa",
        skip_serializing_if = "Option::is_none",
        serialize_with = "physics::table::e9_some"
    )]
    p: Option<f64>,
    #[serde(rename = "tau_reynolds_in_pa", serialize_with = "physics::table::e9")]
    tau_reynolds: f64,
    #[serde(rename = "tau_visc_in_pa", serialize_with = "physics::table::e9")]
    tau_visc: f64,
    #[serde(rename = "u_rms_in_m_per_s", serialize_with = "physics::table::e9")]
    u_rms: f64,
    #[serde(rename = "w_rms_in_m_per_s", serialize_with = "physics::table::e9")]
    w_rms: f64,
    samples: u64,
}

/// profile.csv of an external run (docs/usage.md §3.3).
pub fn profile_csv(p: &sph::BinProfile) -> String {
    let with_p = p.p.iter().any(|x| x.is_finite());
    let rows: Vec<ProfileRow> = (0..p.z.len())
        .map(|k| ProfileRow {
            z: p.z[k],
            z_mean: p.z_mean[k],
            u: p.u[k],
            w: p.w[k],
            rho: p.rho[k],
            p: with_p.then_some(p.p[k]),
            tau_reynolds: p.tau_reynolds[k],
            tau_visc: p.tau_visc[k],
            u_rms: p.u_rms[k],
            w_rms: p.w_rms[k],
            samples: p.samples[k],
        })
        .collect();
    physics::table::to_csv(&rows)
}

fn write(path: &Path, text: &str) -> Result<(), HarnessError> {
    physics::io::atomic_write(path, text.as_bytes()).map_err(|source| HarnessError::Io {
        path: path.display().to_string(),
        source,
    })
}

pub(super) fn write_files(
    dir: &Path,
    case: &Case,
    reference: &Reference,
    run: &RunResult,
    report: &Report,
    findings: &Findings,
) -> Result<(), HarnessError> {
    let out = &run.output;
    write(&dir.join("profile.csv"), &profile_csv(&out.profile))?;
    write(
        &dir.join("windows.csv"),
        &sph::windows_csv(&out.windows, &out.profile.z, out.stats.t),
    )?;
    write(&dir.join("history.csv"), &sph::history_csv(&out.history))?;
    write(&dir.join("report.md"), &report.to_markdown())?;
    let summary = serde_json::json!({
        "case": case.name,
        "passed": report.passed(),
        "failures": report.reasons(),
        "warnings": findings.warnings,
        "source": run.label,
        "average_from": run.average_from,
        "t_end": out.stats.t,
        "snapshots": out.stats.steps,
        "fluid_particles": out.stats.fluid_particles,
        "q_1d": reference.steady.summary.q,
        "q_mean": out.q_mean,
        "metrics": run.metrics,
        "units": verify::studies::summary_units(),
    });
    write(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary).expect("serialisable"),
    )
}
