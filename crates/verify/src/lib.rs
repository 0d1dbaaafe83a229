//! Verification of roughbed: compares the 2-D SPH model with the 1-D column
//! model and with the linear shear law (docs/validation.md §1). Plain parts,
//! in the order one study uses them (docs/architecture.md):
//!
//! * [`run`] — one SPH run ([`run::Run`]: case, label, start, averaging
//!   window, output directory) and the one path every run takes
//!   ([`run::Run::execute`]: the start rule, `sph::run`, the run's files,
//!   the measurement);
//! * [`schemes`] — the scheme presets and the `--quick` size;
//! * [`schedule`] — the pool: several runs side by side
//!   ([`schedule::run_all`]);
//! * [`measure`] — the metrics of one run ([`measure::measure`]), each
//!   defined once, with the 1-D reference ([`measure::Reference`]);
//! * [`targets`] — the one table of gates and targets;
//! * [`studies`] — [`studies::verify`], [`studies::converge`],
//!   [`studies::sweep`]: each a function from a plan to a report value;
//! * [`report`] — the Markdown report ([`report::Report`]) with tolerance
//!   checks ([`report::Check`]) and their one-line failure reasons;
//! * [`figures`] — the verification figures: which curves go into which
//!   figure, drawn with the `plot` crate (the plot kinds, the chart layer
//!   and the number format, shared with the CLI);
//! * [`metrics`] — the metric formulas on plain slices: E_u, E_τ
//!   ([`metrics::e_u`], [`metrics::e_tau`]), relative L2 norms, shares,
//!   observed order under refinement;
//! * [`error`] — why a study failed (a tolerance miss is not an error).

pub mod error;
pub mod figures;
pub mod measure;
pub mod metrics;
pub mod plan;
pub mod report;
pub mod run;
pub mod schedule;
pub mod schemes;
pub mod studies;
pub mod targets;

pub use error::HarnessError;
