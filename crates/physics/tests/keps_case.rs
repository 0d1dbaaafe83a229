//! `turbulence.model = "k-epsilon"` in the case vocabulary: a column-only
//! closure (docs/physics.md §2.1).

use physics::{Case, TurbulenceModel};

/// Accepted by the case, refused by the SPH checks with the key, the
/// value and the closures SPH supports; a misspelt value lists it.
#[test]
fn k_epsilon_is_column_only() {
    let c = Case::paper()
        .with_overrides(&["turbulence.model=k-epsilon"])
        .unwrap();
    assert_eq!(c.turbulence.model, TurbulenceModel::KEpsilon);
    // z_m is not used by k-ε, so it is not checked against the drag zone
    assert!(c
        .with_overrides(&["turbulence.zero_reference=0.01"])
        .is_ok());
    let m = c.check_sph().unwrap_err().to_string();
    for needle in [
        "turbulence.model",
        "\"k-epsilon\"",
        "1-D column model only",
        "\"mixing-length\", \"sps\" and \"laminar\"",
        "--set turbulence.model=k-epsilon",
    ] {
        assert!(m.contains(needle), "{needle}: {m}");
    }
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
    let m = c.check_sph().unwrap_err().to_string();
    assert!(m.starts_with("k.toml:3"), "{m}");
}
