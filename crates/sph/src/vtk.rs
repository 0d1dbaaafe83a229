//! Legacy VTK (ASCII POLYDATA) snapshots that ParaView opens, particles in
//! permanent-id order.

use std::fmt::Write;

use crate::forces::Fields;
use crate::particles::{Kind, Particles};

/// The snapshot text: points (x, 0, z) with velocity, density, pressure,
/// kind (0 fluid, 1 wall) and id.
pub fn polydata(p: &Particles, f: &Fields, t: f64) -> String {
    let idx = p.by_id();
    let n = idx.len();
    let mut s = String::with_capacity(n * 120);
    let _ = writeln!(s, "# vtk DataFile Version 3.0");
    let _ = writeln!(s, "roughbed sph t = {t:.6} s");
    let _ = writeln!(s, "ASCII\nDATASET POLYDATA\nPOINTS {n} double");
    for &a in &idx {
        let _ = writeln!(s, "{:.7e} 0 {:.7e}", p.x[a], p.z[a]);
    }
    let _ = writeln!(s, "VERTICES {n} {}", 2 * n);
    for i in 0..n {
        let _ = writeln!(s, "1 {i}");
    }
    let _ = writeln!(s, "POINT_DATA {n}\nVECTORS velocity double");
    for &a in &idx {
        let _ = writeln!(s, "{:.7e} 0 {:.7e}", p.u[a], p.w[a]);
    }
    let scalar = |s: &mut String, name: &str, v: &dyn Fn(usize) -> String| {
        let _ = writeln!(s, "SCALARS {name} double 1\nLOOKUP_TABLE default");
        for &a in &idx {
            let _ = writeln!(s, "{}", v(a));
        }
    };
    scalar(&mut s, "density", &|a| format!("{:.9e}", p.rho[a]));
    scalar(&mut s, "pressure", &|a| {
        format!("{:.7e}", f.p.get(a).copied().unwrap_or(0.0))
    });
    scalar(&mut s, "kind", &|a| {
        if p.kind[a] == Kind::Fluid { "0" } else { "1" }.into()
    });
    scalar(&mut s, "id", &|a| p.id[a].to_string());
    s
}
