//! 2-D SPH solver (placeholder: being built under issue 3).

/// SPH solver error.
#[derive(Debug, thiserror::Error)]
pub enum SphError {
    #[error("not implemented")]
    NotImplemented,
}
