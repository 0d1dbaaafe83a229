//! Column-model benchmarks (docs/performance.md):
//! * `column/steady_uniform/{200,2000,20000}`: the paper case on N uniform
//!   cells, the whole Newton solve from the solver's own start;
//! * `column/design_default`: the paper case on its default grid;
//! * `column/spinup`: unsteady spin-up from rest to steady (1 % in q);
//! * `column/rating_1000`: a 1000-point rating curve of the paper case,
//!   H = 0.02..0.2 m (`roughbed rating --depths 0.02..0.2 --count 1000`),
//!   points solved in parallel on rayon's global pool.
//!
//! `cargo bench --bench column`; results in docs/performance.md.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use physics::Case;
use std::hint::black_box;

fn steady_uniform(c: &mut Criterion) {
    let mut g = c.benchmark_group("column/steady_uniform");
    for n in [200usize, 2000, 20000] {
        let case = Case::paper()
            .with_overrides(&[&format!("column.cells={n}"), "column.stretching=0"])
            .unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(n), &case, |b, case| {
            b.iter(|| column::solve_steady(black_box(case)).unwrap())
        });
    }
    g.finish();
}

fn design_default(c: &mut Criterion) {
    let case = Case::paper();
    c.bench_function("column/design_default", |b| {
        b.iter(|| column::solve_steady(black_box(&case)).unwrap())
    });
}

fn spinup(c: &mut Criterion) {
    let case = Case::paper();
    let mut g = c.benchmark_group("column");
    g.sample_size(20);
    g.bench_function("spinup", |b| {
        b.iter(|| {
            column::spinup(
                black_box(&case),
                column::Start::Rest,
                column::SpinupOptions::default(),
            )
            .unwrap()
        })
    });
    g.finish();
}

fn rating_1000(c: &mut Criterion) {
    let case = Case::paper();
    let depths = column::rating::depth_points(0.02, 0.2, column::Spacing::Count(1000)).unwrap();
    let mut g = c.benchmark_group("column");
    g.sample_size(20);
    g.bench_function("rating_1000", |b| {
        b.iter(|| column::rating_curve(black_box(&case), black_box(&depths)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, steady_uniform, design_default, spinup, rating_1000);
criterion_main!(benches);
