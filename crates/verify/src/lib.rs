//! Cross-check harness of roughbed: compares the 1-D column model with the
//! 2-D SPH model and with the linear shear law (docs/validation.md §1).
//!
//! * [`harness`] — runs the solvers: [`harness::verify`] (the main job),
//!   [`harness::converge`], [`harness::sweep`], [`harness::cross_check`];
//!
//! The metric, plot and report modules work on plain slices:
//! * [`metrics`] — E_u, E_τ ([`metrics::e_u`], [`metrics::e_tau`]), relative
//!   L2 norms, observed order under refinement, discharge trend (steadiness);
//! * [`plots`] — SVG figures with `plotters`: the generic profile plot
//!   [`plots::profile_svg`], time series, convergence, and the figures (a)–(g)
//!   of the verify report;
//! * [`report`] — the Markdown report ([`report::Report`]) with
//!   tolerance checks ([`report::Check`]) and their one-line failure reasons.

pub mod harness;
pub mod metrics;
pub mod plots;
pub mod report;
