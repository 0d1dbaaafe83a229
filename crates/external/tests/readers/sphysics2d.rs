//! SPHysics2D PART files with their INDAT and DT, and the refusals.

use std::path::Path;

use external::{open, Format, ReadError};

use crate::{count, scratch};

fn write_sphysics(d: &Path, np: usize, nb: usize) {
    let mut indat: Vec<String> = (1..=40).map(|i| format!("  {i}")).collect();
    indat[25] = format!("          {np}");
    indat[26] = format!("          {nb}");
    indat[27] = format!("          {nb}");
    std::fs::write(d.join("INDAT"), indat.join("\n") + "\n").unwrap();
    std::fs::write(
        d.join("DT"),
        " time dt1 dt2 dt_new\n  0.10000523      1.0E-4 1.0E-4 1.0E-4\n  0.20000111      1.0E-4 1.0E-4 1.0E-4\n  0.30000000 1 1 1\n",
    )
    .unwrap();
    for k in 1..=2 {
        let mut s = String::new();
        for i in 0..np {
            let v = [
                0.01 * i as f64,
                0.002 * i as f64,
                k as f64 * 0.1 + i as f64,
                -0.001,
                1000.0 + i as f64,
                9.81,
                4e-4,
            ];
            for x in v {
                s.push_str(&format!("{x:16.8E}"));
            }
            s.push('\n');
        }
        std::fs::write(d.join(format!("PART_{k:04}")), s).unwrap();
    }
    std::fs::write(d.join("EPART"), "").unwrap();
}

#[test]
fn sphysics2d_parts_with_indat_and_dt() {
    let d = scratch("sphysics");
    write_sphysics(&d, 5, 2);
    let s = open(&d, Format::Auto).unwrap();
    assert_eq!(s.format, Format::Sphysics2d);
    let times: Vec<Option<f64>> = s.entries.iter().map(|e| e.time).collect();
    assert_eq!(times, vec![Some(0.10000523), Some(0.20000111)]);
    let snap = s.load(1).unwrap();
    assert_eq!(snap.len(), 5);
    assert_eq!(count(&snap, "boundary"), 2);
    assert_eq!(count(&snap, "fluid"), 3);
    assert_eq!(snap.kind[0], snap.kind[1]);
    assert!((snap.vel[0][3] - 3.2).abs() < 1e-7);
    assert!((snap.pos[2][4] - 0.008).abs() < 1e-9);
    assert_eq!(snap.fields["mass"][0], 4e-4);
    assert_eq!(snap.time, Some(0.20000111));
    // a single PART file is told by its name
    let one = open(&d.join("PART_0002"), Format::Auto).unwrap();
    assert_eq!(one.format, Format::Sphysics2d);
    assert_eq!(one.entries[0].time, Some(0.20000111));
}

#[test]
fn sphysics2d_refusals() {
    let d = scratch("sphysics-bad");
    write_sphysics(&d, 5, 2);
    std::fs::remove_file(d.join("INDAT")).unwrap();
    let e = open(&d, Format::Sphysics2d).unwrap_err();
    assert!(
        matches!(e, ReadError::Missing { .. }) && e.to_string().contains("INDAT"),
        "{e}"
    );
    write_sphysics(&d, 6, 2);
    std::fs::write(d.join("PART_0001"), "  0.1 0.2 0.3\n").unwrap();
    let e = open(&d, Format::Sphysics2d).unwrap().load(0).unwrap_err();
    assert!(
        e.to_string().contains("line 1") && e.to_string().contains("7 numbers"),
        "{e}"
    );
    write_sphysics(&d, 6, 2);
    let mut text = std::fs::read_to_string(d.join("INDAT")).unwrap();
    text = text.replacen("          6\n", "          7\n", 1);
    std::fs::write(d.join("INDAT"), text).unwrap();
    let e = open(&d, Format::Sphysics2d).unwrap().load(0).unwrap_err();
    assert!(e.to_string().contains("np = 7"), "{e}");
}
