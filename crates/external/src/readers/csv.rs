//! CSV with a header row (`,`, `;` or tab separated; lines starting with
//! `#` skipped).
//!
//! Columns are found by header name, case-insensitively, with a unit in
//! brackets ignored (`Pos.x [m]`): positions `x`, `y`, `z`, `Points:0..2`
//! (ParaView's export), `Pos.x` (DualSPHysics), `Position:0`; velocities
//! `u`, `v`, `w`, `vx`, `vy`, `vz`, `Vel:0..2`, `Vel.x`, `Velocity:0`,
//! `U:0`; `rho`/`density`/`Rhop`; `p`/`pressure`/`Press`; `mass`/`m`;
//! kinds `kind` (roughbed's codes 0 fluid, 1 wall, or text labels),
//! `type` (DualSPHysics' codes where the file has DualSPHysics' `Idp` or
//! `Rhop` column, else text), `mk`. No kind column: every row labelled
//! `unknown`. Needs at least two position columns and the velocity of each
//! position axis present.
//!
//! One file per snapshot (the time from a `time`/`t` column when it is the
//! same on every row), or one file with a time column holding several
//! snapshots: then the entries share the file with `index` 0, 1, … in time
//! order.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{malformed, parse_num, read_bytes};
use crate::snapshot::{Entry, ReadError, Series, Snapshot};
use crate::Format;

/// A CSV table: normalised header names and rows of raw cells.
struct Table {
    names: Vec<String>,
    raw: Vec<String>,
    rows: Vec<(usize, Vec<String>)>,
}

fn normalise(h: &str) -> String {
    let mut s = h.trim().trim_matches('"').trim().to_ascii_lowercase();
    if let Some(i) = s.find(['[', '(']) {
        s.truncate(i);
    }
    s.trim().replace([' ', '_'], "")
}

fn read_table(path: &Path) -> Result<Table, ReadError> {
    let bytes = read_bytes(path)?;
    let text = String::from_utf8_lossy(&bytes);
    let mut header_line = None;
    for (i, l) in text.lines().enumerate() {
        let t = l.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        header_line = Some((i, t.to_string()));
        break;
    }
    let (hl, header) =
        header_line.ok_or_else(|| malformed(path, "line 1", "empty file: no header row"))?;
    let sep = [b';', b',', b'\t']
        .into_iter()
        .max_by_key(|s| header.bytes().filter(|b| b == s).count())
        .unwrap_or(b',');
    let mut rdr = ::csv::ReaderBuilder::new()
        .delimiter(sep)
        .comment(Some(b'#'))
        .flexible(true)
        .trim(::csv::Trim::All)
        .from_reader(bytes.as_slice());
    let hdr = rdr
        .headers()
        .map_err(|e| malformed(path, format!("line {}", hl + 1), format!("CSV header: {e}")))?
        .clone();
    let raw: Vec<String> = hdr.iter().map(|h| h.to_string()).collect();
    let names: Vec<String> = raw.iter().map(|h| normalise(h)).collect();
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            malformed(path, format!("line {line}"), format!("CSV: {e}"))
        })?;
        let line = rec.position().map_or(0, |p| p.line() as usize);
        if rec.iter().all(|c| c.is_empty()) {
            continue;
        }
        if rec.len() != names.len() {
            return Err(malformed(
                path,
                format!("line {line}"),
                format!("{} cells for {} header columns", rec.len(), names.len()),
            ));
        }
        rows.push((line, rec.iter().map(|c| c.to_string()).collect()));
    }
    Ok(Table { names, raw, rows })
}

impl Table {
    fn col(&self, spellings: &[&str]) -> Option<usize> {
        spellings
            .iter()
            .find_map(|s| self.names.iter().position(|n| n == s))
    }

    fn numbers(&self, path: &Path, c: usize, rows: &[usize]) -> Result<Vec<f64>, ReadError> {
        rows.iter()
            .map(|&r| {
                let (line, cells) = &self.rows[r];
                let cell = cells.get(c).map(String::as_str).unwrap_or("");
                parse_num(cell).ok_or_else(|| {
                    malformed(
                        path,
                        format!(
                            "line {line}, column '{}'",
                            self.raw.get(c).map(String::as_str).unwrap_or("")
                        ),
                        format!("'{cell}' is not a number"),
                    )
                })
            })
            .collect()
    }
}

const POS: [&[&str]; 3] = [
    &[
        "x",
        "points:0",
        "pos.x",
        "position:0",
        "pos:0",
        "coordinates:0",
        "points0",
        "posx",
    ],
    &[
        "y",
        "points:1",
        "pos.y",
        "position:1",
        "pos:1",
        "coordinates:1",
        "points1",
        "posy",
    ],
    &[
        "z",
        "points:2",
        "pos.z",
        "position:2",
        "pos:2",
        "coordinates:2",
        "points2",
        "posz",
    ],
];
const VEL: [&[&str]; 3] = [
    &[
        "u",
        "vx",
        "vel:0",
        "vel.x",
        "velocity:0",
        "u:0",
        "velx",
        "velocityx",
        "velocity.x",
    ],
    &[
        "v",
        "vy",
        "vel:1",
        "vel.y",
        "velocity:1",
        "u:1",
        "vely",
        "velocityy",
        "velocity.y",
    ],
    &[
        "w",
        "vz",
        "vel:2",
        "vel.z",
        "velocity:2",
        "u:2",
        "velz",
        "velocityz",
        "velocity.z",
    ],
];
const TIME: &[&str] = &["time", "t", "timestep", "times"];

/// A time and the rows that hold it.
type Group = (f64, Vec<usize>);

/// The distinct times of a table's time column, in time order, with the
/// rows of each.
fn groups(path: &Path, t: &Table) -> Result<Option<Vec<Group>>, ReadError> {
    let Some(c) = t.col(TIME) else {
        return Ok(None);
    };
    let all: Vec<usize> = (0..t.rows.len()).collect();
    let times = t.numbers(path, c, &all)?;
    let mut by: BTreeMap<u64, (f64, Vec<usize>)> = BTreeMap::new();
    for (r, tv) in times.into_iter().enumerate() {
        if !tv.is_finite() {
            return Err(malformed(
                path,
                format!("line {}", t.rows[r].0),
                "time is not finite",
            ));
        }
        // order by value: the bits of a finite f64 shifted to sort
        let key = if tv >= 0.0 {
            tv.to_bits() ^ (1 << 63)
        } else {
            !tv.to_bits()
        };
        by.entry(key).or_insert((tv, vec![])).1.push(r);
    }
    Ok(Some(by.into_values().collect()))
}

/// One CSV file: one snapshot, or several by its time column.
pub fn open_file(path: &Path) -> Result<Series, ReadError> {
    let t = read_table(path)?;
    check_columns(path, &t)?;
    let mut notes = vec![];
    let entries = match groups(path, &t)? {
        Some(g) if g.len() > 1 => {
            notes.push(format!(
                "{}: {} snapshots by the time column",
                path.display(),
                g.len()
            ));
            g.iter()
                .enumerate()
                .map(|(i, (tv, _))| Entry {
                    path: path.to_path_buf(),
                    index: i,
                    time: Some(*tv),
                })
                .collect()
        }
        Some(g) => vec![Entry {
            path: path.to_path_buf(),
            index: 0,
            time: g.first().map(|x| x.0),
        }],
        None => vec![Entry {
            path: path.to_path_buf(),
            index: 0,
            time: None,
        }],
    };
    Ok(Series {
        format: Format::Csv,
        entries,
        notes,
    })
}

/// Several CSV files, one snapshot each (ordered by the number in the name).
pub fn open_files(files: Vec<PathBuf>) -> Result<Series, ReadError> {
    if files.len() == 1 {
        return open_file(&files[0]);
    }
    Ok(super::numbered_series_single(files, Format::Csv))
}

fn check_columns(path: &Path, t: &Table) -> Result<[Option<usize>; 3], ReadError> {
    let pos = [t.col(POS[0]), t.col(POS[1]), t.col(POS[2])];
    if pos.iter().filter(|c| c.is_some()).count() < 2 {
        return Err(ReadError::Missing {
            path: path.to_path_buf(),
            needed: format!(
                "positions: two or three columns x, y, z (or Points:0…, Pos.x…); header has {}",
                t.raw.join(", ")
            ),
        });
    }
    for k in 0..3 {
        if pos[k].is_some() && t.col(VEL[k]).is_none() {
            return Err(ReadError::Missing {
                path: path.to_path_buf(),
                needed: format!(
                    "velocity component {} (a column {}) for the position column {}",
                    ["u", "v", "w"][k],
                    VEL[k].join(", "),
                    ["x", "y", "z"][k]
                ),
            });
        }
    }
    Ok(pos)
}

/// Snapshot `index` of a CSV file.
pub fn load(path: &Path, index: usize) -> Result<Snapshot, ReadError> {
    let t = read_table(path)?;
    let pos_c = check_columns(path, &t)?;
    let (rows, time) = match groups(path, &t)? {
        Some(g) => {
            let n = g.len();
            let (tv, rows) = g.into_iter().nth(index).ok_or_else(|| {
                ReadError::Input(format!(
                    "{}: snapshot {index} asked for, the file has {n}",
                    path.display()
                ))
            })?;
            (rows, Some(tv))
        }
        None => ((0..t.rows.len()).collect(), None),
    };
    let n = rows.len();
    let mut pos: [Vec<f64>; 3] = Default::default();
    let mut vel: [Vec<f64>; 3] = Default::default();
    for k in 0..3 {
        pos[k] = match pos_c[k] {
            Some(c) => t.numbers(path, c, &rows)?,
            None => vec![0.0; n],
        };
        vel[k] = match t.col(VEL[k]) {
            Some(c) => t.numbers(path, c, &rows)?,
            None => vec![0.0; n],
        };
    }
    let mut fields = BTreeMap::new();
    for (canon, sp) in [
        ("rho", &["rho", "density", "rhop"][..]),
        ("p", &["p", "pressure", "press"][..]),
        ("mass", &["mass", "m"][..]),
    ] {
        if let Some(c) = t.col(sp) {
            fields.insert(canon.to_string(), t.numbers(path, c, &rows)?);
        }
    }
    let dsph = t.col(&["idp", "rhop"]).is_some();
    let (kind, kind_labels, kind_source) = if let Some(c) = t.col(&["kind"]) {
        cells_kinds(
            path,
            &t,
            c,
            &rows,
            &super::roughbed_kind,
            "roughbed: 0 fluid, 1 wall",
        )?
    } else if let Some(c) = t.col(&["type"]) {
        if dsph {
            cells_kinds(
                path,
                &t,
                c,
                &rows,
                &super::dualsphysics_type,
                "DualSPHysics: 0 bound-fixed, 1 bound-moving, 2 floating, 3 fluid",
            )?
        } else {
            cells_kinds(
                path,
                &t,
                c,
                &rows,
                &|v| v.to_string(),
                "stored values as labels",
            )?
        }
    } else if let Some(c) = t.col(&["mk"]) {
        cells_kinds(
            path,
            &t,
            c,
            &rows,
            &|v| format!("mk {v}"),
            "DualSPHysics mk, as text",
        )?
    } else {
        (
            vec![0; n],
            vec!["unknown".to_string()],
            "none: no column kind, type or mk; every row labelled 'unknown'".to_string(),
        )
    };
    Ok(Snapshot {
        time,
        source: path.to_path_buf(),
        pos,
        vel,
        kind,
        kind_labels,
        kind_source,
        fields,
    })
}

type Kinds = (Vec<u16>, Vec<String>, String);

/// Kinds from a column: integer codes named by `label`, or text labels.
fn cells_kinds(
    path: &Path,
    t: &Table,
    c: usize,
    rows: &[usize],
    label: &dyn Fn(i64) -> String,
    how: &str,
) -> Result<Kinds, ReadError> {
    let head = t.raw.get(c).cloned().unwrap_or_default();
    let cells: Vec<&str> = rows.iter().map(|&r| t.rows[r].1[c].as_str()).collect();
    let numeric: Option<Vec<f64>> = cells.iter().map(|s| parse_num(s)).collect();
    if let Some(v) = numeric {
        let (k, l) = super::kinds_from_codes(&v, label)
            .map_err(|m| malformed(path, format!("column '{head}'"), m))?;
        return Ok((k, l, format!("column '{head}' ({how})")));
    }
    let mut labels: Vec<String> = Vec::new();
    let mut kind = Vec::with_capacity(cells.len());
    for s in cells {
        let i = match labels.iter().position(|l| l == s) {
            Some(i) => i,
            None => {
                if labels.len() >= u16::MAX as usize {
                    return Err(malformed(
                        path,
                        format!("column '{head}'"),
                        "more than 65535 kinds",
                    ));
                }
                labels.push(s.to_string());
                labels.len() - 1
            }
        };
        kind.push(i as u16);
    }
    Ok((kind, labels, format!("column '{head}' (text labels)")))
}
