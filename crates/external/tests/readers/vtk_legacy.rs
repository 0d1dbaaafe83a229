//! Legacy VTK as DualSPHysics writes it, ASCII and binary, with the times
//! of its RunPARTs.csv, and a truncated file.

use external::readers::require_time;
use external::{open, Format, ReadError};

use crate::{count, scratch};

/// A legacy file in DualSPHysics' layout (JSpVtkData::SaveVtk).
pub(crate) fn legacy(binary: bool) -> Vec<u8> {
    let pos = [[0.0f32, 0.0, 0.1], [0.1, 0.0, 0.2], [0.2, 0.0, 0.3]];
    let vel = [[1.0f32, 0.0, 0.0], [2.0, 0.0, 0.5], [0.0, 0.0, 0.0]];
    let idp = [0i32, 1, 2];
    let rhop = [1000.0f32, 1001.0, 1002.0];
    let ty = [3i16, 3, 0];
    let mut s: Vec<u8> = Vec::new();
    s.extend(b"# vtk DataFile Version 3.0\nvtk output\n");
    s.extend(if binary {
        &b"BINARY\n"[..]
    } else {
        &b"ASCII\n"[..]
    });
    s.extend(b"DATASET POLYDATA\nPOINTS 3 float\n");
    // one array: big-endian values (binary) or space-separated text, then a newline
    let put = |s: &mut Vec<u8>, be: Vec<u8>, text: String| {
        s.extend(if binary { be } else { text.into_bytes() });
        s.push(b'\n');
    };
    let f32s = |s: &mut Vec<u8>, v: &[f32]| {
        let be = v.iter().flat_map(|x| x.to_be_bytes()).collect();
        put(s, be, v.iter().map(|x| format!("{x} ")).collect());
    };
    let i32s = |s: &mut Vec<u8>, v: &[i32]| {
        let be = v.iter().flat_map(|x| x.to_be_bytes()).collect();
        put(s, be, v.iter().map(|x| format!("{x} ")).collect());
    };
    f32s(&mut s, &pos.concat());
    s.extend(b"VERTICES 3 6\n");
    i32s(&mut s, &[1, 0, 1, 1, 1, 2]);
    s.extend(b"POINT_DATA 3\nSCALARS Idp int\nLOOKUP_TABLE default\n");
    i32s(&mut s, &idp);
    s.extend(b"FIELD FieldData 3\nVel 3 3 float\n");
    f32s(&mut s, &vel.concat());
    s.extend(b"Rhop 1 3 float\n");
    f32s(&mut s, &rhop);
    s.extend(b"Type 1 3 short\n");
    let be = ty.iter().flat_map(|x| x.to_be_bytes()).collect();
    put(&mut s, be, ty.iter().map(|x| format!("{x} ")).collect());
    s
}

#[test]
fn legacy_vtk_ascii_and_binary_with_dualsphysics_times() {
    let root = scratch("legacy");
    let parts = root.join("particles");
    std::fs::create_dir_all(&parts).unwrap();
    for binary in [false, true] {
        let f = parts.join(format!("PartFluid_{:04}.vtk", binary as u8));
        std::fs::write(&f, legacy(binary)).unwrap();
        let snap = open(&f, Format::Auto).unwrap().load(0).unwrap();
        assert_eq!(snap.len(), 3);
        for (z, want) in snap.pos[2].iter().zip([0.1, 0.2, 0.3]) {
            assert!((z - want).abs() < 1e-7, "{:?}", snap.pos[2]);
        }
        assert_eq!(snap.vel[0], vec![1.0, 2.0, 0.0]);
        assert_eq!(snap.vel[2], vec![0.0, 0.5, 0.0]);
        assert_eq!(snap.fields["rho"], vec![1000.0, 1001.0, 1002.0]);
        assert_eq!(count(&snap, "fluid"), 2);
        assert_eq!(count(&snap, "bound-fixed"), 1);
        assert_eq!(snap.time, None);
    }
    // no times anywhere: the study's error names the ways to give one
    let s = open(&parts, Format::Auto).unwrap();
    let snap = s.load(0).unwrap();
    let e = require_time(&s, &snap).unwrap_err();
    assert!(
        matches!(e, ReadError::Missing { .. }) && e.to_string().contains("RunPARTs.csv"),
        "{e}"
    );
    // DualSPHysics' RunPARTs.csv in the run's output directory
    std::fs::write(
        root.join("RunPARTs.csv"),
        "Part;TimeStep [s];Steps;Npok\n0;0.000000;0;3\n1;0.050000;120;3\n",
    )
    .unwrap();
    let s = open(&parts, Format::Auto).unwrap();
    let t: Vec<Option<f64>> = s.entries.iter().map(|e| e.time).collect();
    assert_eq!(t, vec![Some(0.0), Some(0.05)]);
    assert_eq!(s.load(1).unwrap().time, Some(0.05));
    let one = open(&parts.join("PartFluid_0001.vtk"), Format::Auto).unwrap();
    assert_eq!(one.entries[0].time, Some(0.05));
    assert!(
        s.notes.iter().any(|n| n.contains("RunPARTs.csv")),
        "{:?}",
        s.notes
    );
}

#[test]
fn legacy_vtk_truncated_is_refused() {
    let d = scratch("legacy-cut");
    let mut b = legacy(true);
    b.truncate(b.len() - 4);
    let f = d.join("PartFluid_0000.vtk");
    std::fs::write(&f, b).unwrap();
    let e = open(&f, Format::Vtk).unwrap().load(0).unwrap_err();
    assert!(
        e.to_string().contains("truncated binary block") && e.to_string().contains("Type"),
        "{e}"
    );
}
