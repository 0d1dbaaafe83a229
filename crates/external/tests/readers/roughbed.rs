//! roughbed's own output: a real run's directory, and the VTK writer on a
//! known particle set.

use external::{open, Format};

use crate::{count, fixtures, scratch};

/// A real roughbed run (cases/laminar.toml, `roughbed sph --t-end 0.004
/// --vtk-every 0.002`): the directory is found as a .pvd series with its
/// three times, and every snapshot has the run's particle and fluid counts
/// (summary.json beside it).
#[test]
fn roughbed_run_is_read_with_its_counts_and_times() {
    let dir = fixtures().join("roughbed_laminar");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let find = |key: &str| -> usize {
        fn walk(v: &serde_json::Value, key: &str) -> Option<u64> {
            match v {
                serde_json::Value::Object(m) => m
                    .get(key)
                    .and_then(|x| x.as_u64())
                    .or_else(|| m.values().find_map(|x| walk(x, key))),
                _ => None,
            }
        }
        walk(&summary, key).unwrap() as usize
    };
    let (fluid, wall) = (find("fluid_particles"), find("wall_particles"));
    let s = open(&dir, Format::Auto).unwrap();
    assert_eq!(s.format, Format::Vtk);
    let times: Vec<f64> = s.entries.iter().map(|e| e.time.unwrap()).collect();
    assert_eq!(times.len(), 3);
    // each file's title comment says its time (six decimals)
    for e in &s.entries {
        let text = std::fs::read_to_string(&e.path).unwrap();
        let t: f64 = text.lines().nth(1).unwrap()["<!-- roughbed sph t = ".len()..]
            .trim_end_matches(" s -->")
            .parse()
            .unwrap();
        assert!((t - e.time.unwrap()).abs() < 1e-6, "{t} vs {:?}", e.time);
    }
    assert!(times.windows(2).all(|w| w[1] > w[0] + 0.0019), "{times:?}");
    for (i, t) in times.iter().enumerate() {
        let snap = s.load(i).unwrap();
        assert_eq!(snap.len(), fluid + wall);
        assert_eq!(count(&snap, "fluid"), fluid);
        assert_eq!(count(&snap, "wall"), wall);
        // the file's own TimeValue agrees with the collection
        assert!((snap.time.unwrap() - t).abs() < 1e-6);
        assert!(snap.fields.contains_key("rho") && snap.fields.contains_key("p"));
        // 2-D: y is zero, the bed below the fluid
        assert!(snap.pos[1].iter().all(|&y| y == 0.0));
    }
}

/// roughbed's writer on a known particle set: positions and velocities
/// come back to single precision, the density bit for bit, the kinds by
/// label.
#[test]
fn roughbed_writer_round_trips() {
    let case = physics::Case::paper()
        .with_overrides(&["sph.particle_spacing=0.004"])
        .unwrap();
    let (mut p, _) = sph::particles::Particles::lattice(&case, &|z| 0.3 * z);
    for (i, u) in p.u.iter_mut().enumerate() {
        *u += 1e-3 * i as f64;
    }
    let doc = sph::vtk::polydata(&p, &Default::default(), 2.5);
    let d = scratch("writer");
    let f = d.join("particles_00007.vtp");
    std::fs::write(&f, doc).unwrap();
    let s = open(&f, Format::Auto).unwrap();
    let snap = s.load(0).unwrap();
    assert_eq!(snap.time, Some(2.5));
    assert_eq!(snap.len(), p.len());
    let by_id = p.by_id();
    for (k, &i) in by_id.iter().enumerate() {
        assert_eq!(snap.pos[0][k], p.x[i] as f32 as f64);
        assert_eq!(snap.pos[2][k], p.z[i] as f32 as f64);
        assert_eq!(snap.vel[0][k], p.u[i] as f32 as f64);
        assert_eq!(snap.fields["rho"][k].to_bits(), p.rho[i].to_bits());
        let label = &snap.kind_labels[snap.kind[k] as usize];
        let fluid = p.kind[i] == sph::particles::Kind::Fluid;
        assert_eq!(label, if fluid { "fluid" } else { "wall" });
    }
}
