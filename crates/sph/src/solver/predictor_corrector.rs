//! Monaghan's predictor–corrector step (`sph.integrator = "predictor-corrector"`).

use super::*;

impl Solver {
    /// One predictor–corrector step. `sample` is called on φ^n after the
    /// first evaluation (fields valid), before anything moves.
    pub(super) fn step_pc(&mut self, sample: &mut dyn FnMut(&Solver)) {
        self.evaluate();
        let t1 = Instant::now();
        sample(self);
        self.in_pool(|s| {
            let (dt, limit) = timestep::dt(&s.prm, &s.parts, &s.fields);
            s.dt = dt;
            s.limit = limit;
            s.ops.advance_turbulence(s, dt);
            let p = &mut s.parts;
            for (sv, v) in s.saved.iter_mut().zip([&p.x, &p.z, &p.u, &p.w, &p.rho]) {
                sv.clear();
                sv.extend_from_slice(v);
            }
            // predictor
            s.advance(0.5 * dt, false);
        });
        self.timings.update += t1.elapsed().as_secs_f64();
        // re-sort for the corrector's evaluation (φ^n moves along)
        self.in_pool(|s| {
            s.sort(5);
            s.ops.evaluate(s);
        });
        let t2 = Instant::now();
        self.in_pool(|s| {
            let dt = s.dt;
            // corrector, then φ^{n+1} = 2 φ^{n+½} − φ^n
            s.advance(0.5 * dt, true);
            let n = s.parts.len();
            let l = s.prm.length;
            let p = &mut s.parts;
            let [x0, z0, u0, w0, r0] = &s.saved;
            let kind = &p.kind;
            let arrays: [&mut [f64]; 5] = [&mut p.x, &mut p.z, &mut p.u, &mut p.w, &mut p.rho];
            par_chunks(arrays, n, CHUNK).for_each(|(lo, [x, z, u, w, rho])| {
                for i in 0..x.len() {
                    let a = lo + i;
                    if kind[a] == Kind::Fluid {
                        x[i] = wrap(2.0 * x[i] - x0[a], l);
                        z[i] = 2.0 * z[i] - z0[a];
                        u[i] = 2.0 * u[i] - u0[a];
                        w[i] = 2.0 * w[i] - w0[a];
                    }
                    rho[i] = 2.0 * rho[i] - r0[a];
                }
            });
            if s.prm.shifting > 0.0 {
                s.shift(dt);
            }
        });
        self.t += self.dt;
        self.step += 1;
        self.timings.update += t2.elapsed().as_secs_f64();
    }

    /// φ = φ^n + τ R(current fields); `corrector` uses the velocity at
    /// which the rates were evaluated for the positions.
    pub(super) fn advance(&mut self, tau: f64, corrector: bool) {
        let p = &mut self.parts;
        let f = &self.fields;
        let [x0, z0, u0, w0, r0] = &self.saved;
        let l = self.prm.length;
        let dbc = self.prm.wall == physics::WallKind::Dbc;
        let n = p.len();
        let kind = &p.kind;
        let arrays: [&mut [f64]; 5] = [&mut p.x, &mut p.z, &mut p.u, &mut p.w, &mut p.rho];
        par_chunks(arrays, n, CHUNK).for_each(|(lo, [x, z, u, w, rho])| {
            for i in 0..x.len() {
                let a = lo + i;
                match kind[a] {
                    Kind::Fluid => {
                        let (uv, wv) = if corrector {
                            (u[i], w[i])
                        } else {
                            (u0[a], w0[a])
                        };
                        // the corrector leaves x unwrapped: 2x − x0 is wrapped after it
                        let xn = x0[a] + tau * uv;
                        x[i] = if corrector { xn } else { wrap(xn, l) };
                        z[i] = z0[a] + tau * wv;
                        u[i] = u0[a] + tau * f.acc[a][0];
                        w[i] = w0[a] + tau * f.acc[a][1];
                        rho[i] = r0[a] + tau * f.a[a].drho;
                    }
                    Kind::Wall if dbc => rho[i] = r0[a] + tau * f.a[a].drho,
                    Kind::Wall => {}
                }
            }
        });
    }
}
