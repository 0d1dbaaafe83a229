//! `turbulence.model = "k-epsilon"` in the case vocabulary: a closure of
//! both models (docs/physics.md §2.1, docs/sph.md §9).

use physics::{Case, TurbulenceModel};

/// Accepted by the case and by the SPH checks, from `--set` and from a
/// case file; a misspelt value lists it.
#[test]
fn k_epsilon_is_a_closure_of_both_models() {
    let c = Case::paper()
        .with_overrides(&["turbulence.model=k-epsilon"])
        .unwrap();
    assert_eq!(c.turbulence.model, TurbulenceModel::KEpsilon);
    // z_m is not used by k-ε, so it is not checked against the drag zone
    assert!(c
        .with_overrides(&["turbulence.zero_reference=0.01"])
        .is_ok());
    c.check_sph().unwrap();
    let m = Case::paper()
        .with_overrides(&["turbulence.model=k-eps"])
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("\"k-epsilon\"") && m.contains("turbulence.model"),
        "{m}"
    );
    // a case file too
    let c = Case::from_toml(
        "name = \"k\"\n[turbulence]\nmodel = \"k-epsilon\"\n",
        "k.toml",
        &[],
    )
    .unwrap();
    assert_eq!(c.turbulence.model, TurbulenceModel::KEpsilon);
    c.check_sph().unwrap();
}
