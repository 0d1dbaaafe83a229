//! Fuzzing both solvers: random valid and mutated cases go to the
//! column model (`column::solve_steady`, the inverse problems) and to very
//! short SPH runs (`sph::run`, a few dozen steps, with checkpoint and VTK
//! output). Every input must give either a result with no NaN in anything
//! returned or written, or an `Err` with a clear message — never a panic and
//! never a hang (each SPH run has a watchdog on the stop flag). Each test
//! prints `<name>: N inputs tried, 0 failures`.
//!
//! The parser alone is fuzzed in `crates/physics/tests/fuzz_case.rs`; random
//! *valid* column cases are in `crates/column/tests/properties.rs`. Here the
//! cases are mutations of the bundled cases over every numeric key of the
//! solvers, including the ends of the allowed ranges and invalid values.
//! Seeded (proptest's deterministic ChaCha RNG), no failure persistence.
//! Here the harness the two fuzzers share; `column_solver` and
//! `sph_solver` hold each fuzzer with its key table and output checks.

use std::cell::Cell;

use physics::Case;
use proptest::prelude::*;

mod column_solver;
mod sph_solver;

thread_local! {
    /// Inputs tried by the fuzz test running on this thread.
    static TRIED: Cell<usize> = const { Cell::new(0) };
}

/// Run `cases` random inputs through `body` and print how many were tried.
fn fuzz<S: Strategy>(name: &str, cases: u32, strategy: S, body: impl Fn(S::Value))
where
    S::Value: std::fmt::Debug,
{
    let config = ProptestConfig {
        cases,
        failure_persistence: None,
        // a failing input is reported as found: shrinking SPH runs is slow
        max_shrink_iters: 0,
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
            TRIED.with(|t| t.set(t.get() + 1));
            body(v);
            Ok(())
        })
        .unwrap();
    let n = TRIED.with(Cell::get) - before;
    println!("{name}: {n} inputs tried, 0 failures");
}

/// The two bundled base cases the fuzzers vary.
fn bases() -> [Case; 2] {
    ["kazemi2017", "laminar"].map(|n| Case::bundled(n, &[]).unwrap().unwrap())
}

/// An error message must say something, and not an unexplained NaN.
fn clear(m: &str) {
    assert!(!m.trim().is_empty(), "empty error message");
    assert!(
        !m.contains("NaN") && !m.contains("nan "),
        "unclear message: {m}"
    );
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}
