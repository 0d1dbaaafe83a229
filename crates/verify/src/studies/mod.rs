//! Studies: each a function from a plan (case, options) to a report value,
//! writing its files into an output directory. Nothing here knows about
//! the command line; progress is reported through a callback.
//!
//! * [`verify`] — the main job: default scheme, paper scheme and SPS
//!   against the 1-D reference and the linear law;
//! * [`converge`] — the refinement study;
//! * [`sweep`] — closure benchmarking.

pub mod converge;
pub mod sweep;
pub mod verify;

use crate::measure::RunMetrics;

/// Table cell of the largest whole-column deviation: "9.8 % (41.2 mm)".
pub(crate) fn largest_deviation(m: &RunMetrics) -> String {
    at_height(
        format!("{:.1} %", 100.0 * m.max_deviation),
        m.max_deviation,
        m.max_deviation_z,
    )
}

/// Table cell of the top bin's signed deviation: "−3.1 % (47.5 mm)".
pub(crate) fn top_bin_deviation(m: &RunMetrics) -> String {
    at_height(
        format!("{:+.1} %", 100.0 * m.surface_deviation),
        m.surface_deviation,
        m.surface_deviation_z,
    )
}

fn at_height(text: String, v: f64, z: f64) -> String {
    if v.is_finite() && z.is_finite() {
        format!("{text} ({:.1} mm)", 1e3 * z)
    } else {
        "n/a".into()
    }
}

/// The `units` entry of every summary.json the studies write: the unit of
/// each dimensional key, wherever it appears (a run's `metrics` and
/// `stats`, a row of `converge` or `sweep`); every other number is
/// dimensionless (relative errors, shares, ratios, trends, counts).
pub fn summary_units() -> serde_json::Value {
    serde_json::json!({
        "relaxation_time": "s",
        "average_from": "s",
        "t_end": "s",
        "t": "s",
        "dt": "s",
        "dp": "m",
        "wall_seconds": "s",
        "seconds_1d": "s",
        "seconds_sph": "s",
        "q": "m^2/s",
        "q_1d": "m^2/s",
        "q_mean": "m^2/s",
        "u_mean": "m/s",
        "u_surface": "m/s",
        "manning": "s/m^(1/3)",
        "parameter": "m (a mixing-length row's z_m) or - (an SPS row's C_s)",
        "pressure_stress_mid": "Pa",
        "model_stress_mid": "Pa",
        "nu_numerical_mid": "m^2/s",
        "nu_t_mid": "m^2/s",
        "particle_steps_per_second": "1/s",
        "max_deviation_z": "m",
        "surface_deviation_z": "m",
    })
}
