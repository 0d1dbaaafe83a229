//! Hand-made VTK XML: the known particles in every encoding, byte order
//! and header type, truncated and incomplete files, one file per body.

use std::io::Write;

use base64::Engine;
use external::{open, Format, ReadError, Snapshot};

use crate::{count, scratch};

/// Five particles with known values.
pub(crate) struct Known {
    pts: Vec<f64>,
    vel: Vec<f64>,
    rho: Vec<f64>,
    kind: Vec<u8>,
}

pub(crate) fn known() -> Known {
    let n = 5;
    Known {
        pts: (0..n)
            .flat_map(|i| [0.1 * i as f64, 0.0, 0.02 * i as f64 - 0.01])
            .collect(),
        vel: (0..n)
            .flat_map(|i| [0.5 + i as f64, 0.0, -0.25 * i as f64])
            .collect(),
        rho: (0..n).map(|i| 998.0 + i as f64 * 0.5).collect(),
        kind: vec![1, 0, 0, 0, 1],
    }
}

#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Enc {
    Ascii,
    /// base64, header and data encoded together
    Together,
    /// base64, header and data encoded separately (as VTK writes)
    Separate,
    AppendedRaw,
    AppendedB64,
    Zlib,
}

fn f64_bytes(v: &[f64], big: bool) -> Vec<u8> {
    v.iter()
        .flat_map(|x| {
            if big {
                x.to_be_bytes()
            } else {
                x.to_le_bytes()
            }
        })
        .collect()
}

fn b64(b: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(b)
}

/// A .vtp of the known particles; `header64`: UInt64 headers; `big`:
/// BigEndian.
pub(crate) fn vtp(k: &Known, enc: Enc, header64: bool, big: bool) -> Vec<u8> {
    let hdr = |n: usize| -> Vec<u8> {
        match (header64, big) {
            (true, false) => (n as u64).to_le_bytes().to_vec(),
            (true, true) => (n as u64).to_be_bytes().to_vec(),
            (false, false) => (n as u32).to_le_bytes().to_vec(),
            (false, true) => (n as u32).to_be_bytes().to_vec(),
        }
    };
    let mut appended: Vec<u8> = Vec::new();
    let mut arr = |name: &str, ty: &str, comps: usize, vals: &[f64], raw: Vec<u8>| -> String {
        let attrs = format!("type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\"");
        match enc {
            Enc::Ascii => {
                let txt: Vec<String> = vals.iter().map(|v| format!("{v:e}")).collect();
                format!(
                    "<DataArray {attrs} format=\"ascii\">\n{}\n</DataArray>\n",
                    txt.join(" ")
                )
            }
            Enc::Together => {
                let mut b = hdr(raw.len());
                b.extend_from_slice(&raw);
                format!(
                    "<DataArray {attrs} format=\"binary\">{}</DataArray>\n",
                    b64(&b)
                )
            }
            Enc::Separate => format!(
                "<DataArray {attrs} format=\"binary\">{}{}</DataArray>\n",
                b64(&hdr(raw.len())),
                b64(&raw)
            ),
            Enc::Zlib => {
                let mut z =
                    flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
                z.write_all(&raw).unwrap();
                let c = z.finish().unwrap();
                let mut h = hdr(1);
                h.extend(hdr(raw.len()));
                h.extend(hdr(raw.len()));
                h.extend(hdr(c.len()));
                format!(
                    "<DataArray {attrs} format=\"binary\">{}{}</DataArray>\n",
                    b64(&h),
                    b64(&c)
                )
            }
            Enc::AppendedRaw | Enc::AppendedB64 => {
                let off = appended.len();
                if enc == Enc::AppendedRaw {
                    appended.extend(hdr(raw.len()));
                    appended.extend(&raw);
                } else {
                    appended.extend(b64(&hdr(raw.len())).bytes());
                    appended.extend(b64(&raw).bytes());
                }
                format!("<DataArray {attrs} format=\"appended\" offset=\"{off}\"/>\n")
            }
        }
    };
    let n = k.rho.len();
    let points = arr("Points", "Float64", 3, &k.pts, f64_bytes(&k.pts, big));
    let time = arr("TimeValue", "Float64", 1, &[0.75], f64_bytes(&[0.75], big));
    let vel = arr("Vel", "Float64", 3, &k.vel, f64_bytes(&k.vel, big));
    let rho = arr("Rhop", "Float64", 1, &k.rho, f64_bytes(&k.rho, big));
    let kinds: Vec<f64> = k.kind.iter().map(|&x| x as f64).collect();
    let kind = arr("kind", "UInt8", 1, &kinds, k.kind.clone());
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"{}\" header_type=\"{}\"{}>\n<PolyData>\n<FieldData>\n{time}</FieldData>\n<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"0\">\n<Points>\n{points}</Points>\n<PointData>\n{vel}{rho}{kind}</PointData>\n</Piece>\n</PolyData>\n",
        if big { "BigEndian" } else { "LittleEndian" },
        if header64 { "UInt64" } else { "UInt32" },
        if enc == Enc::Zlib { " compressor=\"vtkZLibDataCompressor\"" } else { "" },
    )
    .into_bytes();
    if matches!(enc, Enc::AppendedRaw | Enc::AppendedB64) {
        let e = if enc == Enc::AppendedRaw {
            "raw"
        } else {
            "base64"
        };
        s.extend(format!("<AppendedData encoding=\"{e}\">\n_").bytes());
        s.extend(&appended);
        s.extend(b"\n</AppendedData>\n");
    }
    s.extend(b"</VTKFile>\n");
    s
}

fn check_known(snap: &Snapshot, k: &Known) {
    assert_eq!(snap.len(), 5);
    assert_eq!(snap.time, Some(0.75));
    for i in 0..5 {
        for c in 0..3 {
            assert!(
                (snap.pos[c][i] - k.pts[3 * i + c]).abs() < 1e-12,
                "pos {i} {c}"
            );
            assert!(
                (snap.vel[c][i] - k.vel[3 * i + c]).abs() < 1e-12,
                "vel {i} {c}"
            );
        }
        assert!((snap.fields["rho"][i] - k.rho[i]).abs() < 1e-12);
    }
    assert_eq!(count(snap, "fluid"), 3);
    assert_eq!(count(snap, "wall"), 2);
}

#[test]
fn vtk_xml_every_encoding() {
    let k = known();
    let d = scratch("xml");
    for (i, enc) in [
        Enc::Ascii,
        Enc::Together,
        Enc::Separate,
        Enc::AppendedRaw,
        Enc::AppendedB64,
        Enc::Zlib,
    ]
    .into_iter()
    .enumerate()
    {
        for (header64, big) in [(false, false), (true, false), (true, true), (false, true)] {
            let f = d.join(format!("snap_{i}_{header64}_{big}.vtp"));
            std::fs::write(&f, vtp(&k, enc, header64, big)).unwrap();
            let snap = open(&f, Format::Vtk)
                .unwrap()
                .load(0)
                .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            check_known(&snap, &k);
        }
    }
}

#[test]
fn vtk_xml_truncated_binary_block_is_refused() {
    let k = known();
    let d = scratch("trunc");
    // appended raw data cut short
    let mut b = vtp(&k, Enc::AppendedRaw, true, false);
    let tail = b"\n</AppendedData>\n</VTKFile>\n";
    b.truncate(b.len() - tail.len() - 20);
    b.extend_from_slice(tail);
    let f = d.join("cut_1.vtp");
    std::fs::write(&f, &b).unwrap();
    let e = open(&f, Format::Vtk).unwrap().load(0).unwrap_err();
    assert!(matches!(e, ReadError::Malformed { .. }), "{e}");
    assert!(e.to_string().contains("truncated binary block"), "{e}");
    assert!(e.to_string().contains("cut_1.vtp"), "{e}");
    // an inline binary array whose header claims more bytes than it holds
    let s = String::from_utf8(vtp(&k, Enc::Together, false, false)).unwrap();
    let mut raw = 1000u32.to_le_bytes().to_vec();
    raw.extend(f64_bytes(&k.vel, false));
    let bad = s.replacen(
        &s[s.find("Name=\"Vel\"").unwrap()..]
            .split_once('>')
            .unwrap()
            .1
            .split_once('<')
            .unwrap()
            .0
            .to_string(),
        &b64(&raw),
        1,
    );
    let f = d.join("cut_2.vtp");
    std::fs::write(&f, bad).unwrap();
    let e = open(&f, Format::Vtk).unwrap().load(0).unwrap_err();
    assert!(e.to_string().contains("Name=\"Vel\""), "{e}");
}

#[test]
fn vtk_xml_without_velocity_or_points_is_refused() {
    let k = known();
    let d = scratch("novel");
    let s = String::from_utf8(vtp(&k, Enc::Ascii, false, false)).unwrap();
    let f = d.join("a.vtp");
    std::fs::write(&f, s.replace("Name=\"Vel\"", "Name=\"Force\"")).unwrap();
    let e = open(&f, Format::Vtk).unwrap().load(0).unwrap_err();
    assert!(matches!(e, ReadError::Missing { .. }), "{e}");
    assert!(
        e.to_string().contains("velocity") && e.to_string().contains("Force (3)"),
        "{e}"
    );
    let start = s.find("<Points>").unwrap();
    let end = s.find("</Points>").unwrap() + "</Points>".len();
    let f = d.join("b.vtp");
    std::fs::write(&f, format!("{}{}", &s[..start], &s[end..])).unwrap();
    let e = open(&f, Format::Vtk).unwrap().load(0).unwrap_err();
    assert!(
        matches!(e, ReadError::Missing { .. }) && e.to_string().contains("positions"),
        "{e}"
    );
}

/// SPHinXsys: one file per body (no kind array); the bodies of one number
/// are merged, labelled by the piece name.
#[test]
fn one_file_per_body_is_merged() {
    let d = scratch("bodies");
    let body = |name: &str, n: usize, u: f64| {
        let pos: Vec<String> = (0..n).map(|i| format!("{} {} 0", i, 0.5)).collect();
        let vel: Vec<String> = (0..n).map(|_| format!("{u} 0 0")).collect();
        format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n <PolyData>\n<FieldData>\n<DataArray type=\"Float64\"  Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">\n1.500000000\n </DataArray>\n</FieldData>\n  <Piece Name =\"{name}\" NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\">\n   <Points>\n    <DataArray Name=\"Position\" type=\"Float32\"  NumberOfComponents=\"3\" format=\"ascii\">\n    {}\n    </DataArray>\n   </Points>\n   <PointData  Vectors=\"vector\">\n    <DataArray Name=\"Velocity\" type=\"Float32\"  NumberOfComponents=\"3\" format=\"ascii\">\n    {}\n    </DataArray>\n   </PointData>\n  </Piece>\n </PolyData>\n</VTKFile>\n",
            pos.join(" "),
            vel.join(" ")
        )
    };
    for step in ["0000100", "0000200"] {
        std::fs::write(
            d.join(format!("WaterBody_{step}.vtp")),
            body("WaterBody", 4, 0.3),
        )
        .unwrap();
        std::fs::write(
            d.join(format!("WallBoundary_{step}.vtp")),
            body("WallBoundary", 2, 0.0),
        )
        .unwrap();
    }
    let s = open(&d, Format::Auto).unwrap();
    assert_eq!(s.entries.len(), 2, "{:?}", s.entries);
    let snap = s.load(1).unwrap();
    assert_eq!(snap.len(), 6);
    assert_eq!(count(&snap, "WaterBody"), 4);
    assert_eq!(count(&snap, "WallBoundary"), 2);
    assert_eq!(snap.time, Some(1.5));
    // PySPH's dump_vtk names no piece: the files are <run>_<array>_<n>;
    // the label is the array name
    let d = scratch("bodies-pysph");
    for step in [100, 200] {
        let nameless = |n, u| body("X", n, u).replace("<Piece Name =\"X\" ", "<Piece ");
        std::fs::write(d.join(format!("film_fluid_{step}.vtp")), nameless(3, 0.1)).unwrap();
        std::fs::write(d.join(format!("film_wall_{step}.vtp")), nameless(1, 0.0)).unwrap();
    }
    let snap = open(&d, Format::Auto).unwrap().load(0).unwrap();
    assert_eq!(
        (count(&snap, "fluid"), count(&snap, "wall")),
        (3, 1),
        "{:?}",
        snap.kind_labels
    );
}
