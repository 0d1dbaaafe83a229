//! A still water layer stays still: after ≥ 1 s the averaged pressure is
//! within 2 % of ρ0 g (H − z) away from the surface, velocities stay small
//! and no particle penetrates the bed.

use physics::Case;

fn still(kernel: &str, ratio: &str, wall: &str, correction: &str) -> Case {
    Case::paper()
        .with_overrides(&[
            &format!("sph.kernel_correction={correction}"),
            "sph.particle_spacing=0.004",
            &format!("sph.kernel={kernel}"),
            &format!("sph.smoothing_ratio={ratio}"),
            &format!("sph.wall={wall}"),
            "flow.slope=1e-9",
            "turbulence.model=laminar",
            "bed.drag_coefficient=0",
            "sph.init=rest",
            "sph.t_end=1.0",
            "sph.average_from=0.5",
            "sph.sample_every=0.01",
        ])
        .unwrap()
}

fn check(case: &Case, u_limit: f64) {
    let out = sph::run(case, &sph::RunOptions::default(), &mut |_| {}).unwrap();
    assert!(out.stats.t >= 1.0);
    let h = case.smoothing_length();
    let prof = &out.profile;
    let mut worst: f64 = 0.0;
    for k in 0..prof.z.len() {
        // compare where the samples are (rows need not sit at bin centres)
        let z = prof.z_mean[k];
        if prof.samples[k] == 0 || z > case.flow.depth - 4.0 * h {
            continue;
        }
        let want = case.flow.density * case.flow.gravity * (case.flow.depth - z);
        let err = (prof.p[k] - want).abs() / want;
        worst = worst.max(err);
        assert!(
            err < 0.02,
            "z = {z}: P = {} vs {want} ({:.2} %)",
            prof.p[k],
            100.0 * err
        );
    }
    // the start-up transient (the lattice is not the discrete SPH
    // equilibrium at the truncated surface) rings at c0 and is damped by
    // δ-SPH; after it the layer is still
    let late = |t0: f64| {
        out.history
            .iter()
            .filter(|r| r.t >= t0)
            .map(|r| r.u_max)
            .fold(0.0, f64::max)
    };
    let umax = late(0.5);
    assert!(
        umax < u_limit,
        "max |u| after 0.5 s = {umax} (peak {})",
        late(0.0)
    );
    let zmin = out
        .profile
        .z_mean
        .iter()
        .copied()
        .filter(|z| z.is_finite())
        .fold(f64::MAX, f64::min);
    assert!(zmin > case.bed.level, "penetration: lowest bin mean {zmin}");
    eprintln!(
        "{}: worst pressure error {:.3} %, max|u| {umax:.2e} m/s",
        case.sph.kernel as u8,
        100.0 * worst
    );
}

#[test]
fn still_layer_wendland_adami() {
    // the default scheme (kernel-gradient-corrected pressure term)
    check(&still("wendland", "2.0", "adami", "pressure"), 0.005);
}

#[test]
fn still_layer_cubic_adami() {
    // the cubic spline with h = 1.3 d_p lets the resting lattice rearrange
    // slowly (max |u| ≈ 0.04 m/s after 1 s, Ma ≈ 0.0025); the pressure
    // stays hydrostatic. This is the paper's plain scheme: with the kernel
    // correction the 21-neighbour cubic layer does not stay still (max |u|
    // 0.15 m/s after 0.5 s, measured), so the CLI warns against that pair.
    check(&still("cubic", "1.3", "adami", "off"), 0.06);
}
