//! Fuzzing the case parser: random and mutated TOML texts and `--set`
//! overrides must give either a valid case or a clear error — never a panic,
//! never a case with a non-finite or out-of-range value.

use physics::{Case, CaseError, PAPER_CASE_TOML};
use proptest::prelude::*;
use std::cell::Cell;

thread_local! {
    /// Inputs tried by the fuzz test running on this thread.
    static TRIED: Cell<usize> = const { Cell::new(0) };
}

/// Invariants every accepted case must satisfy.
fn check_valid(c: &Case) {
    let nums = [
        c.flow.depth,
        c.flow.slope,
        c.flow.viscosity,
        c.flow.density,
        c.flow.gravity,
        c.bed.level,
        c.bed.grain_diameter,
        c.bed.drag_coefficient,
        c.bed.roughness_height,
        c.turbulence.kappa,
        c.turbulence.zero_reference,
        c.sph.particle_spacing,
        c.sph.sound_speed,
        c.sph.length,
        c.sph.t_end,
    ];
    assert!(
        nums.iter().all(|v| v.is_finite()),
        "non-finite value in {c:?}"
    );
    assert!(c.flow.depth > 0.0 && c.bed.level < c.flow.depth);
    assert!(c.drag_top() < c.flow.depth);
    assert!(c.turbulence.zero_reference >= c.bed.level);
    assert!(c.turbulence.zero_reference < c.flow.depth);
    if c.check_sph().is_ok() {
        assert!(c.column_height() / c.sph.particle_spacing >= 10.0 - 1e-9);
    }
    assert!(c.sph.average_from < c.sph.t_end);
    assert!(c.shear_velocity().is_finite());
}

fn check(result: Result<Case, CaseError>) {
    TRIED.with(|t| t.set(t.get() + 1));
    match result {
        Ok(c) => check_valid(&c),
        Err(e) => {
            let m = e.to_string();
            assert!(!m.is_empty());
            assert!(
                !m.contains("NaN") || m.contains('`'),
                "unclear message: {m}"
            );
        }
    }
}

const KEYS: &[&str] = &[
    "flow.depth",
    "flow.slope",
    "flow.viscosity",
    "bed.level",
    "bed.roughness_height",
    "bed.grain_diameter",
    "turbulence.model",
    "turbulence.zero_reference",
    "turbulence.kappa",
    "column.cells",
    "column.stretching",
    "sph.particle_spacing",
    "sph.length",
    "sph.kernel",
    "sph.t_end",
    "sph.average_from",
    "name",
    "flow",
    "nosuch.key",
    "flow.depth.x",
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:e}")),
        (-1.0f64..1.0).prop_map(|v| v.to_string()),
        any::<i64>().prop_map(|v| v.to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("\"laminar\"".to_string()),
        Just("sps".to_string()),
        Just("[1, 2]".to_string()),
        Just("{ a = 1 }".to_string()),
        "[a-z=.\"]{0,8}",
    ]
}

/// Run `cases` random inputs through `body` and print how many were tried.
fn fuzz<S: Strategy>(name: &str, cases: u32, strategy: S, body: impl Fn(S::Value))
where
    S::Value: std::fmt::Debug,
{
    let config = ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    let mut runner = proptest::test_runner::TestRunner::new_with_rng(
        config,
        proptest::test_runner::TestRng::deterministic_rng(
            proptest::test_runner::RngAlgorithm::ChaCha,
        ),
    );
    let before = TRIED.with(Cell::get);
    runner
        .run(&strategy, |v| {
            body(v);
            Ok(())
        })
        .unwrap();
    let n = TRIED.with(Cell::get) - before;
    println!("{name}: {n} inputs tried, 0 failures");
}

#[test]
fn overrides_never_panic() {
    let sets = prop::collection::vec((prop::sample::select(KEYS), value()), 0..4);
    fuzz("case fuzz (--set overrides)", 3000, sets, |sets| {
        let texts: Vec<String> = sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let refs: Vec<&str> = texts.iter().map(String::as_str).collect();
        check(Case::from_toml(PAPER_CASE_TOML, "fuzz", &refs));
    });
}

#[test]
fn mutated_text_never_panics() {
    let s = (0usize..PAPER_CASE_TOML.len(), 0usize..12, "[ -~\n]{0,6}");
    fuzz(
        "case fuzz (mutated paper case)",
        3000,
        s,
        |(pos, len, insert)| {
            let mut text = PAPER_CASE_TOML.to_string();
            let start = (0..=pos)
                .rev()
                .find(|&i| text.is_char_boundary(i))
                .unwrap_or(0);
            let mut end = (start + len).min(text.len());
            while !text.is_char_boundary(end) {
                end -= 1;
            }
            text.replace_range(start..end, &insert);
            check(Case::from_toml(&text, "fuzz.toml", &[]));
        },
    );
}

#[test]
fn random_text_never_panics() {
    fuzz(
        "case fuzz (random text)",
        3000,
        "[\\[\\]a-z_=. 0-9\"\n#-]{0,200}",
        |text| {
            check(Case::from_toml(&text, "fuzz.toml", &[]));
        },
    );
}
