//! The pair force (B.2–B.4, B.7): one definition for pass B and the
//! plane-flux diagnostic.

use super::*;

/// What one side of a pair contributes to the pair force (one value per
/// lane).
#[derive(Debug, Clone, Copy)]
pub(super) struct Side<V> {
    pub(super) mass: V,
    pr: V,
    pk: V,
    inv_rho: V,
    rho: V,
    u: V,
    w: V,
    ts: [V; 3],
    l: [V; 3],
    cv: V,
}

impl Fields {
    /// Particle a on every lane.
    #[inline(always)]
    pub(super) fn side<S: Lanes>(&self, s: S, a: usize) -> Side<S::V> {
        Side {
            mass: s.splat(self.mass[a]),
            pr: s.splat(self.pr[a]),
            pk: s.splat(self.pk[a]),
            inv_rho: s.splat(self.inv_rho[a]),
            rho: s.splat(self.rho[a]),
            u: s.splat(self.u[a]),
            w: s.splat(self.w[a]),
            ts: [
                s.splat(self.ts[0][a]),
                s.splat(self.ts[1][a]),
                s.splat(self.ts[2][a]),
            ],
            l: [
                s.splat(self.l[0][a]),
                s.splat(self.l[1][a]),
                s.splat(self.l[2][a]),
            ],
            cv: s.splat(self.cv[a]),
        }
    }

    /// Particles j, …, j + LANES − 1 on the lanes.
    #[inline(always)]
    pub(super) fn sides<S: Lanes>(&self, s: S, j: usize) -> Side<S::V> {
        Side {
            mass: s.load(lanes(&self.mass, j)),
            pr: s.load(lanes(&self.pr, j)),
            pk: s.load(lanes(&self.pk, j)),
            inv_rho: s.load(lanes(&self.inv_rho, j)),
            rho: s.load(lanes(&self.rho, j)),
            u: s.load(lanes(&self.u, j)),
            w: s.load(lanes(&self.w, j)),
            ts: [
                s.load(lanes(&self.ts[0], j)),
                s.load(lanes(&self.ts[1], j)),
                s.load(lanes(&self.ts[2], j)),
            ],
            l: [
                s.load(lanes(&self.l[0], j)),
                s.load(lanes(&self.l[1], j)),
                s.load(lanes(&self.l[2], j)),
            ],
            cv: s.load(lanes(&self.cv, j)),
        }
    }
}

/// Pair force on fluid particle a from neighbour b (B.2–B.4), `dx, dz` =
/// r_a − r_b, `r2` = |r_ab|², `f` = F_ab. The plane-flux diagnostic's entry
/// to [`pair_lanes`], the one definition of the pair force.
#[allow(clippy::too_many_arguments)]
pub fn pair_force(
    prm: &Params,
    fd: &Fields,
    a: usize,
    b: usize,
    dx: f64,
    dz: f64,
    r2: f64,
    f: f64,
) -> PairForce {
    let s = Portable;
    let t = pair_lanes(
        s,
        prm,
        &fd.side(s, a),
        &fd.side(s, b),
        [s.splat(dx), s.splat(dz), s.splat(r2), s.splat(f)],
    );
    PairForce {
        pressure: [t[0][0], t[1][0]],
        laminar: [t[2][0], t[3][0]],
        turbulent: [t[4][0], t[5][0]],
    }
}

/// The pair force (B.2–B.4) of a on every lane, from the lane's b, with
/// `g` = [dx, dz, r², F] (F = 0 makes every term 0): [pressure x, z,
/// laminar x, z, turbulent x, z].
#[inline(always)]
fn pair_lanes<S: Lanes>(
    s: S,
    prm: &Params,
    sa: &Side<S::V>,
    sb: &Side<S::V>,
    g: [S::V; 4],
) -> [S::V; 6] {
    let [dx, dz, r2, f] = g;
    let mf = s.mul(sb.mass, f);
    let diff = prm.pressure_gradient == PressureGradient::Difference;
    pair_terms(s, prm, diff, sa, sb, dx, dz, r2).map(|t| s.mul(mf, t))
}

/// The terms of the pair force (B.2–B.4) per unit m_b F_ab: f_ab = m_b
/// F_ab × [pressure x, z, laminar x, z, turbulent x, z]. With b's mass and
/// a's exchanged, b gets −(these terms) from a (each term is odd in
/// r_ab or u_ab), except the pressure term of the difference form, which is
/// even (that form does not conserve momentum).
/// `diff`: the difference form of Π_ab (else the symmetric sum); a
/// parameter so that the block loops are compiled once per form.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn pair_terms<S: Lanes>(
    s: S,
    prm: &Params,
    diff: bool,
    sa: &Side<S::V>,
    sb: &Side<S::V>,
    dx: S::V,
    dz: S::V,
    r2: S::V,
) -> [S::V; 6] {
    let pi = if diff {
        s.mul(s.mul(s.sub(sb.pk, sa.pk), sa.inv_rho), sb.inv_rho)
    } else {
        s.add(sa.pr, sb.pr)
    };
    let npi = s.sub(s.splat(0.0), pi);
    // 4 ν0 c̄_ab r² / ((ρ_a + ρ_b)(r² + η²)), c̄_ab of (B.7)
    let num = s.mul(s.splat(4.0 * prm.nu0), r2);
    let den = s.mul(s.add(sa.rho, sb.rho), s.add(r2, s.splat(prm.eta2)));
    let visc = s.mul(s.div(num, den), s.mul(s.splat(0.5), s.add(sa.cv, sb.cv)));
    let t = |i: usize| s.add(sa.ts[i], sb.ts[i]);
    // pressure gradient direction ½(L_a + L_b)∇W (C.1), which keeps the
    // pair force antisymmetric for the symmetric form; ∇W to the bit where
    // L is the identity
    let half = s.splat(0.5);
    let l = |i: usize| s.mul(half, s.add(sa.l[i], sb.l[i]));
    let (lxx, lxz, lzz) = (l(0), l(1), l(2));
    let px = s.add(s.mul(lxx, dx), s.mul(lxz, dz));
    let pz = s.add(s.mul(lxz, dx), s.mul(lzz, dz));
    [
        s.mul(npi, px),
        s.mul(npi, pz),
        s.mul(visc, s.sub(sa.u, sb.u)),
        s.mul(visc, s.sub(sa.w, sb.w)),
        s.add(s.mul(t(0), dx), s.mul(t(1), dz)),
        s.add(s.mul(t(1), dx), s.mul(t(2), dz)),
    ]
}
