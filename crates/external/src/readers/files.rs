//! The snapshot files of a path: names and their numbers, the files of a
//! directory in order, and the series they make (a `.pvd`, numbered files,
//! one file per body, a run directory with its snapshots one level down).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{csv, sphysics2d, vtk_legacy, vtk_xml, Format, BODIES_NOTE};
use crate::snapshot::{Entry, ReadError, Series};

/// Lower-case extension.
pub(crate) fn ext_of(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

pub(super) fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Is `name` a SPHysics2D snapshot (`PART_0001`)?
pub(crate) fn is_sphysics_part(name: &str) -> bool {
    name.strip_prefix("PART_")
        .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
}

/// The number in a file name that orders the snapshots: the last run of
/// digits in the stem (`PartFluid_0012.vtk` → 12, `run_100.npz` → 100).
pub(crate) fn number_in_name(path: &Path) -> Option<u64> {
    let stem = path.file_stem()?.to_string_lossy().into_owned();
    let bytes = stem.as_bytes();
    let end = bytes.iter().rposition(|b| b.is_ascii_digit())? + 1;
    let start = bytes[..end]
        .iter()
        .rposition(|b| !b.is_ascii_digit())
        .map_or(0, |i| i + 1);
    stem.get(start..end)?.parse().ok()
}

/// The prefix of a numbered file name (`WaterBody_0012.vtp` → `WaterBody_`).
pub(crate) fn prefix_of(path: &Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let trimmed = stem.trim_end_matches(|c: char| c.is_ascii_digit());
    trimmed.to_string()
}

/// Files of `dir` sorted by the number in their names, then by name.
pub(crate) fn sort_numbered(files: &mut [PathBuf]) {
    files.sort_by(|a, b| {
        number_in_name(a)
            .cmp(&number_in_name(b))
            .then_with(|| a.file_name().cmp(&b.file_name()))
    });
}

fn list_dir(dir: &Path) -> Result<Vec<PathBuf>, ReadError> {
    let rd = std::fs::read_dir(dir).map_err(|e| ReadError::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    let mut out: Vec<PathBuf> = rd
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file())
        .collect();
    out.sort();
    Ok(out)
}

/// Files that are no snapshots although their extension says CSV:
/// DualSPHysics' run tables.
fn is_run_table(name: &str) -> bool {
    let l = name.to_ascii_lowercase();
    l.starts_with("run") || l.starts_with("partinfo") || l.starts_with("partout") || l == "dt.csv"
}

pub(super) fn open_dir(dir: &Path, format: Format) -> Result<Series, ReadError> {
    let files = list_dir(dir)?;
    let by_ext = |exts: &[&str]| -> Vec<PathBuf> {
        files
            .iter()
            .filter(|p| exts.contains(&ext_of(p).as_str()))
            .cloned()
            .collect()
    };
    let pvd = by_ext(&["pvd"]);
    let xml = by_ext(&["vtp", "vtu"]);
    let legacy = by_ext(&["vtk"]);
    let parts: Vec<PathBuf> = files
        .iter()
        .filter(|p| is_sphysics_part(&file_name(p)))
        .cloned()
        .collect();
    let pysph: Vec<PathBuf> = by_ext(&["npz", "hdf5", "h5"]);
    let csvs: Vec<PathBuf> = by_ext(&["csv"])
        .into_iter()
        .filter(|p| !is_run_table(&file_name(p)))
        .collect();
    let pick_vtk = || -> Result<Series, ReadError> {
        if pvd.len() == 1 {
            return vtk_xml::open_pvd(&pvd[0]);
        }
        if pvd.len() > 1 {
            return Err(ReadError::Input(format!(
                "{}: several .pvd collections ({}); name one",
                dir.display(),
                pvd.iter()
                    .map(|p| file_name(p))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        if !xml.is_empty() {
            return Ok(numbered_series(dir, xml.clone(), Format::Vtk));
        }
        if !legacy.is_empty() {
            let mut s = numbered_series(dir, legacy.clone(), Format::Vtk);
            vtk_legacy::attach_times(dir, &mut s);
            return Ok(s);
        }
        Err(no_files(dir, "VTK (.pvd, .vtp, .vtu, .vtk)"))
    };
    let found = match format {
        Format::Vtk => pick_vtk(),
        Format::Sphysics2d => {
            if parts.is_empty() {
                Err(no_files(dir, "SPHysics2D (PART_nnnn)"))
            } else {
                sphysics2d::open_files(dir, parts)
            }
        }
        Format::Pysph => {
            if pysph.is_empty() {
                Err(no_files(dir, "PySPH (.npz, .hdf5)"))
            } else {
                Ok(numbered_series_single(pysph, Format::Pysph))
            }
        }
        Format::Csv => {
            if csvs.is_empty() {
                Err(no_files(dir, "CSV (.csv)"))
            } else {
                csv::open_files(csvs)
            }
        }
        Format::Auto => {
            if !pvd.is_empty() || !xml.is_empty() || !legacy.is_empty() {
                pick_vtk()
            } else if !parts.is_empty() {
                sphysics2d::open_files(dir, parts)
            } else if !pysph.is_empty() {
                Ok(numbered_series_single(pysph, Format::Pysph))
            } else if !csvs.is_empty() {
                csv::open_files(csvs)
            } else {
                Err(no_files(
                    dir,
                    "any known format (.pvd, .vtp, .vtu, .vtk, PART_nnnn, .npz, .hdf5, .csv)",
                ))
            }
        }
    };
    // a run directory whose snapshots sit one level down (roughbed's
    // vtk/, DualSPHysics' particles/ or vtks/)
    if found.is_err() {
        for sub in ["vtk", "particles", "vtks"] {
            let d = dir.join(sub);
            if d.is_dir() {
                if let Ok(s) = open_dir(&d, format) {
                    return Ok(s);
                }
            }
        }
    }
    found
}

fn no_files(dir: &Path, what: &str) -> ReadError {
    ReadError::Input(format!("{}: no snapshot files of {what}", dir.display()))
}

pub(crate) fn numbered_series_single(mut files: Vec<PathBuf>, format: Format) -> Series {
    sort_numbered(&mut files);
    Series {
        format,
        entries: files
            .into_iter()
            .map(|path| Entry {
                path,
                index: 0,
                time: None,
            })
            .collect(),
        notes: vec![],
    }
}

/// Numbered snapshot files of a directory; several prefixes with the same
/// numbers are one file per body (SPHinXsys `WaterBody_0001.vtp` and
/// `Wall_0001.vtp`; DualSPHysics `PartFluid_0001.vtk`, `PartBound_0001.vtk`):
/// one entry per number, the bodies merged on load.
fn numbered_series(dir: &Path, mut files: Vec<PathBuf>, format: Format) -> Series {
    // DualSPHysics' excluded particles (PartFluidOut_, PartOut_) are no body
    files.retain(|p| !prefix_of(p).trim_end_matches('_').ends_with("Out"));
    let mut prefixes: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for f in &files {
        prefixes.entry(prefix_of(f)).or_default().push(f.clone());
    }
    if prefixes.len() <= 1 {
        return numbered_series_single(files, format);
    }
    // the primary body: the one with the most files (ties: name order)
    let primary = prefixes
        .iter()
        .max_by(|a, b| a.1.len().cmp(&b.1.len()).then_with(|| b.0.cmp(a.0)))
        .map(|(k, _)| k.clone())
        .unwrap_or_default();
    let mut notes = vec![format!(
        "{BODIES_NOTE} {} (files in {})",
        prefixes
            .keys()
            .map(|k| k.trim_end_matches(['_', '-', '.']).to_string())
            .collect::<Vec<_>>()
            .join(", "),
        dir.display()
    )];
    let main = prefixes.remove(&primary).unwrap_or_default();
    let mut s = numbered_series_single(main, format);
    notes.append(&mut s.notes);
    s.notes = notes;
    s
}

/// The files of the other bodies with the same number as `path`.
pub(crate) fn sibling_bodies(path: &Path) -> Vec<PathBuf> {
    let (Some(dir), Some(num)) = (path.parent(), number_in_name(path)) else {
        return vec![];
    };
    let own = prefix_of(path);
    let ext = ext_of(path);
    let Ok(files) = list_dir(dir) else {
        return vec![];
    };
    files
        .into_iter()
        .filter(|p| {
            ext_of(p) == ext
                && number_in_name(p) == Some(num)
                && prefix_of(p) != own
                && !prefix_of(p).trim_end_matches('_').ends_with("Out")
        })
        .collect()
}
