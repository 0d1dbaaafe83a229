//! The bed geometry derived from the grain size (docs/physics.md §3.1).

use toml::{Table, Value};

use super::schema::Origins;
use super::tidy;

/// Origin prefix of a key derived from the grain size.
pub(super) const DERIVED: &str = "derived from bed.grain_diameter";

/// The keys the grain-size rule (docs/physics.md §3.1) can fill in.
pub const GRAIN_DERIVED_KEYS: [&str; 3] = [
    "bed.roughness_height",
    "bed.level",
    "turbulence.zero_reference",
];

/// Bed geometry from the grain size (docs/physics.md §3.1): when the case
/// file or a `--set` gives `bed.grain_diameter` = d_s but not some of the
/// keys below, those take the packed-sphere geometry of the paper case
/// (Table 2 and Fig 3 of Kazemi et al., d_s = 24 mm), scaled with d_s:
///
/// * `bed.roughness_height` R_k = d_s/2 (paper §2: the interfacial sub-layer
///   is half a grain);
/// * `bed.level` z_b = −d_s/3 (bed d_s/2 below the crests, datum z = 0 d_s/6
///   below the crests: paper z_b = −8 mm with the datum 4 mm below the crests);
/// * `turbulence.zero_reference` z_m = z_b + 0.1875 d_s (paper: 4.5 mm above
///   the bed level for 24 mm spheres), from the resolved z_b.
///
/// Explicit keys win. A non-numeric or non-positive d_s derives nothing (the
/// validation then names it).
pub(super) fn derive_bed_from_grain(merged: &mut Table, origins: &mut Origins) {
    if !origins.contains_key("bed.grain_diameter") {
        return;
    }
    let ds = match merged["bed"].get("grain_diameter") {
        Some(Value::Float(f)) => *f,
        Some(Value::Integer(i)) => *i as f64,
        _ => return,
    };
    if !(ds.is_finite() && ds > 0.0) {
        return;
    }
    let origin = format!(
        "{DERIVED} = {ds} m (packed-sphere geometry of the paper case, docs/physics.md §3.1)"
    );
    fn set(merged: &mut Table, origins: &mut Origins, full: &str, v: f64, origin: &str) {
        if origins.contains_key(full) {
            return;
        }
        let (section, key) = full.split_once('.').expect("section.key");
        merged[section]
            .as_table_mut()
            .expect("sections are tables (checked on merge)")
            .insert(key.into(), Value::Float(tidy(v)));
        origins.insert(full.into(), origin.into());
    }
    set(merged, origins, "bed.roughness_height", 0.5 * ds, &origin);
    set(merged, origins, "bed.level", -ds / 3.0, &origin);
    let zb = match merged["bed"].get("level") {
        Some(Value::Float(f)) => *f,
        Some(Value::Integer(i)) => *i as f64,
        _ => return,
    };
    set(
        merged,
        origins,
        "turbulence.zero_reference",
        zb + 0.1875 * ds,
        &origin,
    );
}
