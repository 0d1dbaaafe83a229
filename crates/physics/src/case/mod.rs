//! Case definition: parsing, `--set` overrides and validation.
//!
//! A case file (`cases/*.toml`; every key with its unit in cases/kazemi2017.toml) may give any subset of the keys of
//! the embedded paper case [`PAPER_CASE_TOML`]; the others take the paper
//! values. Unknown keys are errors (with the nearest valid key suggested),
//! every value is type- and range-checked, and consistency between keys is
//! checked (drag zone inside the water column, `z_m` below `H`, at least ten
//! particles over the depth, ...). Every error names where the value came
//! from (file and line, or `--set`), the key, the value and the allowed range.
//!
//! ```
//! let case = physics::Case::paper();
//! assert_eq!(case.flow.depth, 0.05);
//! let deeper = case.with_overrides(&["flow.depth=0.1"]).unwrap();
//! assert_eq!(deeper.flow.depth, 0.1);
//! let err = case.with_overrides(&["flow.depth=-1"]).unwrap_err();
//! assert!(err.to_string().contains("flow.depth"));
//! ```
//!
//! The module in parts (docs/architecture.md):
//!
//! * `schema`: the sections and fields of a case with their units, and where
//!   each value came from ([`KeyOrigins`]);
//! * `origin`: the typed origin of a value ([`Origin`]: file and line,
//!   `--set`, derived from the grain size, default) and its printed text;
//! * `choice`: the choice keys (`turbulence.model`, `sph.kernel`, ...), each
//!   value spelt once, by its variant name;
//! * `parse`: TOML text and `--set` overrides merged over the paper case,
//!   with file:line origins from the parser's spans and "did you mean" hints;
//! * `grain`: the bed geometry derived from `bed.grain_diameter`;
//! * `bounds`: the table of allowed ranges and the consistency checks that
//!   turn the merged TOML into a [`Case`];
//! * `derived`: the named derived quantities (`support`, `surface_band`,
//!   `drag_top`, `wall_layers`, ...), one definition each;
//! * `plausible`: the plausibility table (the range of rivers and flumes)
//!   and its warnings ([`Case::plausibility_warnings`]);
//! * `sph_checks`: the checks only the SPH model needs ([`Case::check_sph`]);
//! * `text`: the case as TOML (with origins), its hash and the one-line scheme
//!   summary of reports.

mod bounds;
mod choice;
mod derived;
mod error;
mod grain;
mod origin;
mod parse;
mod plausible;
mod schema;
mod sph_checks;
mod text;

pub use choice::{
    value_name, DragSpreading, Init, Integrator, KepsWall, KernelCorrection, KernelKind,
    PressureGradient, TurbulenceModel, WallKind,
};
pub use error::CaseError;
pub use grain::GRAIN_DERIVED_KEYS;
pub use origin::{Derivation, Origin};
pub use schema::{
    Bed, Case, ColumnSettings, Flow, Gates, KeyOrigins, SphSettings, Turbulence, VerifySettings,
};

/// The paper case (Kazemi et al., Table 2), compiled into the binary.
pub const PAPER_CASE_TOML: &str = include_str!("../../../../cases/kazemi2017.toml");

/// The bundled cases (`cases/*.toml`) by name, compiled into the binary; the
/// first is the default.
pub const BUNDLED_CASES: &[(&str, &str)] = &[
    ("kazemi2017", PAPER_CASE_TOML),
    ("laminar", include_str!("../../../../cases/laminar.toml")),
    (
        "gravel-reach",
        include_str!("../../../../cases/gravel-reach.toml"),
    ),
    (
        "kazemi2017-keps",
        include_str!("../../../../cases/kazemi2017-keps.toml"),
    ),
];

/// The bundled case called `name`: its name and TOML text, if there is one.
pub fn bundled_case(name: &str) -> Option<(&'static str, &'static str)> {
    BUNDLED_CASES.iter().find(|(n, _)| *n == name).copied()
}

/// The bundled case whose name is nearest to `name` (a typo of it: at most
/// a third of its letters, and at least two, differ), for "did you mean".
pub fn nearest_bundled_case(name: &str) -> Option<&'static str> {
    BUNDLED_CASES
        .iter()
        .map(|(n, _)| (parse::levenshtein(name, n), *n))
        .filter(|(d, n)| *d <= (n.len() / 3).max(2))
        .min()
        .map(|(_, n)| n)
}

/// `x` rounded to 9 significant digits, so that messages print 0.2009, not
/// 0.20090000000000002.
fn tidy(x: f64) -> f64 {
    format!("{x:.8e}").parse().unwrap_or(x)
}

impl Case {
    /// The embedded paper case.
    pub fn paper() -> Case {
        Case::from_toml(PAPER_CASE_TOML, "embedded paper case", &[])
            .expect("the embedded paper case is valid")
    }

    /// The bundled case called `name` ([`BUNDLED_CASES`]) with `--set`
    /// overrides, or `None` when there is no such case. Messages name it
    /// "bundled case NAME".
    pub fn bundled(name: &str, overrides: &[&str]) -> Option<Result<Case, CaseError>> {
        let (name, text) = bundled_case(name)?;
        Some(Case::from_toml(
            text,
            &format!("bundled case {name}"),
            overrides,
        ))
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod hardening_tests;
