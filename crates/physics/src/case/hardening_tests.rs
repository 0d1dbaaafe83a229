//! Unit tests of the case messages: lines of dotted keys and inline
//! tables, hints across sections, the `z_m` rule, empty files.

use super::*;

fn file_err(text: &str) -> String {
    Case::from_toml(text, "c.toml", &[])
        .unwrap_err()
        .to_string()
}

#[test]
fn dotted_keys_and_inline_tables_have_lines() {
    let m = file_err("name = \"x\"\n\nflow.depth = -0.1\n");
    assert!(m.starts_with("c.toml:3:"), "{m}");
    let m = file_err("name = \"x\"\nflow = { slope = 0.001, dept = 0.1 }\n");
    assert!(
        m.starts_with("c.toml:2:") && m.contains("flow.depth"),
        "{m}"
    );
    let m = file_err("name = \"x\"\n[bed]\nlevel = -0.01\n[flow]\n\n  depth   =  -1\n");
    assert!(m.starts_with("c.toml:6:"), "{m}");
}

#[test]
fn did_you_mean_searches_every_section() {
    let m = file_err("[flow]\ngrain_diameter = 0.03\n");
    assert!(m.contains("did you mean `bed.grain_diameter`"), "{m}");
    let m = file_err("depth = 0.3\n");
    assert!(m.contains("did you mean `flow.depth`"), "{m}");
    let m = file_err("[flow]\nslpoe = 0.3\n");
    assert!(m.contains("did you mean `flow.slope`"), "{m}");
}

#[test]
fn zero_reference_at_or_above_drag_zone_top_refused() {
    let paper = Case::paper();
    for zm in ["0.006", "0.004"] {
        let m = paper
            .with_overrides(&[&format!("turbulence.zero_reference={zm}")])
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("turbulence.zero_reference") && m.contains("-0.008 <= z_m < 0.004 m"),
            "{m}"
        );
    }
    assert!(paper
        .with_overrides(&["turbulence.zero_reference=-0.001"])
        .is_ok());
    // not a mixing-length case: z_m is not used
    assert!(paper
        .with_overrides(&["turbulence.zero_reference=0.006", "turbulence.model=sps"])
        .is_ok());
}

#[test]
fn empty_file_refused_and_name_from_stem() {
    let dir = std::env::temp_dir().join(format!("roughbed-case-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let empty = dir.join("empty.toml");
    std::fs::write(&empty, "# nothing\n\n").unwrap();
    let m = Case::from_file(&empty, &[]).unwrap_err().to_string();
    assert!(m.contains("sets no keys"), "{m}");
    let p = dir.join("my reach.toml");
    std::fs::write(&p, "[flow]\ndepth = 0.1\n").unwrap();
    let c = Case::from_file(&p, &[]).unwrap();
    assert_eq!(c.name, "my_reach");
    assert!(c.description.contains("my reach.toml"), "{}", c.description);
    std::fs::remove_dir_all(&dir).unwrap();
}
