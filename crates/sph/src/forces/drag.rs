//! Pass D: the bed drag τ_d,a/ρ_a of every fluid particle (B.1), point-wise
//! or spread one-sided over the drag zone (B.8).

use physics::DragSpreading;

use super::*;

/// Pass D: `f.drag[a]` = τ_d,a/ρ_a (m/s²) of every fluid particle a, for
/// the positions, velocities and volumes of the current pass W (run by
/// [`pass_a`] at its end, so that pass B and the samples read the drag of
/// the state they see).
///
/// ```text
/// point:          τ_d,a/ρ_a = −f_d(z_a) |u_a| u_a                                        (B.1)
/// one-sided:      S_b = Σ_{a∈Z} V_a W_ab,   τ_d,a/ρ_a = (1/ρ_a) Σ_{b∈Z} W_ab m_b (−f_d |u_b| u_b)/S_b   (B.8)
/// zone-velocity:  ũ_a = Σ_{b∈Z} V_b u_b W_ab / Σ_{b∈Z} V_b W_ab,   τ_d,a/ρ_a = −f_d |ũ_a| ũ_a   (B.9)
/// ```
/// with Z the fluid particles inside the zone z_b ≤ z < z_b + R_k, a = b
/// included (W_aa = W(0)). Σ_a m_a τ_d,a/ρ_a = Σ_b m_b (−f_d |u_b| u_b):
/// the total drag is the point-wise one (to round-off), and no particle
/// above the zone feels any. Both sums gather over the particle's own
/// stencil in the fixed block order: the same bits for any thread count.
pub fn pass_drag<K: Kernel>(k: K, prm: &Params, grid: &Grid, pt: &Particles, f: &mut Fields) {
    let n = pt.len();
    let mut drag = std::mem::take(&mut f.drag);
    drag.resize(n, 0.0);
    let point = |a: usize| {
        if pt.kind[a] == Kind::Fluid {
            prm.drag.acceleration(pt.z[a], pt.u[a])
        } else {
            0.0
        }
    };
    if prm.drag_spreading == DragSpreading::Point {
        par_chunks([&mut drag[..]], n, CHUNK).for_each(|(lo, [d])| {
            for (i, d) in d.iter_mut().enumerate() {
                *d = point(lo + i);
            }
        });
        f.drag = drag;
        return;
    }
    if prm.drag_spreading == DragSpreading::ZoneVelocity {
        zone_velocity(k, prm, grid, pt, f, &mut drag);
        f.drag = drag;
        return;
    }
    let in_zone = |a: usize| pt.kind[a] == Kind::Fluid && prm.drag.in_zone(pt.z[a]);
    let w0 = k.w(0.0);
    // V_a of the zone's particles (0 elsewhere), then m_b τ_d,b/ρ_b / S_b
    let mut zone = std::mem::take(&mut f.zone);
    padded(&mut zone, n, 0.0);
    par_chunks([&mut zone[..n]], n, CHUNK).for_each(|(lo, [z])| {
        for (i, z) in z.iter_mut().enumerate() {
            *z = if in_zone(lo + i) { f.vol[lo + i] } else { 0.0 };
        }
    });
    f.check(grid, n);
    let mut share = std::mem::take(&mut f.share);
    padded(&mut share, n, 0.0);
    {
        let (fr, zr) = (&*f, &zone);
        par_chunks([&mut share[..n]], n, PASS_CHUNK).for_each(|(lo, [g])| {
            for (i, g) in g.iter_mut().enumerate() {
                let b = lo + i;
                *g = if in_zone(b) {
                    let s = zr[b] * w0 + dispatch!(zone_sum, zone_sum_entry, (k, grid, fr, zr, b));
                    pt.mass[b] * point(b) / s
                } else {
                    0.0
                };
            }
        });
    }
    {
        let (fr, sr) = (&*f, &share);
        par_chunks([&mut drag[..]], n, PASS_CHUNK).for_each(|(lo, [d])| {
            for (i, d) in d.iter_mut().enumerate() {
                let a = lo + i;
                *d = if in_zone(a) {
                    let s = sr[a] * w0 + dispatch!(zone_sum, zone_sum_entry, (k, grid, fr, sr, a));
                    fr.inv_rho[a] * s
                } else {
                    0.0
                };
            }
        });
    }
    f.zone = zone;
    f.share = share;
    f.drag = drag;
}

/// The drag (B.9) at the zone-averaged velocity into `drag`.
fn zone_velocity<K: Kernel>(
    k: K,
    prm: &Params,
    grid: &Grid,
    pt: &Particles,
    f: &mut Fields,
    drag: &mut [f64],
) {
    let n = pt.len();
    let in_zone = |a: usize| pt.kind[a] == Kind::Fluid && prm.drag.in_zone(pt.z[a]);
    let w0 = k.w(0.0);
    // V_b and V_b u_b of the zone's particles (0 elsewhere)
    let (mut zone, mut share) = (std::mem::take(&mut f.zone), std::mem::take(&mut f.share));
    padded(&mut zone, n, 0.0);
    padded(&mut share, n, 0.0);
    par_chunks([&mut zone[..n], &mut share[..n]], n, CHUNK).for_each(|(lo, [z, vu])| {
        for i in 0..z.len() {
            let a = lo + i;
            (z[i], vu[i]) = if in_zone(a) {
                (f.vol[a], f.vol[a] * pt.u[a])
            } else {
                (0.0, 0.0)
            };
        }
    });
    f.check(grid, n);
    {
        let (fr, zr, sr) = (&*f, &zone, &share);
        par_chunks([&mut drag[..]], n, PASS_CHUNK).for_each(|(lo, [d])| {
            for (i, d) in d.iter_mut().enumerate() {
                let a = lo + i;
                *d = if in_zone(a) {
                    let v = zr[a] * w0 + dispatch!(zone_sum, zone_sum_entry, (k, grid, fr, zr, a));
                    let vu = sr[a] * w0 + dispatch!(zone_sum, zone_sum_entry, (k, grid, fr, sr, a));
                    prm.drag.acceleration(pt.z[a], vu / v)
                } else {
                    0.0
                };
            }
        });
    }
    f.zone = zone;
    f.share = share;
}

/// Σ_b v_b W_ab over the neighbours b ≠ a of particle a (v padded; 0 for
/// the particles that take no part).
#[inline(always)]
fn zone_sum<S: Lanes, K: Kernel>(s: S, k: K, grid: &Grid, f: &Fields, v: &[f64], a: usize) -> f64 {
    let mut acc = s.splat(0.0);
    blocks!(s, grid, &f.x, &f.z, a, |r| k.w_lanes(s, r), |j, b| {
        acc = s.add(acc, s.mul(b.f, s.load(lanes(v, j))));
    });
    total(s, acc)
}

entries!(zone_sum_entry, zone_sum, (k: K, grid: &Grid, f: &Fields, v: &[f64], a: usize) -> f64);
