//! What the CLI tells the user: `column -q` prints the result and no SPH
//! warning, a misspelt bundled case gets a did-you-mean, a refused depth
//! names where the blamed key came from, and help and the README are
//! current.

use std::path::Path;

use crate::util::{read, rejects, run, stderr, stdout, stdout_json};

/// Without it, `column -q` prints nothing at all, not even the result, and
/// every field-scale `column` call warns about an SPH sound speed that has
/// nothing to do with a 1-D design.
#[test]
fn column_quiet_prints_the_result_and_no_sph_warning() {
    let o = run(&["column", "-q", "gravel-reach"]);
    assert!(o.status.success() && o.stderr.is_empty(), "{}", stderr(&o));
    let q = stdout_json(&["column", "--json", "gravel-reach"])["q"]
        .as_f64()
        .unwrap();
    assert_eq!(stdout(&o), format!("q = {q:.6e} m^2/s\n"));
    let o = run(&["column", "-q", "--discharge", "3", "gravel-reach"]);
    assert!(stdout(&o).starts_with("H = "), "{}", stdout(&o));
    // a field-scale flow (u_max 2.7 m/s) under a 10 m/s sound speed: no SPH warning
    let o = run(&["column", "gravel-reach", "--set", "sph.sound_speed=10"]);
    assert!(o.status.success());
    assert!(!stderr(&o).contains("sound_speed"), "{}", stderr(&o));
}

/// Without it, a misspelt bundled case name (`column gravel-reech`) gets
/// only "no such file", and the user does not learn the case exists.
#[test]
fn a_misspelt_bundled_case_gets_did_you_mean() {
    rejects(
        &["column", "gravel-reech"],
        &[
            "gravel-reech",
            "did you mean the bundled case `gravel-reach`?",
        ],
    );
    rejects(
        &["column", "no-such-case.toml"],
        &["no such file", "the bundled cases are kazemi2017"],
    );
}

/// Without it, a depth that puts the surface inside a derived drag zone is
/// blamed on `bed.roughness_height` "at" a line of a generated text that the
/// user's file does not have, so the user hunts for a key they never wrote.
#[test]
fn a_refused_depth_names_where_the_blamed_key_came_from() {
    let err = rejects(
        &["column", "gravel-reach", "--depth", "0.005"],
        &[
            "bed.roughness_height",
            "derived from bed.grain_diameter = 0.06 m",
        ],
    );
    assert!(!err.contains("case `gravel-reach`:"), "{err}");
}

/// Without it, `roughbed help verify` lists figures (a)-(g) while the report
/// has eight, (a)-(h), and the README gives one timing of `verify --quick`
/// without the CPU it was measured on, which a user on another CPU cannot
/// compare with.
#[test]
fn help_and_readme_claims_are_current() {
    let o = run(&["help", "verify"]);
    assert!(stdout(&o).contains("figures (a)-(h)"), "{}", stdout(&o));
    let readme = read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"));
    let i = readme
        .find("`roughbed verify --quick` on the paper case")
        .expect("results");
    let para = &readme[i..i + 600];
    assert!(
        para.contains("AMD EPYC") && para.contains("Intel"),
        "{para}"
    );
}
