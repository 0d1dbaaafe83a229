//! PySPH .npz and .hdf5 (the fixtures written by numpy/h5py in PySPH's
//! layout) and damaged files.

use external::{open, Format, ReadError, Snapshot};

use crate::{count, fixtures, scratch};

fn check_pysph(snap: &Snapshot) {
    assert_eq!(snap.time, Some(0.125));
    assert_eq!(snap.len(), 9);
    assert_eq!(count(snap, "fluid"), 6);
    assert_eq!(count(snap, "solid"), 3);
    let f = snap.kind_labels.iter().position(|l| l == "fluid").unwrap() as u16;
    let fluid: Vec<usize> = (0..9).filter(|&i| snap.kind[i] == f).collect();
    for (i, &p) in fluid.iter().enumerate() {
        assert!((snap.pos[0][p] - 0.1 * i as f64).abs() < 1e-15);
        assert!((snap.pos[1][p] - 0.01 * i as f64).abs() < 1e-15);
        assert_eq!(snap.vel[0][p], 1.0 + i as f64);
        assert_eq!(snap.vel[1][p], -0.5 * i as f64);
        assert_eq!(snap.fields["rho"][p], 1000.0 + i as f64);
        assert_eq!(snap.fields["mass"][p], 0.01);
    }
    // the wall stores no velocity: zeros
    assert!((0..9)
        .filter(|&i| snap.kind[i] != f)
        .all(|i| snap.vel[0][i] == 0.0));
}

#[test]
fn pysph_npz_and_hdf5() {
    let dir = fixtures().join("pysph");
    for name in ["fluid_7.npz", "fluid_7_compressed.npz", "fluid_7.hdf5"] {
        let s = open(&dir.join(name), Format::Auto).unwrap();
        assert_eq!(s.format, Format::Pysph);
        let snap = s.load(0).unwrap_or_else(|e| panic!("{name}: {e}"));
        check_pysph(&snap);
    }
}

#[test]
fn pysph_damaged_files_are_refused() {
    let d = scratch("pysph-bad");
    let good = std::fs::read(fixtures().join("pysph/fluid_7.npz")).unwrap();
    for cut in [10, good.len() / 2, good.len() - 30] {
        let f = d.join("cut_1.npz");
        std::fs::write(&f, &good[..cut]).unwrap();
        let e = open(&f, Format::Pysph).unwrap().load(0).unwrap_err();
        assert!(matches!(e, ReadError::Malformed { .. }), "{e}");
    }
    let good = std::fs::read(fixtures().join("pysph/fluid_7.hdf5")).unwrap();
    let f = d.join("cut_2.hdf5");
    std::fs::write(&f, &good[..good.len() / 3]).unwrap();
    assert!(open(&f, Format::Pysph).unwrap().load(0).is_err());
}
