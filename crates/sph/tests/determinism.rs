//! Results are bit-identical for 1 and 2 threads, for every closure the
//! SPH model runs and every integrator.

use std::sync::Arc;

use physics::Case;

fn state(threads: usize, case: &Case) -> sph::particles::Particles {
    state_after(threads, case, 300)
}

fn state_after(threads: usize, case: &Case, steps: usize) -> sph::particles::Particles {
    let mut s = sph::Solver::new(case, &|z| 0.3 * (z + 0.008).max(0.0) / 0.058);
    s.pool = Some(Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap(),
    ));
    for _ in 0..steps {
        s.step(&mut |_| {});
    }
    s.parts
}

#[test]
fn one_and_two_threads_bitwise_equal() {
    for (model, integrator) in ["mixing-length", "sps", "k-epsilon"]
        .into_iter()
        .flat_map(|m| physics::Integrator::ALL.iter().map(move |i| (m, i.name())))
    {
        let case = Case::paper()
            .with_overrides(&[
                "sph.particle_spacing=0.004",
                &format!("turbulence.model={model}"),
                &format!("sph.integrator={integrator}"),
                "sph.shifting=2",
                "sph.init=rest",
            ])
            .unwrap();
        let a = state(1, &case);
        let b = state(2, &case);
        assert_eq!(a.x.len(), b.x.len());
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.x), bits(&b.x), "{model}, {integrator}: x differs");
        assert_eq!(bits(&a.z), bits(&b.z));
        assert_eq!(bits(&a.u), bits(&b.u));
        assert_eq!(bits(&a.w), bits(&b.w));
        assert_eq!(bits(&a.rho), bits(&b.rho));
        assert_eq!(bits(&a.k), bits(&b.k), "{model}, {integrator}: k differs");
        assert_eq!(bits(&a.eps), bits(&b.eps));
        assert_eq!(a.k.is_empty(), model != "k-epsilon");
        assert_eq!(a.id, b.id);
    }
}

/// Pass B's stripes are balanced by an estimate of the work from the
/// particle arrangement (`forces::stripes`), never by the thread count: the
/// paper's 2 mm case gives the same bits on 1, 2 and 3 threads.
#[test]
fn balanced_stripes_bitwise_equal_at_2mm() {
    let case = Case::paper()
        .with_overrides(&["sph.particle_spacing=0.002", "sph.init=rest"])
        .unwrap();
    let a = state_after(1, &case, 40);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for threads in [2, 3] {
        let b = state_after(threads, &case, 40);
        assert_eq!(bits(&a.x), bits(&b.x), "{threads} threads: x differs");
        assert_eq!(bits(&a.z), bits(&b.z));
        assert_eq!(bits(&a.u), bits(&b.u));
        assert_eq!(bits(&a.w), bits(&b.w));
        assert_eq!(bits(&a.rho), bits(&b.rho));
        assert_eq!(a.id, b.id);
    }
}
