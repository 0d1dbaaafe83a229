//! Errors of the column solver.

/// Why a column solve, spin-up or inverse problem failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ColumnError {
    /// Newton's method did not reach the residual tolerance.
    #[error(
        "Newton did not converge: scaled residual {residual:.3e} after {iterations} iterations \
         ({hint})"
    )]
    NotConverged {
        /// Iterations done.
        iterations: usize,
        /// Scaled residual norm reached (-).
        residual: f64,
        /// What to try.
        hint: String,
    },
    /// The Newton matrix could not be factorised.
    #[error("singular Newton matrix at iteration {iteration} (zero pivot in row {pivot})")]
    Singular {
        /// Newton iteration (0-based).
        iteration: usize,
        /// Row of the zero pivot.
        pivot: usize,
    },
    /// A residual or solution value became NaN or infinite.
    #[error("non-finite value in {what} at iteration {iteration}")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Newton iteration or time step.
        iteration: usize,
    },
    /// The root finder found no sign change in its bracket.
    #[error("no {what} in [{lo:.6e}, {hi:.6e}]: {detail}", lo = bracket.0, hi = bracket.1)]
    NoRoot {
        /// The unknown sought ("normal depth", "slope").
        what: &'static str,
        /// The widest bracket searched.
        bracket: (f64, f64),
        /// Values at the bracket ends and what they mean.
        detail: String,
    },
    /// An argument outside its allowed range.
    #[error("`{name}` = {value}: {allowed}")]
    InvalidArgument {
        /// Argument name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// Allowed range.
        allowed: String,
    },
    /// The spin-up did not reach the steady state in the allowed time.
    #[error(
        "spin-up not steady after t = {t:.4} s: discharge {q:.6e} m^2/s vs steady {q_steady:.6e} \
         m^2/s (relative tolerance {tolerance}); raise the time limit"
    )]
    NotSteady {
        /// Time reached (s).
        t: f64,
        /// Discharge at that time (m²/s).
        q: f64,
        /// Steady discharge (m²/s).
        q_steady: f64,
        /// Relative tolerance (-).
        tolerance: f64,
    },
}
