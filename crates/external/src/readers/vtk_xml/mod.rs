//! VTK XML PolyData and UnstructuredGrid (`.vtp`, `.vtu`), and `.pvd`
//! collections.
//!
//! Needs: `<Points>` (one 3-component DataArray) and a point array of the
//! velocity (see [`super::names`]). Reads every `<Piece>` (concatenated),
//! the point arrays of `<PointData>`, and the time from a FieldData array
//! `TimeValue` (roughbed, SPHinXsys). DataArray `format` ascii, binary
//! (base64; the header and the data encoded together or, as VTK writes
//! them, separately) and appended (`<AppendedData encoding="raw">` or
//! `"base64"`, with `offset`s); `header_type` UInt32 (default) or UInt64;
//! `compressor="vtkZLibDataCompressor"` (block header: number of blocks,
//! block size, last block size, compressed sizes); Int8…UInt64, Float32,
//! Float64; `byte_order` LittleEndian or BigEndian.
//!
//! A `.pvd` gives the files (paths relative to the `.pvd`) and their times
//! (`timestep`); several DataSets of one timestep (`part`) are bodies of one
//! snapshot, merged on load.
//!
//! This module reads the XML (the file, its pieces and arrays, the
//! collection); `binary.rs` decodes the binary and appended blocks.

use std::path::{Path, PathBuf};

use super::{assemble, malformed, read_bytes, KindHint, Named};
use crate::snapshot::{Entry, ReadError, Series, Snapshot};
use crate::Format;

mod binary;

pub(crate) use binary::Scalar;
use binary::{split_appended, FileInfo};

fn describe(node: roxmltree::Node) -> String {
    match node.attribute("Name") {
        Some(n) => format!("<DataArray Name=\"{n}\">"),
        None => "<DataArray>".into(),
    }
}

/// The values of one `<DataArray>`.
fn data_array(info: &FileInfo, node: roxmltree::Node) -> Result<Named, ReadError> {
    let place = describe(node);
    let ty_s = node.attribute("type").unwrap_or("");
    let ty = Scalar::parse(ty_s).ok_or_else(|| {
        malformed(
            info.path,
            &place,
            format!("type '{ty_s}' is not a numeric type"),
        )
    })?;
    let comps: usize = match node.attribute("NumberOfComponents") {
        None => 1,
        Some(s) => s
            .trim()
            .parse()
            .ok()
            .filter(|&c| c > 0)
            .ok_or_else(|| malformed(info.path, &place, format!("NumberOfComponents '{s}'")))?,
    };
    let name = node.attribute("Name").unwrap_or("").to_string();
    let format = node.attribute("format").unwrap_or("ascii");
    let data = match format {
        "ascii" => {
            let text = node.text().unwrap_or("");
            let mut v = Vec::new();
            for (k, tok) in text.split_ascii_whitespace().enumerate() {
                v.push(super::parse_num(tok).ok_or_else(|| {
                    malformed(
                        info.path,
                        &place,
                        format!("value {k} '{tok}' is not a number"),
                    )
                })?);
            }
            v
        }
        "binary" => {
            let text = node.text().unwrap_or("").as_bytes();
            let bytes = info.unpack_b64(text, &place)?;
            ty.decode(&bytes, info.big)
        }
        "appended" => {
            let (app, base64) = info.appended.ok_or_else(|| {
                malformed(
                    info.path,
                    &place,
                    "format appended, but the file has no <AppendedData>",
                )
            })?;
            let off_s = node.attribute("offset").unwrap_or("");
            let off: usize = off_s.trim().parse().map_err(|_| {
                malformed(
                    info.path,
                    &place,
                    format!("offset '{off_s}' is not a byte offset"),
                )
            })?;
            let from = app.get(off..).ok_or_else(|| {
                malformed(
                    info.path,
                    &place,
                    format!(
                        "truncated binary block: offset {off} past the {} appended bytes",
                        app.len()
                    ),
                )
            })?;
            let bytes = if base64 {
                info.appended_b64(from, &place)?
            } else {
                info.unpack(from, &place)?.0
            };
            ty.decode(&bytes, info.big)
        }
        f => {
            return Err(malformed(
                info.path,
                &place,
                format!("format '{f}' (known: ascii, binary, appended)"),
            ))
        }
    };
    if data.len() % comps != 0 {
        return Err(malformed(
            info.path,
            &place,
            format!(
                "{} values are not a whole number of {comps}-component tuples",
                data.len()
            ),
        ));
    }
    Ok(Named { name, comps, data })
}

/// Read one `.vtp` / `.vtu` file; `bodies`: the series is one file per
/// body, so a file without a kind array or a piece name takes its body name
/// from the file name.
pub fn load(path: &Path, bodies: bool) -> Result<Snapshot, ReadError> {
    let bytes = read_bytes(path)?;
    let (doc_bytes, app) = split_appended(&bytes);
    let text = std::str::from_utf8(&doc_bytes).map_err(|e| {
        malformed(
            path,
            format!("byte {}", e.valid_up_to()),
            "not UTF-8 XML outside <AppendedData>",
        )
    })?;
    let doc = parse_xml(path, text)?;
    let root = doc.root_element();
    if root.tag_name().name() != "VTKFile" {
        return Err(malformed(
            path,
            format!("<{}>", root.tag_name().name()),
            "not a VTK XML file (root element is not <VTKFile>)",
        ));
    }
    let ftype = root.attribute("type").unwrap_or("");
    if ftype != "PolyData" && ftype != "UnstructuredGrid" {
        return Err(malformed(
            path,
            "<VTKFile>",
            format!("type '{ftype}': particles are read from PolyData or UnstructuredGrid"),
        ));
    }
    let big = root.attribute("byte_order") == Some("BigEndian");
    let header = match root.attribute("header_type") {
        None | Some("UInt32") => Scalar::U32,
        Some("UInt64") => Scalar::U64,
        Some(h) => {
            return Err(malformed(
                path,
                "<VTKFile>",
                format!("header_type '{h}' (known: UInt32, UInt64)"),
            ))
        }
    };
    let zlib = match root.attribute("compressor") {
        None | Some("") => false,
        Some("vtkZLibDataCompressor") => true,
        Some(c) => {
            return Err(malformed(
                path,
                "<VTKFile>",
                format!("compressor '{c}' (known: vtkZLibDataCompressor); rewrite the file uncompressed or zlib-compressed"),
            ))
        }
    };
    let info = FileInfo {
        path,
        big,
        header,
        zlib,
        appended: app.map(|(a, b, enc)| (&bytes[a..b], enc)),
    };
    let dataset = root
        .children()
        .find(|c| c.is_element() && c.tag_name().name() == ftype)
        .ok_or_else(|| malformed(path, "<VTKFile>", format!("no <{ftype}> element")))?;
    // time: FieldData TimeValue (under the dataset or the file)
    let mut time = None;
    for fd in root
        .descendants()
        .filter(|n| n.is_element() && n.tag_name().name() == "FieldData")
    {
        for da in fd
            .children()
            .filter(|n| n.is_element() && n.tag_name().name() == "DataArray")
        {
            if da
                .attribute("Name")
                .is_some_and(|n| n.eq_ignore_ascii_case("TimeValue"))
            {
                let a = data_array(&info, da)?;
                time = a.data.first().copied();
            }
        }
    }
    let mut points = Named {
        name: "Points".into(),
        comps: 3,
        data: vec![],
    };
    let mut arrays: Vec<Named> = Vec::new();
    let mut body = None;
    let pieces: Vec<_> = dataset
        .children()
        .filter(|c| c.is_element() && c.tag_name().name() == "Piece")
        .collect();
    if pieces.is_empty() {
        return Err(malformed(path, format!("<{ftype}>"), "no <Piece>"));
    }
    for (pi, piece) in pieces.iter().enumerate() {
        let place = format!("<Piece> {pi}");
        if body.is_none() {
            body = piece.attribute("Name").map(|s| s.trim().to_string());
        }
        let np_s = piece.attribute("NumberOfPoints").unwrap_or("");
        let np: usize = np_s
            .trim()
            .parse()
            .map_err(|_| malformed(path, &place, format!("NumberOfPoints '{np_s}'")))?;
        let pts = piece
            .children()
            .find(|c| c.is_element() && c.tag_name().name() == "Points")
            .and_then(|p| {
                p.children()
                    .find(|c| c.is_element() && c.tag_name().name() == "DataArray")
            })
            .ok_or_else(|| ReadError::Missing {
                path: path.to_path_buf(),
                needed: format!("positions: {place} has no <Points><DataArray>"),
            })?;
        let p = data_array(&info, pts)?;
        if p.comps != 3 || p.data.len() != 3 * np {
            return Err(malformed(
                path,
                format!("{place} <Points>"),
                format!(
                    "{} values of {} components for NumberOfPoints = {np} (3 components each)",
                    p.data.len(),
                    p.comps
                ),
            ));
        }
        points.data.extend_from_slice(&p.data);
        let mut here: Vec<Named> = Vec::new();
        if let Some(pd) = piece
            .children()
            .find(|c| c.is_element() && c.tag_name().name() == "PointData")
        {
            for da in pd
                .children()
                .filter(|n| n.is_element() && n.tag_name().name() == "DataArray")
            {
                let a = data_array(&info, da)?;
                if a.data.len() != a.comps * np {
                    return Err(malformed(
                        path,
                        format!("{place} {}", describe(da)),
                        format!(
                            "{} values for {np} points of {} components",
                            a.data.len(),
                            a.comps
                        ),
                    ));
                }
                here.push(a);
            }
        }
        if pi == 0 {
            arrays = here;
        } else {
            // keep the arrays every piece has
            let mut kept = Vec::new();
            for mut a in arrays.drain(..) {
                if let Some(b) = here.iter().find(|b| b.name == a.name && b.comps == a.comps) {
                    a.data.extend_from_slice(&b.data);
                    kept.push(a);
                }
            }
            arrays = kept;
        }
    }
    let hint = match body.filter(|b| !b.is_empty()) {
        Some(b) => KindHint::Body(b),
        // SPHinXsys' VTK-library writer names no piece, only the file:
        // WaterBody_0000100.vtp
        None if bodies => {
            let label = body_label(path);
            if label.is_empty() {
                KindHint::None
            } else {
                KindHint::Body(label)
            }
        }
        None => KindHint::None,
    };
    assemble(path, "<PointData>", time, &points, arrays, hint)
}

/// The body name of a file of a one-file-per-body series: its prefix
/// without the part all bodies share up to an underscore (PySPH's
/// `film_fluid_100.vtu` and `film_wall_100.vtu` → `fluid`, `wall`;
/// SPHinXsys' `WaterBody_0001.vtp` → `WaterBody`).
fn body_label(path: &Path) -> String {
    let own = super::prefix_of(path);
    let mut common = own.clone();
    for other in super::sibling_bodies(path) {
        let o = super::prefix_of(&other);
        let n = common
            .bytes()
            .zip(o.bytes())
            .take_while(|(a, b)| a == b)
            .count();
        common.truncate(n);
    }
    let cut = common.rfind('_').map_or(0, |i| i + 1);
    own.get(cut..)
        .unwrap_or("")
        .trim_end_matches(['_', '-', '.'])
        .to_string()
}

/// The XML document of `text`, read from `path`; a parse error names its
/// line and column.
fn parse_xml<'a>(path: &Path, text: &'a str) -> Result<roxmltree::Document<'a>, ReadError> {
    roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        malformed(
            path,
            format!("line {}, column {}", p.row, p.col),
            format!("XML: {e}"),
        )
    })
}

/// The snapshots of a `.pvd` collection.
pub fn open_pvd(path: &Path) -> Result<Series, ReadError> {
    let bytes = read_bytes(path)?;
    let text = String::from_utf8(bytes).map_err(|_| malformed(path, "byte 0", "not UTF-8 XML"))?;
    let doc = parse_xml(path, &text)?;
    let root = doc.root_element();
    if root.attribute("type") != Some("Collection") {
        return Err(malformed(
            path,
            "<VTKFile>",
            "not a ParaView collection (type=\"Collection\")",
        ));
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut rows: Vec<(Option<f64>, PathBuf, usize)> = Vec::new();
    for (k, ds) in root
        .descendants()
        .filter(|n| n.is_element() && n.tag_name().name() == "DataSet")
        .enumerate()
    {
        let line = doc.text_pos_at(ds.range().start).row;
        let file = ds.attribute("file").ok_or_else(|| ReadError::Missing {
            path: path.to_path_buf(),
            needed: format!("file attribute of <DataSet> at line {line}"),
        })?;
        let t =
            match ds.attribute("timestep") {
                None => None,
                Some(s) => Some(super::parse_num(s).filter(|v| v.is_finite()).ok_or_else(
                    || {
                        malformed(
                            path,
                            format!("line {line}"),
                            format!("timestep '{s}' is not a number"),
                        )
                    },
                )?),
            };
        let p = PathBuf::from(file);
        let p = if p.is_absolute() { p } else { dir.join(p) };
        rows.push((t, p, k));
    }
    if rows.is_empty() {
        return Err(ReadError::Input(format!(
            "{}: the collection lists no DataSet",
            path.display()
        )));
    }
    let mut notes = vec![format!("times from the collection {}", path.display())];
    // several parts of one timestep: bodies of one snapshot
    let mut entries: Vec<Entry> = Vec::new();
    let mut merged = false;
    rows.sort_by(|a, b| match (a.0, b.0) {
        (Some(x), Some(y)) => x.total_cmp(&y).then(a.2.cmp(&b.2)),
        _ => a.2.cmp(&b.2),
    });
    for (t, p, _) in rows {
        if let (Some(last), Some(t)) = (entries.last(), t) {
            if last.time == Some(t) {
                merged = true;
                continue;
            }
        }
        entries.push(Entry {
            path: p,
            index: 0,
            time: t,
        });
    }
    if merged {
        notes.insert(
            0,
            format!(
                "{} the parts of each timestep of {}",
                super::BODIES_NOTE,
                path.display()
            ),
        );
    }
    Ok(Series {
        format: Format::Vtk,
        entries,
        notes,
    })
}
