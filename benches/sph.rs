//! One SPH step of the paper case's scheme (`sph::Solver::step` with the
//! one-evaluation `mean-drift` integrator: cell sort and permute, wall
//! pass, pass A, density update, wall pass, pass B, update, next time step) at d_p = 2 mm (L = 0.2 m, ≈ 2900 fluid
//! and 400 wall particles) and on a 4× longer domain, laminar vs mixing length,
//! 1 vs 2 threads, for the default kernel (Wendland h = 2 d_p with the
//! kernel-gradient correction) and the paper's cubic h = 1.3 d_p; plus the
//! predictor–corrector step and the k-ε closure (its per-particle k and ε
//! transport, docs/sph.md §9) for comparison. Throughput is reported in
//! particle-steps (criterion "elements"); docs/performance.md has the figures.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use physics::Case;

fn solver(
    length: f64,
    model: &str,
    kernel: &str,
    ratio: &str,
    integrator: &str,
    threads: usize,
) -> sph::Solver {
    let correction = if kernel == "wendland" {
        "pressure"
    } else {
        "off"
    };
    let case = Case::paper()
        .with_overrides(&[
            &format!("sph.integrator={integrator}"),
            &format!("sph.kernel_correction={correction}"),
            "sph.particle_spacing=0.002",
            &format!("sph.length={length}"),
            &format!("turbulence.model={model}"),
            &format!("sph.kernel={kernel}"),
            &format!("sph.smoothing_ratio={ratio}"),
            "sph.init=rest",
        ])
        .unwrap();
    let mut s = sph::Solver::new(&case, &|z| 0.4 * ((z + 0.008) / 0.058).clamp(0.0, 1.0));
    s.set_threads(threads);
    for _ in 0..20 {
        s.step(&mut |_| {});
    }
    s
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("sph_step");
    g.sample_size(10);
    g.measurement_time(std::time::Duration::from_secs(3));
    g.warm_up_time(std::time::Duration::from_millis(500));
    let mut cases = Vec::new();
    for (kernel, ratio) in [("wendland", "2.0"), ("cubic", "1.3")] {
        for length in [0.2, 0.8] {
            for model in ["laminar", "mixing-length"] {
                for threads in [1, 2] {
                    cases.push((kernel, ratio, length, model, "mean-drift", threads));
                }
            }
        }
    }
    for threads in [1, 2] {
        cases.push((
            "wendland",
            "2.0",
            0.2,
            "mixing-length",
            "predictor-corrector",
            threads,
        ));
        cases.push(("wendland", "2.0", 0.2, "k-epsilon", "mean-drift", threads));
    }
    for (kernel, ratio, length, model, integrator, threads) in cases {
        let mut s = solver(length, model, kernel, ratio, integrator, threads);
        g.throughput(Throughput::Elements(s.parts.len() as u64));
        let id = format!("{kernel}/L={length}/{model}/{integrator}/{threads}t");
        g.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| s.step(&mut |_| {}))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
