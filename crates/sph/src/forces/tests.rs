use super::pass_b::stripe_len;
use super::*;
use crate::kernel::{CubicSpline, WendlandC2};
use approx::assert_relative_eq;
use physics::{DragSpreading, KernelCorrection};
use rand::{Rng, SeedableRng};

/// The paper case at 4 mm with the fluid particles displaced randomly by
/// up to `jitter` (m), sorted into cell order, and its grid.
fn perturbed(jitter: f64, seed: u64) -> (physics::Case, Particles, Grid) {
    let case = physics::Case::paper()
        .with_overrides(&["sph.particle_spacing=0.004", "flow.slope=1e-9"])
        .unwrap();
    let (pt, grid) = jittered(&case, &|z| 0.3 * z, jitter, seed);
    (case, pt, grid)
}

/// The lattice of `case` with velocity u0(z), its fluid particles displaced
/// randomly by up to `jitter` (m) and their densities by up to 1 kg/m³,
/// sorted into cell order, and its grid.
fn jittered(
    case: &physics::Case,
    u0: &dyn Fn(f64) -> f64,
    jitter: f64,
    seed: u64,
) -> (Particles, Grid) {
    let (mut pt, _) = crate::particles::Particles::lattice(case, u0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for i in 0..pt.len() {
        if pt.kind[i] == Kind::Fluid {
            pt.x[i] = (pt.x[i] + rng.gen_range(-jitter..jitter)).rem_euclid(0.2);
            pt.z[i] += rng.gen_range(-jitter..jitter);
            pt.rho[i] += rng.gen_range(-1.0..1.0);
        }
    }
    let mut grid = Grid::new(0.2, -0.03, 0.11, case.support());
    grid.build(&pt.x, &pt.z);
    let order = grid.sorted.clone();
    pt.permute(&order, &mut Vec::new());
    grid.build(&pt.x, &pt.z);
    assert!(grid.is_identity());
    (pt, grid)
}

/// On a perturbed particle set the difference form gives zero force for
/// a uniform pressure, the hydrostatic split zero net force for a
/// hydrostatic one, while the paper form does not.
#[test]
fn pressure_schemes_blind_to_background() {
    let (case, pt, grid) = perturbed(0.0005, 7);
    let prm0 = Params::of(&case);
    let k = WendlandC2::new(prm0.h);
    let max_mid = |pressure_gradient: PressureGradient, uniform: bool| {
        let prm = Params {
            pressure_gradient,
            ..prm0
        };
        let mut f = Fields::default();
        prepare(&pt, &mut f);
        pass_wall(k, &prm, &grid, &pt, &mut f);
        for a in 0..pt.len() {
            let p = if uniform {
                500.0
            } else {
                prm.rho0 * prm.g * (prm.depth - pt.z[a])
            };
            let pk = if pressure_gradient == PressureGradient::HydrostaticSplit {
                p - prm.rho0 * prm.g * (prm.depth - pt.z[a])
            } else {
                p
            };
            f.p[a] = p;
            f.pk[a] = pk;
            f.rho[a] = prm.rho0;
            f.inv_rho[a] = 1.0 / prm.rho0;
            f.pr[a] = pk / (prm.rho0 * prm.rho0);
            f.u[a] = 0.0;
            f.w[a] = 0.0;
        }
        let mut m: f64 = 0.0;
        for a in 0..pt.len() {
            if pt.kind[a] != Kind::Fluid || pt.z[a] > 0.02 || pt.z[a] < 0.0 {
                continue;
            }
            let (mut fx, mut fz) = (0.0, 0.0);
            grid.for_each_neighbour(a, &pt.x, &pt.z, |b, dx, dz, r| {
                let pf = pair_force(&prm, &f, a, b, dx, dz, r * r, k.f(r));
                fx += pf.pressure[0];
                fz += pf.pressure[1];
            });
            m = m.max(fx.abs()).max(fz.abs());
        }
        m
    };
    assert!(max_mid(PressureGradient::Difference, true) < 1e-9);
    assert!(max_mid(PressureGradient::HydrostaticSplit, false) < 1e-9);
    assert!(max_mid(PressureGradient::Paper, true) > 1e-2);
}

/// The Bonet–Lok corrected gradient reproduces a linear field's
/// gradient exactly on a perturbed particle set; the plain one does not;
/// and pass A's accumulated matrix equals a plain neighbour loop's.
#[test]
fn kernel_correction_exact_for_linear_field() {
    let (case, pt, grid) = perturbed(0.0008, 11);
    let prm = Params {
        kernel_correction: KernelCorrection::Pressure,
        ..Params::of(&case)
    };
    let k = WendlandC2::new(prm.h);
    let f = evaluate(k, &prm, &grid, &pt, false);
    let (mut worst_c, mut worst_plain): (f64, f64) = (0.0, 0.0);
    let (mut deep, mut whole) = (0, 0);
    for a in 0..pt.len() {
        if pt.kind[a] != Kind::Fluid || pt.z[a] > 0.02 {
            continue;
        }
        deep += 1;
        let [mxx, mxz, mzz] = f.a[a].moment;
        let l = correction_matrix(k, &grid, &pt, &f, a);
        for (lc, fl) in l.iter().zip(&f.l) {
            assert_relative_eq!(*lc, fl[a], max_relative = 1e-12, epsilon = 1e-12);
        }
        // exact where the correction is whole (not faded, det M ≥ 0.9)
        if mxx * mzz - mxz * mxz < KGC_FADE_TO {
            continue;
        }
        whole += 1;
        let (mut gx, mut gz) = (0.0, 0.0);
        grid.for_each_neighbour(a, &pt.x, &pt.z, |b, dx, dz, r| {
            let dphi = -(3.0 * dx + 5.0 * dz); // φ = 3x + 5z, φ_b − φ_a
            let fv = k.f(r) * f.vol[b];
            gx += dphi * dx * fv;
            gz += dphi * dz * fv;
        });
        worst_plain = worst_plain.max((gx - 3.0).abs()).max((gz - 5.0).abs());
        let (cx, cz) = (l[0] * gx + l[1] * gz, l[1] * gx + l[2] * gz);
        worst_c = worst_c.max((cx - 3.0).abs()).max((cz - 5.0).abs());
    }
    eprintln!("{whole} of {deep} deep particles with the whole correction");
    assert!(
        whole * 10 >= deep * 9,
        "only {whole} of {deep} deep particles have det M ≥ {KGC_FADE_TO}"
    );
    assert!(worst_c < 1e-9, "corrected gradient error {worst_c}");
    assert!(
        worst_plain > 1e-2,
        "plain gradient unexpectedly exact: {worst_plain}"
    );
}

/// Pass B's stripes cut 0..n into at most n / stripe_len(n) non-empty
/// ranges in order, of about equal estimated work (here: the largest
/// within 15 % of the mean in particles that pass B does not skip).
#[test]
fn stripes_partition_the_particles() {
    let (_, pt, grid) = perturbed(0.0008, 3);
    let mut f = Fields::default();
    prepare(&pt, &mut f);
    let n = pt.len();
    let reach = f.lowest_fluid - grid.support();
    let (mut work, mut bounds) = (Vec::new(), Vec::new());
    stripes(&grid, &f, n, reach, &mut work, &mut bounds);
    assert_eq!(bounds[0], 0);
    assert_eq!(*bounds.last().unwrap(), n);
    assert!(bounds.windows(2).all(|b| b[0] < b[1]), "{bounds:?}");
    let s = bounds.len() - 1;
    assert!(s <= n.div_ceil(stripe_len(n)) && s >= 4, "{s} stripes");
    let active = |r: &[usize]| {
        (r[0]..r[1])
            .filter(|&i| f.fluid[i] != 0.0 || f.z[i] >= reach)
            .count()
    };
    let per: Vec<usize> = bounds.windows(2).map(active).collect();
    let mean = per.iter().sum::<usize>() as f64 / s as f64;
    // the top stripe holds the free surface (few candidates): more particles
    for (k, &c) in per[..s - 1].iter().enumerate() {
        assert!(
            (c as f64) < 1.15 * mean,
            "stripe {k}: {c} of mean {mean}: {per:?}"
        );
    }
}

/// The correction fades continuously from the identity (det M ≤ 0.5,
/// the truncated rows under the free surface) to M⁻¹ (det M ≥ 0.9): on
/// a sheared moment matrix swept through the band, no step of L between
/// neighbouring samples exceeds what the slope of M⁻¹ and the fade allow
/// (a switch, like the earlier one at det M = 0.3, jumps by ≈ 1 and fails).
#[test]
fn kernel_correction_fades_continuously() {
    let at = |s: f64| invert_moment([s, 0.1 * s, 0.8 * s]); // det = 0.79 s²
    let det = |s: f64| 0.79 * s * s;
    let n = 20_000;
    let (s0, s1) = (0.5, 1.3);
    let ds = (s1 - s0) / n as f64;
    let mut worst: f64 = 0.0;
    for i in 0..n {
        let (a, b) = (at(s0 + i as f64 * ds), at(s0 + (i + 1) as f64 * ds));
        for c in 0..3 {
            worst = worst.max((a[c] - b[c]).abs());
        }
    }
    assert!(worst < 1e-3, "L jumps by {worst} over a step of {ds} in M");
    // the ends: the identity below the band, M⁻¹ above it
    let lo = (KGC_FADE_FROM / 0.79).sqrt() * 0.99;
    assert_eq!(at(lo), [1.0, 0.0, 1.0]);
    let hi = (KGC_FADE_TO / 0.79).sqrt() * 1.01;
    assert!(det(hi) > KGC_FADE_TO);
    let m = [hi, 0.1 * hi, 0.8 * hi];
    let d = m[0] * m[2] - m[1] * m[1];
    assert_eq!(at(hi), [m[2] / d, -m[1] / d, m[0] / d]);
}

/// The fields after the wall pass and pass A (and pass B with
/// `momentum`) on `pt`.
fn evaluate<K: Kernel>(k: K, prm: &Params, grid: &Grid, pt: &Particles, momentum: bool) -> Fields {
    let mut f = Fields::default();
    prepare(pt, &mut f);
    pass_wall(k, prm, grid, pt, &mut f);
    pass_a(k, prm, grid, pt, &mut f);
    if momentum {
        pass_b(k, prm, grid, pt, &mut f);
    }
    f
}

/// Every field of an evaluation, as bits.
fn evaluate_bits<K: Kernel>(k: K, prm: &Params, grid: &Grid, pt: &Particles) -> Vec<u64> {
    let f = evaluate(k, prm, grid, pt, true);
    let mut v: Vec<f64> = Vec::new();
    for a in 0..pt.len() {
        let r = f.a[a];
        v.extend([f.p[a], f.rho[a], f.u[a], f.w[a], r.drho]);
        v.extend(
            r.grad
                .iter()
                .chain(&r.grad_rho)
                .chain(&r.grad_c)
                .chain(&r.moment),
        );
        v.extend(f.acc[a]);
        v.push(f.drag[a]);
    }
    v.into_iter().map(f64::to_bits).collect()
}

/// The block loops give the same bits as a plain pair-by-pair sum up to
/// round-off, the same bits with the AVX2 lanes (16 or 32 registers) as
/// with the portable ones, and the same bits on 1 and 2 threads.
#[test]
fn passes_agree_across_lanes_threads_and_a_plain_sum() {
    let (case, pt, grid) = perturbed(0.0008, 5);
    for (kernel, kernel_correction, drag_spreading) in [
        ("wendland", KernelCorrection::Pressure, DragSpreading::Point),
        ("cubic", KernelCorrection::Off, DragSpreading::Point),
        (
            "wendland",
            KernelCorrection::Pressure,
            DragSpreading::OneSided,
        ),
        (
            "wendland",
            KernelCorrection::Pressure,
            DragSpreading::ZoneVelocity,
        ),
    ] {
        let prm = Params {
            kernel_correction,
            drag_spreading,
            ..Params::of(&case)
        };
        let run = |limit: u8, threads: usize| {
            LANES_LIMIT.store(limit, std::sync::atomic::Ordering::SeqCst);
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let bits = pool.install(|| match kernel {
                "cubic" => evaluate_bits(CubicSpline::new(prm.h), &prm, &grid, &pt),
                _ => evaluate_bits(WendlandC2::new(prm.h), &prm, &grid, &pt),
            });
            LANES_LIMIT.store(0, std::sync::atomic::Ordering::SeqCst);
            bits
        };
        let reference = run(2, 1);
        assert_eq!(run(1, 1), reference, "{kernel}: AVX2 lanes differ");
        assert_eq!(run(0, 1), reference, "{kernel}: AVX-512VL build differs");
        assert_eq!(run(0, 2), reference, "{kernel}: 2 threads differ");
        // Dρ/Dt against a plain pair loop (same terms, other order)
        let k = WendlandC2::new(prm.h);
        if kernel == "wendland" && drag_spreading == DragSpreading::Point {
            let f = evaluate(k, &prm, &grid, &pt, true);
            for a in (0..pt.len()).filter(|&a| pt.kind[a] == Kind::Fluid) {
                let (mut ax, mut az) = (0.0, 0.0);
                grid.for_each_neighbour(a, &pt.x, &pt.z, |b, dx, dz, r| {
                    let pf = pair_force(&prm, &f, a, b, dx, dz, r * r, k.f(r));
                    ax += pf.pressure[0] + pf.laminar[0] + pf.turbulent[0];
                    az += pf.pressure[1] + pf.laminar[1] + pf.turbulent[1];
                });
                ax += prm.g * prm.slope + prm.drag.acceleration(pt.z[a], pt.u[a]);
                az -= prm.g;
                assert_relative_eq!(ax, f.acc[a][0], epsilon = 1e-9, max_relative = 1e-9);
                assert_relative_eq!(az, f.acc[a][1], epsilon = 1e-9, max_relative = 1e-9);
            }
        }
    }
}

/// One-sided drag spreading (B.8) on a jittered 4 mm lattice with a
/// velocity rising from the bed: the total drag Σ m_a τ_d,a/ρ_a is the
/// point-wise total to round-off, no particle at or above the zone top
/// z_b + R_k and no wall feels drag, and the drag moves: the top row of the
/// zone, the fastest, gives part of its drag to the slower rows below.
#[test]
fn one_sided_drag_spreading_keeps_the_total_inside_the_zone() {
    let case = physics::Case::paper()
        .with_overrides(&["sph.particle_spacing=0.004"])
        .unwrap();
    let (pt, grid) = jittered(&case, &|z| 0.05 + 8.0 * (z + 0.008), 0.0008, 3);
    let drag = |drag_spreading| {
        let prm = Params {
            drag_spreading,
            ..Params::of(&case)
        };
        evaluate(WendlandC2::new(prm.h), &prm, &grid, &pt, false).drag
    };
    let (point, spread) = (drag(DragSpreading::Point), drag(DragSpreading::OneSided));
    let total = |d: &[f64]| (0..pt.len()).map(|a| pt.mass[a] * d[a]).sum::<f64>();
    let (tp, ts) = (total(&point), total(&spread));
    assert!(tp < 0.0);
    assert!((ts / tp - 1.0).abs() < 1e-12, "total {ts} against {tp}");
    let top = case.drag_top();
    for (a, &d) in spread.iter().enumerate().take(pt.len()) {
        let inside = pt.kind[a] == Kind::Fluid && case.drag().in_zone(pt.z[a]);
        if inside {
            assert!(d < 0.0, "z = {}: no drag", pt.z[a]);
        } else {
            assert_eq!(d, 0.0, "z = {}: drag outside the zone", pt.z[a]);
        }
    }
    // the top row of the zone (within d_p of its top) carries less drag
    let row = |d: &[f64]| {
        (0..pt.len())
            .filter(|&a| pt.kind[a] == Kind::Fluid && pt.z[a] < top && pt.z[a] >= top - 0.004)
            .map(|a| pt.mass[a] * d[a])
            .sum::<f64>()
    };
    assert!(
        row(&spread) > 0.95 * row(&point),
        "top row {} against {}",
        row(&spread),
        row(&point)
    );
}
