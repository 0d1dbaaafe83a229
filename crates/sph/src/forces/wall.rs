//! Pass W: the Adami wall extrapolation (W.1–W.2).

use super::*;

/// Pass W: what every particle shows its neighbours, with the Adami wall
/// extrapolation (W.1–W.2). [`prepare`] must have run for these positions.
pub fn pass_wall<K: Kernel>(k: K, prm: &Params, grid: &Grid, pt: &Particles, f: &mut Fields) {
    let n = pt.len();
    let split = prm.pressure_gradient == PressureGradient::HydrostaticSplit;
    for v in [
        &mut f.p, &mut f.pk, &mut f.pr, &mut f.u, &mut f.w, &mut f.vol,
    ] {
        padded(v, n, 0.0);
    }
    padded(&mut f.rho, n, prm.rho0);
    padded(&mut f.inv_rho, n, 1.0 / prm.rho0);
    // fluid (and DBC walls): EOS pressure and own state; Adami walls: below
    par_chunks([&mut f.p, &mut f.rho, &mut f.u, &mut f.w], n, CHUNK).for_each(
        |(lo, [p, rho, u, w])| {
            for i in 0..p.len() {
                let a = lo + i;
                (p[i], rho[i], u[i], w[i]) = match (pt.kind[a], prm.wall) {
                    (Kind::Fluid, _) => (prm.pressure(pt.rho[a]), pt.rho[a], pt.u[a], pt.w[a]),
                    (Kind::Wall, WallKind::Dbc) => (prm.pressure(pt.rho[a]), pt.rho[a], 0.0, 0.0),
                    (Kind::Wall, WallKind::Adami) => (0.0, prm.rho0, 0.0, 0.0),
                };
            }
        },
    );
    let adami = prm.wall == WallKind::Adami;
    let mut walls = std::mem::take(&mut f.walls);
    let mut wall = std::mem::take(&mut f.wall_sums);
    walls.clear();
    wall.clear();
    if adami {
        // the wall particles in index order, their sums in parallel (the
        // rows below the lowest fluid particle's hold no fluid: skipped)
        walls.extend((0..n as u32).filter(|&a| pt.kind[a as usize] == Kind::Wall));
        wall.resize(walls.len(), (0.0, 0.0, 0.0, 0.0));
        let fluid_row = grid.row(f.lowest_fluid);
        let fr = &*f;
        fr.check(grid, n);
        wall.par_chunks_mut(WALL_CHUNK)
            .zip(walls.par_chunks(WALL_CHUNK))
            .with_max_len(1)
            .for_each(|(o, ws)| {
                for (o, &a) in o.iter_mut().zip(ws) {
                    let a = a as usize;
                    *o = dispatch!(wall_sums, wall_sums_entry, (k, prm, grid, fr, a, fluid_row));
                }
            });
    }
    // the walls' extrapolated state, then what every particle shows
    let (walls_r, wall_r) = (&walls, &wall);
    par_chunks(
        [
            &mut f.p,
            &mut f.rho,
            &mut f.u,
            &mut f.w,
            &mut f.pk,
            &mut f.inv_rho,
            &mut f.vol,
            &mut f.pr,
        ],
        n,
        CHUNK,
    )
    .for_each(|(lo, [p, rho, u, w, pk, ir, vol, pr])| {
        let mut j = walls_r.partition_point(|&a| (a as usize) < lo);
        for i in 0..p.len() {
            let a = lo + i;
            if adami && pt.kind[a] == Kind::Wall {
                let (sw, sp, su, sv) = wall_r[j];
                j += 1;
                if sw > 0.0 {
                    let pw = sp / sw;
                    p[i] = pw;
                    rho[i] = prm.rho0 + pw / (prm.c0 * prm.c0);
                    u[i] = -su / sw;
                    w[i] = -sv / sw;
                }
            }
            let pv = p[i];
            let pkv = if split {
                pv - prm.split_fraction * prm.rho0 * prm.g * (prm.depth - pt.z[a])
            } else {
                pv
            };
            let inv_rho = 1.0 / rho[i];
            pk[i] = pkv;
            ir[i] = inv_rho;
            vol[i] = pt.mass[a] * inv_rho;
            pr[i] = pkv * inv_rho * inv_rho;
        }
    });
    f.walls = walls;
    f.wall_sums = wall;
}

/// Σ_f W, Σ_f (P_f + ρ_f g (z_f − z_w)) W, Σ_f u_f W, Σ_f w_f W over the
/// fluid neighbours of wall particle a (W.1–W.2), from the cell row
/// `fluid_row` up (no fluid below it).
#[inline(always)]
fn wall_sums<S: Lanes, K: Kernel>(
    s: S,
    k: K,
    prm: &Params,
    grid: &Grid,
    f: &Fields,
    a: usize,
    fluid_row: usize,
) -> (f64, f64, f64, f64) {
    let mut acc = [s.splat(0.0); 4];
    let za = s.splat(f.z[a]);
    let g = s.splat(prm.g);
    let st = grid.stencil_of(a, f.x[a], f.z[a], None).from_row(fluid_row);
    blocks!(@in st, s, grid, &f.x, &f.z, a, |r| k.w_lanes(s, r), |j, b| {
        let wk = s.mul(b.f, s.load(lanes(&f.fluid, j)));
        let (p, rho, z) = (
            s.load(lanes(&f.p, j)),
            s.load(lanes(&f.rho, j)),
            s.load(lanes(&f.z, j)),
        );
        let (u, w) = (s.load(lanes(&f.u, j)), s.load(lanes(&f.w, j)));
        acc[0] = s.add(acc[0], wk);
        let ph = s.add(p, s.mul(s.mul(rho, g), s.sub(z, za)));
        acc[1] = s.add(acc[1], s.mul(ph, wk));
        acc[2] = s.add(acc[2], s.mul(u, wk));
        acc[3] = s.add(acc[3], s.mul(w, wk));
    });
    (
        total(s, acc[0]),
        total(s, acc[1]),
        total(s, acc[2]),
        total(s, acc[3]),
    )
}

entries!(wall_sums_entry, wall_sums, (k: K, prm: &Params, grid: &Grid, f: &Fields, a: usize, fluid_row: usize) -> (f64, f64, f64, f64));
