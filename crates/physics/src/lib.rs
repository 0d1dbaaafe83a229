//! Physics shared by the roughbed column and SPH solvers.
//!
//! * [`case`]: the case definition (`cases/*.toml`), its parser, `--set`
//!   overrides and validation. Entry point: [`Case::from_toml`] or
//!   [`Case::paper`] for the embedded paper case.
//! * [`closures`]: mixing length (Nezu–Rodi), SPS-Smagorinsky, laminar,
//!   standard k-ε (constants, wall functions, surface and drag sources); the
//!   bed-drag law and the linear shear law. Both solvers call these functions,
//!   so the two models cannot drift apart.
//! * [`io`]: atomic file writes used by every output path.
//! * [`numeric`]: the least-squares line and the FNV-1a hash, defined once.
//! * [`table`]: the CSV output layer (row structs, one header convention).
//!
//! Units are SI throughout (m, s, kg, Pa); the unit of every field is in its
//! doc comment.

pub mod case;
pub mod closures;
pub mod io;
pub mod json;
pub mod numeric;
pub mod table;

pub use case::{
    bundled_case, nearest_bundled_case, Case, CaseError, DragSpreading, Init, Integrator, KepsWall,
    KernelCorrection, KernelKind, Origin, PressureGradient, TurbulenceModel, WallKind,
    BUNDLED_CASES, GRAIN_DERIVED_KEYS, PAPER_CASE_TOML,
};
pub use closures::{Closure, Drag, KEpsilon};
