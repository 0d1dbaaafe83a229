//! `roughbed` Python module: the 1-D column model, normal depths, rating
//! curves and calibration, wrapping the column crate (docs/python.md).
//!
//! Results are built by serialising the Rust structs with serde_json and
//! parsing them with Python's `json`, so every number equals the CLI's
//! `--json` output bit for bit; profiles and rating columns are numpy
//! arrays. Bad input raises `roughbed.InputError` (a `ValueError`), a
//! numerical failure `roughbed.NumericalError` (a `RuntimeError`), with the
//! messages of the CLI (without the CLI's flag prefix).

use ::column::{ColumnError, Gauging, Key};
use physics::Case;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(
    roughbed,
    InputError,
    PyValueError,
    "Bad input: an unknown key, a value out of range, data no value reproduces."
);
create_exception!(
    roughbed,
    NumericalError,
    PyRuntimeError,
    "A numerical failure: Newton or the root finder did not converge."
);

/// Keyword arguments and the case keys they set.
const KEYWORDS: &[(&str, &str)] = &[
    ("depth", "flow.depth"),
    ("slope", "flow.slope"),
    ("viscosity", "flow.viscosity"),
    ("bed_level", "bed.level"),
    ("grain_diameter", "bed.grain_diameter"),
    ("drag_coefficient", "bed.drag_coefficient"),
    ("roughness_height", "bed.roughness_height"),
    ("model", "turbulence.model"),
    ("kappa", "turbulence.kappa"),
    ("zero_reference", "turbulence.zero_reference"),
    ("cells", "column.cells"),
    ("stretching", "column.stretching"),
];

fn column_error(e: ColumnError) -> PyErr {
    match e {
        ColumnError::NoRoot { .. } | ColumnError::InvalidArgument { .. } => {
            InputError::new_err(e.to_string())
        }
        e => NumericalError::new_err(e.to_string()),
    }
}

/// The case: `case` is a bundled case name or a TOML file (None: the paper
/// defaults, with the keyword arguments read like keys of a case file, so
/// `grain_diameter` alone derives the bed geometry, docs/physics.md §3.1);
/// `set` are `KEY=VALUE` overrides like the CLI's `--set`.
fn load(
    case: Option<&str>,
    set: Option<Vec<String>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<Case> {
    let mut sets: Vec<String> = Vec::new();
    let mut file_keys = String::new();
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let name: String = k.extract()?;
            let Some((_, key)) = KEYWORDS.iter().find(|(n, _)| *n == name) else {
                let names: Vec<&str> = KEYWORDS.iter().map(|(n, _)| *n).collect();
                return Err(InputError::new_err(format!(
                    "unknown keyword argument `{name}`; allowed: {}, or set=[\"section.key=value\"]",
                    names.join(", ")
                )));
            };
            let value = if let Ok(s) = v.extract::<String>() {
                format!("\"{s}\"")
            } else if let Ok(i) = v.extract::<i64>() {
                i.to_string()
            } else if let Ok(x) = v.extract::<f64>() {
                if x.is_finite() {
                    format!("{x:?}")
                } else {
                    // not representable in TOML: let the validation name it
                    format!("\"{x}\"")
                }
            } else {
                return Err(InputError::new_err(format!(
                    "keyword `{name}`: expected a number or a string"
                )));
            };
            sets.push(format!("{key}={value}"));
            file_keys.push_str(&format!("{key} = {value}\n"));
        }
    }
    sets.extend(set.unwrap_or_default());
    let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
    let result = match case {
        None => {
            // keyword arguments as the keys of a case file over the defaults
            let mut text =
                String::from("name = \"python\"\ndescription = \"roughbed Python module\"\n");
            let mut sections: std::collections::BTreeMap<&str, Vec<String>> = Default::default();
            for line in file_keys.lines() {
                let (key, value) = line.split_once(" = ").expect("written above");
                let (section, k) = key.split_once('.').expect("section.key");
                sections
                    .entry(section)
                    .or_default()
                    .push(format!("{k} = {value}"));
            }
            for (s, lines) in &sections {
                text.push_str(&format!("[{s}]\n{}\n", lines.join("\n")));
            }
            let extra: Vec<&str> = refs[kwargs.map_or(0, |k| k.len())..].to_vec();
            Case::from_toml(&text, "keyword arguments", &extra)
        }
        Some(name) => {
            let path = std::path::Path::new(name);
            match physics::bundled_case(name) {
                Some((n, text)) if !path.exists() => {
                    Case::from_toml(text, &format!("bundled case {n}"), &refs)
                }
                _ => Case::from_file(path, &refs),
            }
        }
    };
    result.map_err(|e| InputError::new_err(e.to_string()))
}

/// A serde value as a Python object (via json).
fn to_py<T: serde::Serialize>(py: Python<'_>, v: &T) -> PyResult<PyObject> {
    let text = serde_json::to_string(v).map_err(|e| NumericalError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

fn array(py: Python<'_>, v: &[f64]) -> PyResult<PyObject> {
    Ok(py
        .import("numpy")?
        .call_method1("asarray", (PyList::new(py, v)?,))?
        .unbind())
}

fn summary_dict<'py>(
    py: Python<'py>,
    case: &Case,
    s: &::column::Steady,
    solved_for: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let d = to_py(py, &s.summary)?
        .into_bound(py)
        .downcast_into::<PyDict>()?;
    d.set_item("solved_for", solved_for)?;
    d.set_item("case", &case.name)?;
    let p = &s.profile;
    let prof = PyDict::new(py);
    for (k, v) in [
        ("z", &p.z),
        ("u", &p.u),
        ("dudz", &p.dudz),
        ("lm", &p.lm),
        ("nut", &p.nut),
        ("tau_turb", &p.tau_turb),
        ("tau_visc", &p.tau_visc),
        ("tau_total", &p.tau_total),
        ("drag", &p.drag),
    ] {
        prof.set_item(k, array(py, v)?)?;
    }
    d.set_item("profile", prof)?;
    let derived = PyDict::new(py);
    for k in physics::GRAIN_DERIVED_KEYS {
        if case.origins.is_derived(k) {
            let v = match k {
                "bed.roughness_height" => case.bed.roughness_height,
                "bed.level" => case.bed.level,
                _ => case.turbulence.zero_reference,
            };
            derived.set_item(k, v)?;
        }
    }
    if !derived.is_empty() {
        d.set_item("derived", derived)?;
    }
    Ok(d)
}

/// Steady column: the design summary as a dict (the keys of
/// `roughbed column --json`) with "profile": a dict of numpy arrays
/// (z, u, dudz, lm, nut, tau_turb, tau_visc, tau_total, drag).
///
/// >>> r = roughbed.column(depth=1.5, slope=0.002, grain_diameter=0.06)
/// >>> r["q"], r["manning"], r["profile"]["u"][-1]
#[pyfunction(name = "column")]
#[pyo3(signature = (case=None, set=None, **kwargs))]
fn column_summary<'py>(
    py: Python<'py>,
    case: Option<&str>,
    set: Option<Vec<String>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let c = load(case, set, kwargs)?;
    let s = ::column::solve_steady(&c).map_err(column_error)?;
    summary_dict(py, &c, &s, "profile")
}

/// Normal depth for the discharge per unit width `q` (m²/s): the summary
/// (its "depth" is the solved free-surface level) and profile, as `column`.
#[pyfunction]
#[pyo3(signature = (q, case=None, set=None, **kwargs))]
fn normal_depth<'py>(
    py: Python<'py>,
    q: f64,
    case: Option<&str>,
    set: Option<Vec<String>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = load(case, set, kwargs)?;
    let (h, s) = ::column::normal_depth(&c, q).map_err(column_error)?;
    c.flow.depth = h;
    summary_dict(py, &c, &s, "depth")
}

/// Rating curve at the free-surface levels `depths` (m), solved in
/// parallel: a dict of numpy arrays depth, q, U, u_star, froude, f, chezy,
/// manning, u_surface (the keys of `roughbed rating --json`; its CSV adds
/// the units to the names, docs/usage.md §4.1).
#[pyfunction]
#[pyo3(signature = (depths, case=None, set=None, **kwargs))]
fn rating<'py>(
    py: Python<'py>,
    depths: Vec<f64>,
    case: Option<&str>,
    set: Option<Vec<String>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let c = load(case, set, kwargs)?;
    let pts = py
        .allow_threads(|| ::column::rating_curve(&c, &depths))
        .map_err(|e| {
            let msg = e.to_string();
            match e.error {
                ColumnError::NoRoot { .. } | ColumnError::InvalidArgument { .. } => {
                    InputError::new_err(msg)
                }
                _ => NumericalError::new_err(msg),
            }
        })?;
    let d = PyDict::new(py);
    let col = |f: fn(&::column::RatingPoint) -> f64| -> Vec<f64> { pts.iter().map(f).collect() };
    d.set_item("depth", array(py, &col(|p| p.depth))?)?;
    d.set_item("q", array(py, &col(|p| p.q))?)?;
    d.set_item("U", array(py, &col(|p| p.u_mean))?)?;
    d.set_item("u_star", array(py, &col(|p| p.u_star))?)?;
    d.set_item("froude", array(py, &col(|p| p.froude))?)?;
    d.set_item("f", array(py, &col(|p| p.f))?)?;
    d.set_item("chezy", array(py, &col(|p| p.chezy))?)?;
    d.set_item("manning", array(py, &col(|p| p.manning))?)?;
    d.set_item("u_surface", array(py, &col(|p| p.u_surface))?)?;
    Ok(d)
}

/// Calibrate one key (bed.drag_coefficient, bed.roughness_height or
/// turbulence.zero_reference) to one gauging (`discharge`, `depth`) or to
/// `gauged`, a list of (depth, discharge) pairs (least squares): a dict
/// with the keys of `roughbed calibrate --json` (value, range, points, ...).
#[pyfunction]
#[pyo3(signature = (key, discharge=None, depth=None, gauged=None, case=None, set=None, **kwargs))]
#[allow(clippy::too_many_arguments)]
fn calibrate<'py>(
    py: Python<'py>,
    key: &str,
    discharge: Option<f64>,
    depth: Option<f64>,
    gauged: Option<Vec<(f64, f64)>>,
    case: Option<&str>,
    set: Option<Vec<String>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<PyObject> {
    let c = load(case, set, kwargs)?;
    let k = Key::parse(key).ok_or_else(|| {
        let keys: Vec<&str> = Key::ALL.iter().map(|k| k.name()).collect();
        InputError::new_err(format!(
            "key {key}: cannot calibrate this key; allowed: {}",
            keys.join(", ")
        ))
    })?;
    let cal = match (discharge, depth, gauged) {
        (Some(q), Some(h), None) => py.allow_threads(|| ::column::calibrate_point(&c, k, q, h)),
        (None, None, Some(g)) => {
            let data: Vec<Gauging> = g
                .into_iter()
                .map(|(depth, q)| Gauging { depth, q })
                .collect();
            py.allow_threads(|| ::column::calibrate_gauged(&c, k, &data))
        }
        _ => {
            return Err(InputError::new_err(
                "give discharge= and depth= together, or gauged=[(depth, discharge), ...]",
            ))
        }
    }
    .map_err(column_error)?;
    let d = to_py(py, &cal)?;
    d.bind(py).set_item("case", &c.name)?;
    Ok(d)
}

#[pymodule(name = "roughbed")]
fn roughbed_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(column_summary, m)?)?;
    m.add_function(wrap_pyfunction!(normal_depth, m)?)?;
    m.add_function(wrap_pyfunction!(rating, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("NumericalError", m.py().get_type::<NumericalError>())?;
    Ok(())
}
