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
        "pressure_stress_mid": "Pa",
        "model_stress_mid": "Pa",
        "nu_numerical_mid": "m^2/s",
        "nu_t_mid": "m^2/s",
        "particle_steps_per_second": "1/s",
    })
}
