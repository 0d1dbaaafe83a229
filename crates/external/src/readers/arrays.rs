//! What the readers share: the named arrays a reader found made into a
//! [`Snapshot`] ([`assemble`]: positions, the velocity and the scalars
//! looked up by name, the particle kinds from their codes), numbers as C,
//! Fortran or Python print them, and reading a file.

use std::collections::BTreeMap;
use std::path::Path;

use super::names;
use crate::snapshot::{ReadError, Snapshot};

/// A named array as a reader found it: `comps` values per particle.
#[derive(Debug, Clone)]
pub(crate) struct Named {
    pub name: String,
    pub comps: usize,
    pub data: Vec<f64>,
}

impl Named {
    fn component(&self, k: usize, n: usize) -> Vec<f64> {
        if k >= self.comps {
            return vec![0.0; n];
        }
        (0..n)
            .map(|i| self.data.get(i * self.comps + k).copied().unwrap_or(0.0))
            .collect()
    }
}

/// How the particle kinds are told.
pub(crate) enum KindHint {
    /// A body name for every particle (SPHinXsys' piece or file name).
    Body(String),
    /// None known.
    None,
}

/// Build a snapshot from point positions (3 components) and named point
/// arrays: velocity, kinds, scalars found by name.
pub(crate) fn assemble(
    path: &Path,
    place: &str,
    time: Option<f64>,
    points: &Named,
    arrays: Vec<Named>,
    hint: KindHint,
) -> Result<Snapshot, ReadError> {
    let n = points.data.len().checked_div(points.comps).unwrap_or(0);
    if points.comps == 0 || points.data.len() != n * points.comps {
        return Err(ReadError::Malformed {
            path: path.to_path_buf(),
            place: place.into(),
            message: format!(
                "positions hold {} values, not a multiple of {} components",
                points.data.len(),
                points.comps
            ),
        });
    }
    for a in &arrays {
        if a.comps == 0 || a.data.len() != n * a.comps {
            return Err(ReadError::Malformed {
                path: path.to_path_buf(),
                place: format!("{place}: array '{}'", a.name),
                message: format!(
                    "{} values for {n} points of {} components",
                    a.data.len(),
                    a.comps
                ),
            });
        }
    }
    let find = |names: &[&str], comps_ok: &dyn Fn(usize) -> bool| {
        names.iter().find_map(|want| {
            arrays
                .iter()
                .find(|a| a.name.eq_ignore_ascii_case(want) && comps_ok(a.comps))
        })
    };
    let vel = find(names::VELOCITY, &|c| c >= 2).ok_or_else(|| ReadError::Missing {
        path: path.to_path_buf(),
        needed: format!(
            "velocity in {place}: a point array of 2 or 3 components named velocity, Vel, Velocity or U (arrays found: {})",
            list_names(&arrays)
        ),
    })?;
    let pos = [
        points.component(0, n),
        points.component(1, n),
        points.component(2, n),
    ];
    let velv = [
        vel.component(0, n),
        vel.component(1, n),
        vel.component(2, n),
    ];
    let mut fields = BTreeMap::new();
    for (canon, list) in [
        ("rho", names::DENSITY),
        ("p", names::PRESSURE),
        ("mass", names::MASS),
    ] {
        if let Some(a) = find(list, &|c| c == 1) {
            fields.insert(canon.to_string(), a.data.clone());
        }
    }
    for a in &arrays {
        if a.comps == 1 && !fields.contains_key(&a.name) {
            fields.insert(a.name.clone(), a.data.clone());
        }
    }
    let (kind, kind_labels, kind_source) = kinds(&arrays, n, hint)?;
    Ok(Snapshot {
        time,
        source: path.to_path_buf(),
        pos,
        vel: velv,
        kind,
        kind_labels,
        kind_source,
        fields,
    })
}

fn list_names(arrays: &[Named]) -> String {
    if arrays.is_empty() {
        return "none".into();
    }
    arrays
        .iter()
        .map(|a| format!("{} ({})", a.name, a.comps))
        .collect::<Vec<_>>()
        .join(", ")
}

/// DualSPHysics' particle type codes (ToVtk/PartVTK `Type`: from the
/// particle id against the case's counts): 0 fixed boundary, 1 moving
/// boundary, 2 floating, 3 fluid.
pub(crate) fn dualsphysics_type(code: i64) -> String {
    match code {
        0 => "bound-fixed".into(),
        1 => "bound-moving".into(),
        2 => "floating".into(),
        3 => "fluid".into(),
        c => c.to_string(),
    }
}

/// roughbed's `kind`: 0 fluid, 1 wall.
pub(crate) fn roughbed_kind(code: i64) -> String {
    match code {
        0 => "fluid".into(),
        1 => "wall".into(),
        c => c.to_string(),
    }
}

/// Kinds from integer codes and a naming rule: labels in code order.
pub(crate) fn kinds_from_codes(
    values: &[f64],
    label: impl Fn(i64) -> String,
) -> Result<(Vec<u16>, Vec<String>), String> {
    let mut codes: Vec<i64> = Vec::new();
    let mut as_int = Vec::with_capacity(values.len());
    for &v in values {
        if !v.is_finite() || v.fract() != 0.0 || v.abs() > 9.0e15 {
            return Err(format!("kind value {v} is not an integer code"));
        }
        let c = v as i64;
        as_int.push(c);
        if let Err(pos) = codes.binary_search(&c) {
            if codes.len() >= u16::MAX as usize {
                return Err("more than 65535 distinct kind codes".into());
            }
            codes.insert(pos, c);
        }
    }
    let kind = as_int
        .iter()
        .map(|c| codes.binary_search(c).unwrap_or(0) as u16)
        .collect();
    Ok((kind, codes.into_iter().map(label).collect()))
}

type Kinds = (Vec<u16>, Vec<String>, String);

fn kinds(arrays: &[Named], n: usize, hint: KindHint) -> Result<Kinds, ReadError> {
    let by = |name: &str| {
        arrays
            .iter()
            .find(|a| a.comps == 1 && a.name == name)
            .or_else(|| {
                arrays
                    .iter()
                    .find(|a| a.comps == 1 && a.name.eq_ignore_ascii_case(name))
            })
    };
    let attempt = |a: &Named, label: &dyn Fn(i64) -> String, how: &str| {
        kinds_from_codes(&a.data, label)
            .map(|(k, l)| (k, l, format!("point array '{}' ({how})", a.name)))
            .map_err(|m| ReadError::Input(format!("array '{}': {m}", a.name)))
    };
    if let Some(a) = by("kind") {
        return attempt(a, &roughbed_kind, "roughbed: 0 fluid, 1 wall");
    }
    if let Some(a) = by("Type") {
        return attempt(
            a,
            &dualsphysics_type,
            "DualSPHysics: 0 bound-fixed, 1 bound-moving, 2 floating, 3 fluid",
        );
    }
    if let Some(a) = by("Mk") {
        return attempt(a, &|c| format!("mk {c}"), "DualSPHysics mk, as text");
    }
    Ok(match hint {
        KindHint::Body(name) => (
            vec![0; n],
            vec![name.clone()],
            format!("body name '{name}' (one file per body)"),
        ),
        KindHint::None => (
            vec![0; n],
            vec!["unknown".into()],
            "none: no kind array (kind, Type, Mk); every particle labelled 'unknown'".into(),
        ),
    })
}

/// Parse a number as C, Fortran or Python print it: `1.5e-3`, `1.5D-03`,
/// Fortran's three-digit exponent without the `E` (`0.15000000-100`),
/// `nan`/`inf`.
pub(crate) fn parse_num(s: &str) -> Option<f64> {
    let s = s.trim();
    if let Ok(v) = s.parse::<f64>() {
        return Some(v);
    }
    let t = s.replace(['D', 'd'], "E");
    if let Ok(v) = t.parse::<f64>() {
        return Some(v);
    }
    // mantissa followed directly by a signed exponent
    let b = t.as_bytes();
    let pos = (1..b.len())
        .rev()
        .find(|&i| (b[i] == b'+' || b[i] == b'-') && b[i - 1] != b'E' && b[i - 1] != b'e')?;
    format!("{}E{}", &t[..pos], &t[pos..]).parse().ok()
}

/// Read a whole file.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, ReadError> {
    std::fs::read(path).map_err(|e| ReadError::Io {
        path: path.to_path_buf(),
        source: e,
    })
}

pub(crate) fn malformed(
    path: &Path,
    place: impl Into<String>,
    message: impl Into<String>,
) -> ReadError {
    ReadError::Malformed {
        path: path.to_path_buf(),
        place: place.into(),
        message: message.into(),
    }
}
