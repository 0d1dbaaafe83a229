//! Unit tests of the case: parsing, overrides, bounds, choices, derived
//! quantities and the SPH checks.

use super::choice::quoted;
use super::*;

/// SPH-only checks run after parsing and still name where the value was
/// written: the file and line, the --set, or the paper-case default —
/// also after `with_overrides` of other keys.
#[test]
fn sph_checks_name_the_file_line_of_the_key() {
    let text = "name = \"t\"\n[sph]\nparticle_spacing = 0.0041\nlength = 0.2\n";
    let c = Case::from_toml(text, "t.toml", &[]).unwrap();
    let m = c.check_sph().unwrap_err().to_string();
    assert!(m.contains("t.toml:4") && m.contains("0.2009 m"), "{m}");
    let m = c
        .with_overrides(&["flow.slope=0.003"])
        .unwrap()
        .check_sph()
        .unwrap_err()
        .to_string();
    assert!(m.contains("t.toml:4"), "{m}");
    let m = Case::from_toml(
        "name = \"t\"\n[sph]\nparticle_spacing = 0.0041\n",
        "t.toml",
        &[],
    )
    .unwrap()
    .check_sph()
    .unwrap_err()
    .to_string();
    assert!(m.contains("default (paper case)"), "{m}");
    let m = c
        .with_overrides(&["sph.length=0.3"])
        .unwrap()
        .check_sph()
        .unwrap_err()
        .to_string();
    assert!(m.contains("--set sph.length=0.3"), "{m}");
}

fn err(overrides: &[&str]) -> String {
    Case::paper()
        .with_overrides(overrides)
        .unwrap_err()
        .to_string()
}

#[test]
fn paper_case_has_table_2_values() {
    let c = Case::paper();
    assert_eq!(c.flow.depth, 0.05);
    assert_eq!(c.flow.slope, 0.004);
    assert_eq!(c.bed.level, -0.008);
    assert_eq!(c.bed.grain_diameter, 0.024);
    assert_eq!(c.turbulence.zero_reference, -0.0035);
    assert_eq!(c.turbulence.model, TurbulenceModel::MixingLength);
    assert_eq!(c.sph.length, 0.2);
    assert!((c.column_height() - 0.058).abs() < 1e-15);
}

#[test]
fn round_trip_through_toml_is_identity() {
    let c = Case::paper();
    let again = Case::from_toml(&c.to_toml(), "rt", &[]).unwrap();
    assert_eq!(c, again);
    assert_eq!(c.hash(), again.hash());
    let other = c.with_overrides(&["flow.slope=0.003"]).unwrap();
    assert_ne!(c.hash(), other.hash());
}

#[test]
fn overrides_parse_numbers_and_bare_strings() {
    let c = Case::paper()
        .with_overrides(&[
            "flow.depth=0.1",
            "turbulence.model=laminar",
            "column.cells=50",
        ])
        .unwrap();
    assert_eq!(c.flow.depth, 0.1);
    assert_eq!(c.turbulence.model, TurbulenceModel::Laminar);
    assert_eq!(c.column.cells, 50);
}

#[test]
fn negative_depth_names_key_and_range() {
    let m = err(&["flow.depth=-0.05"]);
    assert!(m.contains("flow.depth") && m.contains("--set"), "{m}");
    assert!(m.contains("0 < flow.depth"), "{m}");
}

#[test]
fn unknown_key_suggests_nearest() {
    let m = err(&["flow.dept=0.1"]);
    assert!(m.contains("unknown key `flow.dept`"), "{m}");
    assert!(m.contains("did you mean `flow.depth`"), "{m}");
}

#[test]
fn unknown_key_in_file_names_line() {
    let text = "name = \"x\"\n[flow]\ndepth = 0.05\nslop = 0.001\n";
    let m = Case::from_toml(text, "x.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(m.starts_with("x.toml:4"), "{m}");
    assert!(m.contains("flow.slope"), "{m}");
}

#[test]
fn non_numeric_value_rejected() {
    let m = err(&["flow.depth=abc"]);
    assert!(
        m.contains("flow.depth") && m.contains("expected a number"),
        "{m}"
    );
}

#[test]
fn drag_zone_above_surface_rejected() {
    let m = err(&["bed.roughness_height=0.1"]);
    assert!(
        m.contains("bed.roughness_height") && m.contains("drag zone"),
        "{m}"
    );
}

#[test]
fn zero_reference_above_surface_rejected() {
    let m = err(&["turbulence.zero_reference=0.06"]);
    assert!(
        m.contains("turbulence.zero_reference") && m.contains("< 0.05"),
        "{m}"
    );
}

#[test]
fn bad_choice_lists_allowed() {
    let m = err(&["turbulence.model=kepsilon"]);
    assert!(m.contains("\"mixing-length\", \"sps\", \"laminar\""), "{m}");
}

#[test]
fn length_must_be_whole_number_of_spacings() {
    let c = Case::paper()
        .with_overrides(&["sph.length=0.2003"])
        .unwrap();
    let m = c.check_sph().unwrap_err().to_string();
    assert!(
        m.contains("sph.length") && m.contains("whole number"),
        "{m}"
    );
}

#[test]
fn too_coarse_particles_rejected() {
    let c = Case::paper()
        .with_overrides(&["sph.particle_spacing=0.01"])
        .unwrap();
    let m = c.check_sph().unwrap_err().to_string();
    assert!(m.contains("at least 10 particles"), "{m}");
}

#[test]
fn syntax_error_names_line() {
    let m = Case::from_toml("name = \"x\"\n[flow\n", "bad.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(m.starts_with("bad.toml:2"), "{m}");
}

#[test]
fn bad_override_syntax() {
    assert!(err(&["flow.depth"]).contains("expected KEY=VALUE"));
}

#[test]
fn wall_layers_cover_support() {
    let c = Case::paper();
    let cubic = c
        .with_overrides(&["sph.kernel=cubic", "sph.smoothing_ratio=1.3"])
        .unwrap();
    assert_eq!(cubic.wall_layers(), 3);
    assert_eq!(
        c.with_overrides(&["sph.smoothing_ratio=2.0"])
            .unwrap()
            .wall_layers(),
        4
    );
    assert_eq!(
        c.with_overrides(&["sph.smoothing_ratio=2.4"])
            .unwrap()
            .wall_layers(),
        5
    );
}

/// Every value of every choice key reads back as itself from its name,
/// and the error message lists the names.
#[test]
fn choice_names_round_trip() {
    let c = Case::paper();
    for m in TurbulenceModel::ALL {
        let k = format!("turbulence.model={}", m.name());
        assert_eq!(c.with_overrides(&[&k]).unwrap().turbulence.model, *m);
    }
    for i in Integrator::ALL {
        let k = format!("sph.integrator={}", i.name());
        assert_eq!(c.with_overrides(&[&k]).unwrap().sph.integrator, *i);
    }
    for p in PressureGradient::ALL {
        let k = format!("sph.pressure_gradient={}", p.name());
        assert_eq!(c.with_overrides(&[&k]).unwrap().sph.pressure_gradient, *p);
    }
    assert_eq!(KernelKind::Wendland.name(), "wendland");
    assert_eq!(
        quoted(PressureGradient::ALL),
        "\"paper\", \"difference\", \"hydrostatic-split\""
    );
    let e = c.with_overrides(&["sph.wall=x"]).unwrap_err().to_string();
    assert!(e.contains("\"adami\", \"dbc\""), "{e}");
}

/// The drag-zone options (`sph.drag_spreading`, `sph.keps_wall`): the
/// paper case's defaults, every value by its name, a wrong value refused
/// with the values listed, and the scheme line naming an option only off
/// its default.
#[test]
fn drag_zone_options_parse_and_reject() {
    let c = Case::paper();
    assert_eq!(c.sph.drag_spreading, DragSpreading::Point);
    assert_eq!(c.sph.keps_wall, KepsWall::FirstRow);
    for d in DragSpreading::ALL {
        let k = format!("sph.drag_spreading={}", d.name());
        assert_eq!(c.with_overrides(&[&k]).unwrap().sph.drag_spreading, *d);
    }
    for w in KepsWall::ALL {
        let k = format!("sph.keps_wall={}", w.name());
        assert_eq!(c.with_overrides(&[&k]).unwrap().sph.keps_wall, *w);
    }
    let e = c
        .with_overrides(&["sph.drag_spreading=two-sided"])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("\"point\", \"one-sided\", \"zone-velocity\""),
        "{e}"
    );
    let e = c
        .with_overrides(&["sph.keps_wall=bed"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("\"first-row\", \"wall-cell\""), "{e}");
    let one = c.with_overrides(&["sph.drag_spreading=one-sided"]).unwrap();
    assert!(!c.scheme_summary().contains("drag"));
    assert!(one.scheme_summary().contains("one-sided"));
    assert_ne!(c.hash(), one.hash());
}

/// The named levels of the paper case (cases/kazemi2017.toml:
/// z_b = -8 mm, R_k = 12 mm, H = 50 mm; d_p = 2 mm, h = 2 d_p).
#[test]
fn named_levels_of_the_paper_case() {
    let c = Case::paper()
        .with_overrides(&["sph.particle_spacing=0.002", "sph.smoothing_ratio=2"])
        .unwrap();
    assert_eq!(c.support(), 0.008);
    assert!((c.drag_top() - 0.004).abs() < 1e-15);
    assert_eq!(c.drag().top, c.drag_top());
    assert!((c.surface_band() - 0.042).abs() < 1e-15);
    assert!(c.surface_band() < c.flow.depth && c.drag_top() < c.surface_band());
}

/// Only d_s = 24 mm given: the derived geometry is the paper's Table 2
/// (R_k = 12 mm, z_b = −8 mm, z_m = −3.5 mm), the values read from the
/// paper, not from the rule.
#[test]
fn grain_diameter_alone_gives_the_paper_geometry() {
    let c = Case::from_toml(
        "name = \"g\"\n[bed]\ngrain_diameter = 0.024\n",
        "g.toml",
        &[],
    )
    .unwrap();
    assert!((c.bed.roughness_height - 0.012).abs() < 1e-12);
    assert!((c.bed.level + 0.008).abs() < 1e-12);
    assert!((c.turbulence.zero_reference + 0.0035).abs() < 1e-12);
    for k in GRAIN_DERIVED_KEYS {
        assert!(c.origins.is_derived(k), "{k}");
    }
    assert!(!c.origins.is_derived("bed.grain_diameter"));
}

/// Explicit keys win, in the file or on the command line; z_m follows
/// the explicit bed level; a case without d_s derives nothing.
#[test]
fn explicit_bed_keys_win_over_the_grain_rule() {
    let text = "name = \"g\"\n[flow]\ndepth = 1.5\n[bed]\ngrain_diameter = 0.06\nlevel = -0.03\n";
    let c = Case::from_toml(text, "g.toml", &["bed.roughness_height=0.02"]).unwrap();
    assert_eq!(c.bed.level, -0.03);
    assert_eq!(c.bed.roughness_height, 0.02);
    assert!((c.turbulence.zero_reference - (-0.03 + 0.1875 * 0.06)).abs() < 1e-12);
    assert!(c.origins.is_derived("turbulence.zero_reference"));
    assert!(!c.origins.is_derived("bed.level"));
    let c = Case::from_toml(
        "name = \"g\"\n",
        "g.toml",
        &["bed.grain_diameter=0.06", "flow.depth=1"],
    )
    .unwrap();
    assert!((c.bed.level + 0.02).abs() < 1e-12, "{}", c.bed.level);
    // derived values survive a round trip and later overrides
    let again = c.with_overrides(&["flow.slope=0.001"]).unwrap();
    assert_eq!(again.bed, c.bed);
    assert!(again.origins.is_derived("bed.level"));
    let p = Case::from_toml("name = \"g\"\n[flow]\ndepth = 0.1\n", "g.toml", &[]).unwrap();
    assert_eq!(p.bed, Case::paper().bed);
}

/// A derived value that breaks a rule is reported with its origin.
#[test]
fn derived_geometry_errors_name_the_rule() {
    let m = Case::from_toml("name = \"g\"\n[bed]\ngrain_diameter = 0.6\n", "g.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(m.contains("derived from bed.grain_diameter = 0.6 m"), "{m}");
    assert!(m.contains("bed.roughness_height"), "{m}");
}

#[test]
fn partial_file_takes_paper_defaults() {
    let c = Case::from_toml("name = \"deep\"\n[flow]\ndepth = 0.1\n", "d.toml", &[]).unwrap();
    assert_eq!(c.flow.depth, 0.1);
    assert_eq!(c.flow.slope, 0.004);
}

/// The typed origins render as the text the messages print: file and line,
/// `--set`, derived (naming the value a re-derivation replaced), default,
/// and a quick gate with the origin of its `[verify.quick]` key.
#[test]
fn origins_render_as_their_text() {
    let text = "name = \"g\"\n[bed]\nroughness_height = 0.01\n";
    let c = Case::from_toml(text, "g.toml", &["bed.grain_diameter=0.06"]).unwrap();
    assert_eq!(c.origins.of("name"), "g.toml:1");
    assert_eq!(
        c.origins.of("bed.grain_diameter"),
        "--set bed.grain_diameter=0.06"
    );
    assert!(c.origins.get("bed.grain_diameter").is_set());
    assert_eq!(
        c.origins.of("bed.roughness_height"),
        "derived from bed.grain_diameter = 0.06 m (packed-sphere geometry of the paper case, \
         docs/physics.md §3.1), replacing 0.01 of g.toml:3"
    );
    assert_eq!(
        c.origins.of("bed.level"),
        "derived from bed.grain_diameter = 0.06 m (packed-sphere geometry of the paper case, \
         docs/physics.md §3.1)"
    );
    assert_eq!(c.origins.of("flow.depth"), "default (paper case)");
    assert_eq!(*c.origins.get("flow.depth"), Origin::Default);
    let q = c.with_quick_gates();
    assert_eq!(
        q.origins.of("verify.e_u"),
        "verify.quick.e_u (default (paper case))"
    );
}
