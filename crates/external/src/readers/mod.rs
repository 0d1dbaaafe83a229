//! The readers, one module per format; [`open`] finds the snapshots of a
//! path and [`Series::load`] reads one.
//!
//! Every reader names what it needs (positions, velocities, the kinds, a
//! time) and refuses a file without positions or velocities with a
//! [`ReadError`] that names the file, the place and the missing field. A
//! file without a time is read (`time: None`); [`require_time`] turns that
//! into the error the study shows.
//!
//! Array names are matched case-insensitively against the spellings of the
//! codes that write them (see [`names`]): velocity `velocity` (roughbed),
//! `Vel` (DualSPHysics), `Velocity` (SPHinXsys), `U`; density `density`,
//! `Rhop`, `Density`, `rho`; pressure `pressure`, `Press`, `Pressure`, `p`;
//! mass `mass`, `Mass`, `m`.

use std::path::Path;

use crate::snapshot::{Entry, ReadError, Series, Snapshot};

mod arrays;
pub mod csv;
mod files;
pub mod pickle;
pub mod pysph;
pub mod sphysics2d;
pub mod vtk_legacy;
pub mod vtk_xml;

pub(crate) use arrays::{
    assemble, dualsphysics_type, kinds_from_codes, malformed, parse_num, read_bytes, roughbed_kind,
    KindHint, Named,
};
pub(crate) use files::{
    ext_of, number_in_name, numbered_series_single, prefix_of, sibling_bodies, sort_numbered,
};
use files::{file_name, is_sphysics_part, open_dir};

/// The snapshot formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Told from the path: extensions, file names, a `.pvd`.
    Auto,
    /// VTK: XML PolyData / UnstructuredGrid (`.vtp`, `.vtu`) with a
    /// `.pvd` collection, or legacy `.vtk`.
    Vtk,
    /// CSV with a header row.
    Csv,
    /// SPHysics2D `PART_nnnn` files.
    Sphysics2d,
    /// PySPH `.npz` / `.hdf5` output.
    Pysph,
}

/// The array and column names each quantity goes by, lower case.
pub mod names {
    /// Velocity vectors.
    pub const VELOCITY: &[&str] = &["velocity", "vel", "u"];
    /// Density.
    pub const DENSITY: &[&str] = &["density", "rhop", "rho"];
    /// Pressure.
    pub const PRESSURE: &[&str] = &["pressure", "press", "p"];
    /// Mass.
    pub const MASS: &[&str] = &["mass", "m"];
}

/// The note that marks a series whose snapshots are one file per body
/// (SPHinXsys, DualSPHysics' PartFluid/PartBound): [`Series::load`] then
/// merges the files of the same number.
pub(crate) const BODIES_NOTE: &str = "one file per body and snapshot: the bodies merged are";

/// The snapshots at `path` (a file, a `.pvd`, a directory) in `format`.
pub fn open(path: &Path, format: Format) -> Result<Series, ReadError> {
    if !path.exists() {
        return Err(ReadError::Input(format!(
            "{}: no such file or directory",
            path.display()
        )));
    }
    if path.is_dir() {
        return open_dir(path, format);
    }
    let fmt = match format {
        Format::Auto => detect_file(path)?,
        f => f,
    };
    match fmt {
        Format::Vtk => {
            if ext_of(path) == "pvd" {
                vtk_xml::open_pvd(path)
            } else {
                let mut s = single(path, Format::Vtk, vec![]);
                if ext_of(path) == "vtk" {
                    vtk_legacy::attach_times(path.parent().unwrap_or(Path::new(".")), &mut s);
                }
                Ok(s)
            }
        }
        Format::Csv => csv::open_file(path),
        Format::Sphysics2d => sphysics2d::open_files(
            path.parent().unwrap_or(Path::new(".")),
            vec![path.to_path_buf()],
        ),
        Format::Pysph => Ok(single(path, Format::Pysph, vec![])),
        Format::Auto => unreachable_auto(path),
    }
}

fn unreachable_auto(path: &Path) -> Result<Series, ReadError> {
    Err(ReadError::Input(format!(
        "{}: the format cannot be told from the name; pass --format",
        path.display()
    )))
}

fn single(path: &Path, format: Format, notes: Vec<String>) -> Series {
    Series {
        format,
        entries: vec![Entry {
            path: path.to_path_buf(),
            index: 0,
            time: None,
        }],
        notes,
    }
}

fn detect_file(path: &Path) -> Result<Format, ReadError> {
    let name = file_name(path);
    if is_sphysics_part(&name) {
        return Ok(Format::Sphysics2d);
    }
    match ext_of(path).as_str() {
        "pvd" | "vtp" | "vtu" | "vtk" => Ok(Format::Vtk),
        "csv" | "txt" => Ok(Format::Csv),
        "npz" | "hdf5" | "h5" => Ok(Format::Pysph),
        _ => Err(ReadError::Input(format!(
            "{}: the format cannot be told from the name (known: .pvd, .vtp, .vtu, .vtk, .csv, PART_nnnn, .npz, .hdf5); pass --format",
            path.display()
        ))),
    }
}

impl Series {
    /// Read snapshot `i` of the series. The snapshot's time is the file's
    /// own (a VTK `TimeValue`, PySPH's `t`) and, where the file has none,
    /// the series index's (a `.pvd`, SPHysics2D's `DT`, DualSPHysics'
    /// `RunPARTs.csv`).
    pub fn load(&self, i: usize) -> Result<Snapshot, ReadError> {
        let e = self.entries.get(i).ok_or_else(|| {
            ReadError::Input(format!(
                "snapshot {i} asked for, the series has {}",
                self.entries.len()
            ))
        })?;
        let mut snap = match self.format {
            Format::Vtk => {
                let bodies = self.notes.iter().any(|n| n.starts_with(BODIES_NOTE));
                let mut s = load_vtk(&e.path, bodies)?;
                if bodies {
                    for other in sibling_bodies(&e.path) {
                        let o = load_vtk(&other, true)?;
                        merge(&mut s, o);
                    }
                }
                s
            }
            Format::Csv => csv::load(&e.path, e.index)?,
            Format::Sphysics2d => sphysics2d::load(&e.path)?,
            Format::Pysph => pysph::load(&e.path)?,
            Format::Auto => match detect_file(&e.path)? {
                Format::Vtk => load_vtk(&e.path, false)?,
                Format::Csv => csv::load(&e.path, e.index)?,
                Format::Sphysics2d => sphysics2d::load(&e.path)?,
                _ => pysph::load(&e.path)?,
            },
        };
        if snap.time.is_none() {
            snap.time = e.time;
        }
        Ok(snap)
    }
}

fn load_vtk(path: &Path, bodies: bool) -> Result<Snapshot, ReadError> {
    if ext_of(path) == "vtk" {
        vtk_legacy::load(path)
    } else {
        vtk_xml::load(path, bodies)
    }
}

/// Append snapshot `b` to `a` (one more body); the kinds are relabelled.
fn merge(a: &mut Snapshot, b: Snapshot) {
    let n_b = b.len();
    let n_a = a.len();
    for k in 0..3 {
        a.pos[k].extend_from_slice(&b.pos[k]);
        a.vel[k].extend_from_slice(&b.vel[k]);
    }
    for &k in &b.kind {
        let label = b.kind_labels.get(k as usize).cloned().unwrap_or_default();
        let idx = match a.kind_labels.iter().position(|l| *l == label) {
            Some(i) => i,
            None => {
                a.kind_labels.push(label);
                a.kind_labels.len() - 1
            }
        };
        a.kind.push(idx as u16);
    }
    if a.kind_source != b.kind_source {
        a.kind_source = format!("{}; {}", a.kind_source, b.kind_source);
    }
    // fields: keep those both have, padded with NaN where one lacks it
    // each name once: a field both bodies carry is joined once, not twice
    let names: std::collections::BTreeSet<String> =
        a.fields.keys().chain(b.fields.keys()).cloned().collect();
    for name in names {
        let va = a
            .fields
            .remove(&name)
            .unwrap_or_else(|| vec![f64::NAN; n_a]);
        let vb = b
            .fields
            .get(&name)
            .cloned()
            .unwrap_or_else(|| vec![f64::NAN; n_b]);
        let mut v = va;
        v.extend(vb);
        a.fields.insert(name, v);
    }
    if a.time.is_none() {
        a.time = b.time;
    }
}

/// The time of a snapshot, or the error that says where a time could come
/// from for the series' format.
pub fn require_time(series: &Series, snap: &Snapshot) -> Result<f64, ReadError> {
    if let Some(t) = snap.time {
        if t.is_finite() {
            return Ok(t);
        }
    }
    let how = match series.format {
        Format::Vtk | Format::Auto => {
            "time: a .pvd collection (DataSet timestep), a FieldData array TimeValue, or DualSPHysics' RunPARTs.csv (Part, TimeStep) beside the files"
        }
        Format::Csv => "time: a column time or t",
        Format::Sphysics2d => "time: the DT file beside the PART files (one row per PART)",
        Format::Pysph => "time: solver_data t",
    };
    Err(ReadError::Missing {
        path: snap.source.clone(),
        needed: how.into(),
    })
}
