//! The k-ε transport's tests: the diffusion sums (E.3) on known fields,
//! the surface and wall-cell images (E.4, E.6), and the start values.

use super::transport::sums;
use super::*;
use crate::kernel::{Kernel, WendlandC2};
use crate::lanes::Portable;
use crate::particles::Kind;
use crate::solver::Solver;

/// The paper case at 4 mm with k-ε, at rest, every fluid particle given
/// (k, ε) = `field(z)`, evaluated (sorted, pass W and A), with its
/// model and inputs.
fn evaluated(field: &dyn Fn(f64) -> (f64, f64)) -> (Solver, Model, Inputs) {
    let case = physics::Case::paper()
        .with_overrides(&["sph.particle_spacing=0.004", "turbulence.model=k-epsilon"])
        .unwrap();
    let mut s = Solver::new(&case, &|_| 0.0);
    for a in 0..s.parts.len() {
        (s.parts.k[a], s.parts.eps[a]) = field(s.parts.z[a]);
    }
    s.evaluate();
    let m = s.turbulence.expect("a k-ε model");
    let mut t = Inputs::default();
    t.fill(&m, &s.parts);
    (s, m, t)
}

/// L[D_k; k] and L[D_ε; ε] of every fluid particle, with its height.
fn laplacians(s: &Solver, m: &Model, t: &Inputs) -> Vec<(f64, f64, f64)> {
    let kern = WendlandC2::new(s.prm.h);
    (0..s.parts.len())
        .filter(|&a| s.parts.kind[a] == Kind::Fluid)
        .map(|a| {
            let z = s.parts.z[a];
            let (top, bottom) = (m.depth - z < m.support, z - m.bed < m.support);
            let wall = m.sees_wall_cell(z);
            let (lk, le) = sums(
                Portable,
                kern,
                m,
                s.grid(),
                &s.fields,
                t,
                a,
                top,
                bottom,
                wall,
            );
            (z, lk, le)
        })
        .collect()
}

/// (E.3) is D ∇²φ for a quadratic φ = c z² with a uniform D (ν_t
/// uniform: ε ∝ k²), away from the bed and the surface: within 2 %,
/// the error of the Morris form on the 4 × 3.87 mm lattice with h = 2 d_p.
#[test]
fn diffusion_of_a_quadratic_field_is_its_laplacian() {
    let (c, k0, nut) = (5.0, 1e-3, 1e-4);
    let ke = KEpsilon::standard(0.41);
    let field = |z: f64| {
        let k = k0 + c * z * z;
        (k, ke.c_mu * k * k / nut)
    };
    let (s, m, t) = evaluated(&field);
    let d = m.nu0 + nut / ke.sigma_k;
    let interior: Vec<_> = laplacians(&s, &m, &t)
        .into_iter()
        .filter(|&(z, _, _)| z - m.bed > m.support && m.depth - z > m.support)
        .collect();
    assert!(interior.len() > 100);
    for (z, lk, _) in interior {
        let want = d * 2.0 * c;
        assert!(
            (lk / want - 1.0).abs() < 0.02,
            "z = {z}: L[k] = {lk}, D k'' = {want}"
        );
    }
}

/// The surface images (E.4): k has no flux through z = H (a uniform k
/// stays uniform everywhere, bed images included), and ε is pulled to
/// ε_s(k) there: with ε = ε_s uniform nothing moves, with ε = 2 ε_s the
/// particles within 2h of the surface lose ε and no other particle does.
#[test]
fn surface_images_hold_k_and_pull_epsilon_to_its_surface_value() {
    let ke = KEpsilon::standard(0.41);
    let k0 = 2e-3;
    let case = physics::Case::paper();
    let es = ke.surface_dissipation(k0, case.column_height());
    for (scale, moves) in [(1.0, false), (2.0, true)] {
        let (s, m, t) = evaluated(&|_| (k0, scale * es));
        for (z, lk, le) in laplacians(&s, &m, &t) {
            assert_eq!(lk, 0.0, "z = {z}: a uniform k diffuses");
            let near = m.depth - z < m.support;
            if moves && near {
                assert!(le < 0.0, "z = {z}: ε above ε_s does not fall ({le})");
            } else {
                assert!(le.abs() < 1e-9 * es, "z = {z}: L[ε] = {le}");
            }
        }
    }
}

/// The wall-cell images (E.6): with k uniform and ε = ε_P(k) nothing
/// moves near the bed; with ε = 2 ε_P(k) the particles within 2h of
/// z_w = z_b + y_P lose ε and the others away from the surface do not;
/// the first-row default has no ε images at the bed, and no particle
/// of the 4 mm lattice lies in the wall cell's own layer.
#[test]
fn wall_cell_images_pull_epsilon_to_the_wall_value() {
    let ke = KEpsilon::standard(0.41);
    let k0 = 2e-3;
    let base = physics::Case::paper()
        .with_overrides(&["sph.particle_spacing=0.004", "turbulence.model=k-epsilon"])
        .unwrap();
    for wall in [KepsWall::WallCell, KepsWall::FirstRow] {
        let key = format!("sph.keps_wall={}", wall.name());
        let case = base.with_overrides(&[&key]).unwrap();
        let m = Model::of(&Params::of(&case)).unwrap();
        assert!((m.wall_height * case.shear_velocity() / case.flow.viscosity - 30.0).abs() < 1e-9);
        let ep = ke.wall_dissipation(k0, m.wall_height);
        for (scale, moves) in [(1.0, false), (2.0, true)] {
            let mut s = Solver::new(&case, &|_| 0.0);
            for a in 0..s.parts.len() {
                (s.parts.k[a], s.parts.eps[a]) = (k0, scale * ep);
            }
            s.evaluate();
            let mut t = Inputs::default();
            t.fill(&m, &s.parts);
            let mut near = 0;
            for (z, lk, le) in laplacians(&s, &m, &t) {
                assert!(!m.in_wall_layer(z) || wall == KepsWall::FirstRow, "z = {z}");
                assert!(lk.abs() < 1e-12 * k0, "z = {z}: a uniform k diffuses");
                if m.depth - z < m.support {
                    continue;
                }
                if moves && wall == KepsWall::WallCell && m.sees_wall_cell(z) {
                    near += 1;
                    assert!(le < 0.0, "z = {z}: ε above ε_P does not fall ({le})");
                } else {
                    assert!(le.abs() < 1e-9 * ep, "z = {z}: L[ε] = {le}");
                }
            }
            assert_eq!(near > 0, moves && wall == KepsWall::WallCell);
        }
    }
}

/// The start: the local equilibrium of the velocity's shear where no
/// fields are given (ν_t = l² |∂u/∂z|, so P = ε), the wall function in
/// the wall layer, and never below the rest seed.
#[test]
fn seed_is_the_local_equilibrium_and_the_wall_function() {
    let case = physics::Case::paper()
        .with_overrides(&["sph.particle_spacing=0.004", "turbulence.model=k-epsilon"])
        .unwrap();
    let m = Model::of(&Params::of(&case)).unwrap();
    let ke = m.ke;
    let (z, dudz) = (0.02, 8.0);
    let (k, e) = m.seed(z, dudz);
    let l = Closure::KEpsilon(ke).length(z);
    let nut = ke.eddy_viscosity(k, e);
    assert!((nut / (l * l * dudz) - 1.0).abs() < 1e-12, "ν_t {nut}");
    assert!((nut * dudz * dudz / e - 1.0).abs() < 1e-12, "P/ε");
    let zw = m.bed + 0.5 * m.wall_layer;
    let (kw, ew) = m.seed(zw, dudz);
    assert_eq!(ew, ke.wall_dissipation(kw, zw - m.bed));
    let (kr, _) = m.seed(z, 0.0);
    let rest = (REST_SEED * m.shear_velocity).powi(2) / ke.c_mu.sqrt();
    assert!((kr / rest - 1.0).abs() < 1e-12);
}
