//! The snapshot readers on files whose contents are known: roughbed's own
//! output (a real run, and the writer called on a known particle set),
//! hand-made VTK XML in every encoding, legacy VTK as DualSPHysics writes
//! it, CSV in both layouts, SPHysics2D PART files, PySPH .npz and .hdf5
//! (written by numpy/h5py in PySPH's layout, tests/fixtures/handmade/pysph/
//! make.py), and the refusals.

//!
//! One module per format, as in `src/readers/`; here the helpers they
//! share, the detection of a path's format and the damaged files of every
//! format.

use std::path::{Path, PathBuf};

use external::{open, Format, Snapshot};

mod csv;
mod pysph;
mod roughbed;
mod sphysics2d;
mod vtk_legacy;
mod vtk_xml;

use vtk_legacy::legacy;
use vtk_xml::{known, vtp, Enc};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/handmade")
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("roughbed-readers-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn count(s: &Snapshot, label: &str) -> usize {
    let Some(k) = s.kind_labels.iter().position(|l| l == label) else {
        return 0;
    };
    s.kind.iter().filter(|&&x| x as usize == k).count()
}

// ------------------------------------------------------------- detection

#[test]
fn unknown_paths_are_refused() {
    let d = scratch("detect");
    let e = open(&d.join("missing.vtp"), Format::Auto).unwrap_err();
    assert!(e.to_string().contains("no such file"), "{e}");
    let e = open(&d, Format::Auto).unwrap_err();
    assert!(e.to_string().contains("no snapshot files"), "{e}");
    let f = d.join("notes.dat");
    std::fs::write(&f, "x").unwrap();
    let e = open(&f, Format::Auto).unwrap_err();
    assert!(e.to_string().contains("--format"), "{e}");
}

// ------------------------------------------------------------ no panics

/// Damaged files of every format (cut at many places, bytes overwritten)
/// give an error or a snapshot, never a panic.
#[test]
fn damaged_files_never_panic() {
    let d = scratch("damage");
    let k = known();
    let mut samples: Vec<(String, Vec<u8>)> = Vec::new();
    for (i, enc) in [
        Enc::Ascii,
        Enc::Separate,
        Enc::AppendedRaw,
        Enc::AppendedB64,
        Enc::Zlib,
    ]
    .into_iter()
    .enumerate()
    {
        samples.push((format!("x_{i}.vtp"), vtp(&k, enc, i % 2 == 0, false)));
    }
    samples.push(("l_1.vtk".into(), legacy(true)));
    samples.push(("l_2.vtk".into(), legacy(false)));
    for name in ["fluid_7.npz", "fluid_7_compressed.npz", "fluid_7.hdf5"] {
        samples.push((
            name.into(),
            std::fs::read(fixtures().join("pysph").join(name)).unwrap(),
        ));
    }
    samples.push((
        "c_1.csv".into(),
        b"x,z,u,w,kind,t\n1,2,3,4,0,0.5\n5,6,7,8,1,0.5\n".to_vec(),
    ));
    let mut tried = 0;
    for (name, good) in &samples {
        let f = d.join(name);
        let step = (good.len() / 60).max(1);
        for cut in (0..good.len()).step_by(step) {
            for variant in 0..3 {
                let mut b = good.clone();
                match variant {
                    0 => b.truncate(cut),
                    1 => b[cut] ^= 0xff,
                    _ => b[cut] = b'9',
                }
                std::fs::write(&f, &b).unwrap();
                if let Ok(s) = open(&f, Format::Auto) {
                    let _ = s.load(0);
                }
                tried += 1;
            }
        }
    }
    assert!(tried > 1000, "{tried}");
}
