//! 1-D column model (placeholder: being built under issue 2).

/// Column solver error.
#[derive(Debug, thiserror::Error)]
pub enum ColumnError {
    #[error("not implemented")]
    NotImplemented,
}
