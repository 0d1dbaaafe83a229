//! Steps per second and stage timings: `--example steprate -- dp kernel ratio closure threads steps`.
fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let dp = &a[0];
    let case = physics::Case::paper()
        .with_overrides(&[
            &format!("sph.particle_spacing={dp}"),
            &format!("sph.kernel={}", a[1]),
            &format!("sph.smoothing_ratio={}", a[2]),
            &format!("turbulence.model={}", a[3]),
            "sph.init=rest",
        ])
        .unwrap();
    let threads: usize = a[4].parse().unwrap();
    let steps: usize = a[5].parse().unwrap();
    let mut s = sph::Solver::new(&case, &|z| 0.3 * (z + 0.008).max(0.0) / 0.058);
    s.pool = Some(std::sync::Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap(),
    ));
    for _ in 0..20 {
        s.step(&mut |_| {});
    }
    s.timings = Default::default();
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        s.step(&mut |_| {});
    }
    let w = t0.elapsed().as_secs_f64();
    let n = s.parts.len();
    println!(
        "n = {n}  {:.3} ms/step  {:.2} M particle-steps/s  {:?}",
        1e3 * w / steps as f64,
        (n * steps) as f64 / w / 1e6,
        s.timings
    );
}
