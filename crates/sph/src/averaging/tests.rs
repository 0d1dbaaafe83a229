use super::*;
use rand::SeedableRng;
use rand_distr_like::normal;

mod rand_distr_like {
    use rand::Rng;
    /// Box–Muller standard normal.
    pub fn normal<R: Rng>(r: &mut R) -> f64 {
        let u1: f64 = r.gen_range(1e-12..1.0);
        let u2: f64 = r.gen();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Synthetic field: u = U(z) + a ξ1, w = c ξ1 + d ξ2 with known
/// mean U(z) and covariance ⟨u′w′⟩ = a c.
#[test]
fn synthetic_mean_and_covariance() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    let mut acc = BinAccumulator::new(-0.008, 0.05, 0.004);
    assert_eq!(acc.len(), 15);
    let (a, c, d) = (0.05, 0.02, 0.03);
    for _ in 0..200_000 {
        let z: f64 = -0.008 + 0.058 * rand::Rng::gen::<f64>(&mut rng);
        let (x1, x2) = (normal(&mut rng), normal(&mut rng));
        let mean_u = 10.0 * (z + 0.008);
        let s = Sample {
            u: mean_u + a * x1,
            w: c * x1 + d * x2,
            rho: 1000.0,
            p: 3.0,
            tau_model: 0.5,
            tau_visc: 0.25,
            drag: -1.0,
            k: f64::NAN,
            eps: f64::NAN,
            nut: 1e-4,
        };
        acc.add(z, &s);
    }
    let p = acc.profile();
    for k in 0..p.z.len() {
        let n = p.samples[k] as f64;
        // bin mean of a linear U(z) = U at the centre of mass of the bin
        assert!((p.u[k] - 10.0 * (p.z[k] + 0.008)).abs() < 5.0 * a / n.sqrt() + 1e-3);
        assert!(p.w[k].abs() < 5.0 * (c * c + d * d).sqrt() / n.sqrt());
        let re = -1000.0 * a * c;
        assert!(
            (p.tau_reynolds[k] - re).abs() < 0.1 * re.abs(),
            "bin {k}: {} vs {re}",
            p.tau_reynolds[k]
        );
        assert!((p.tau_total[k] - (0.75 + p.tau_reynolds[k])).abs() < 1e-9);
        assert!((p.drag[k] + 1.0).abs() < 1e-12);
    }
    // the narrower top bin is centred on its own extent
    assert!((p.z[14] - 0.049).abs() < 1e-12);
}

#[test]
fn windows_show_drift() {
    let mut w = WindowAccumulator::new(1.0, 0.5);
    w.add(1.1, 0, 2, 1.0);
    w.add(1.7, 0, 2, 3.0);
    w.add(1.8, 1, 2, 5.0);
    let p = w.profiles();
    assert_eq!(p.len(), 2);
    assert_eq!(p[0].u[0], 1.0);
    assert!(p[0].u[1].is_nan());
    assert_eq!(p[1].u, vec![3.0, 5.0]);
}
