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
