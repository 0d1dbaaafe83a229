//! Errors of the verification studies: a study fails (it cannot run or
//! measure) — distinct from a tolerance miss, which is a
//! [`crate::report::Check`] in the report.

use std::path::Path;

use crate::metrics::MetricError;
use plot::PlotError;

/// Harness failure (not a tolerance miss: those are [`crate::report::Check`]s).
#[derive(Debug, thiserror::Error)]
pub enum HarnessError {
    /// Bad case overrides made by the harness.
    #[error(transparent)]
    Case(#[from] physics::CaseError),
    /// The column model failed.
    #[error("1-D column model failed")]
    Column(#[from] column::ColumnError),
    /// The SPH model failed.
    #[error("SPH run `{label}` failed")]
    Sph {
        /// Which run.
        label: String,
        /// Why.
        #[source]
        source: sph::SphError,
    },
    /// A metric could not be computed.
    #[error("cannot compute {what}")]
    Metric {
        /// Which metric.
        what: String,
        /// Why.
        #[source]
        source: MetricError,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The worker pool of [`crate::schedule::run_all`] could not start.
    #[error("cannot start the worker pool: {0}")]
    Pool(String),
    /// A run of a plan was missing from the execution order.
    #[error("run {0} of the plan is missing from the execution order")]
    NotScheduled(usize),
    /// A run panicked (a bug; the other runs still finish).
    #[error("SPH run `{0}` panicked")]
    Panicked(String),
    /// A run was stopped by the stop flag ([`crate::run::stop_flag`],
    /// a signal): its checkpoint is kept and the study continues from it
    /// when started again.
    #[error("SPH run `{0}` interrupted")]
    Interrupted(String),
    /// A study's report was asked for without its runs.
    #[error("the {0} study has no runs to report")]
    NoRuns(&'static str),
    /// Output failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// File.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

pub(crate) fn metric<T>(what: &str, r: Result<T, MetricError>) -> Result<T, HarnessError> {
    r.map_err(|source| HarnessError::Metric {
        what: what.into(),
        source,
    })
}

pub(crate) fn write(path: &Path, text: &str) -> Result<(), HarnessError> {
    physics::io::atomic_write(path, text.as_bytes()).map_err(|source| HarnessError::Io {
        path: path.display().to_string(),
        source,
    })
}
