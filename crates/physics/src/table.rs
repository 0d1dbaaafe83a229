//! The output layer of every CSV table roughbed writes (docs/usage.md
//! §4.1): one serde row struct per table, written with the `csv` crate by
//! [`to_csv`], one header convention for all of them.
//!
//! **Header convention**: `name_in_unit`, the unit in SI symbols in
//! lower case (`pa`, `j`, `kg`; `U` keeps the case of its JSON key), `per`
//! for a division, a power as a digit after its unit (`m2`, `s2`), a
//! fractional power p/q as `p_q` (`m1_3` = m^(1/3)): `z_in_m`,
//! `u_in_m_per_s`, `nut_in_m2_per_s`, `drag_in_m_per_s2`. A column without
//! `_in_` is dimensionless or a count (`q_rel`, `froude`, `samples`). The
//! names are identifiers, so `df.u_in_m_per_s` (pandas) and
//! `np.genfromtxt(..., names=True)` work, and `_in_` keeps a coordinate
//! apart from a symbol: `z_in_m` is z in metres, never z_m (the zero
//! reference of the mixing length).
//!
//! **Numbers**: [`e9`] / [`e6`] write a finite value in scientific notation
//! with 9 / 6 decimals (`1.772634000e-2`), [`shortest`] the shortest text
//! that reads back to the same f64; every non-finite value is written
//! `nan` (an empty bin, an undefined ratio).

use serde::{Serialize, Serializer};

/// The rows as CSV text with the header of the row type (its serde field
/// names). An empty table is its header line alone.
pub fn to_csv<R: Serialize + Default>(rows: &[R]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    if rows.is_empty() {
        // the header comes from serialising a row: write one, keep line 1
        w.serialize(R::default()).expect("a row serialises");
        let text = into_string(w);
        return format!("{}\n", text.lines().next().unwrap_or(""));
    }
    for r in rows {
        w.serialize(r).expect("a row serialises");
    }
    into_string(w)
}

/// A table whose columns are only known at run time (e.g. one column per
/// output time): `header`, then one record per row, with the same number
/// formatting as the row structs ([`e9`]).
pub fn to_csv_columns(header: &[String], rows: &[Vec<f64>]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record(header).expect("writing to memory");
    for r in rows {
        w.write_record(r.iter().map(|&v| sci(v, 9)))
            .expect("writing to memory");
    }
    into_string(w)
}

fn into_string(w: csv::Writer<Vec<u8>>) -> String {
    let bytes = w.into_inner().expect("writing to memory");
    String::from_utf8(bytes).expect("CSV of numbers and ASCII names is UTF-8")
}

fn sci(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:.decimals$e}")
    } else {
        "nan".into()
    }
}

/// serde `serialize_with`: scientific notation, 9 decimals; `nan` when not finite.
pub fn e9<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&sci(*v, 9))
}

/// serde `serialize_with` of an optional column (with `skip_serializing_if
/// = "Option::is_none"`, so only `Some` reaches it): [`e9`] of the value.
pub fn e9_some<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    e9(&v.unwrap_or(f64::NAN), s)
}

/// serde `serialize_with`: scientific notation, 6 decimals; `nan` when not finite.
pub fn e6<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&sci(*v, 6))
}

/// serde `serialize_with`: the shortest text that reads back to the same
/// f64 (Rust's `Display`); `nan` when not finite.
pub fn shortest<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.collect_str(v)
    } else {
        s.serialize_str("nan")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default, Serialize)]
    struct Row {
        #[serde(rename = "z_in_m", serialize_with = "e9")]
        z: f64,
        #[serde(rename = "t_in_s", serialize_with = "shortest")]
        t: f64,
        #[serde(rename = "u_in_m_per_s", serialize_with = "e6")]
        u: f64,
        samples: u64,
    }

    #[test]
    fn header_and_number_formats() {
        let rows = [
            Row {
                z: 0.0177,
                t: 0.1,
                u: f64::NAN,
                samples: 3,
            },
            Row {
                z: -8e-3,
                t: 0.30017626597510305,
                u: 0.25,
                samples: 0,
            },
        ];
        assert_eq!(
            to_csv(&rows),
            "z_in_m,t_in_s,u_in_m_per_s,samples\n\
             1.770000000e-2,0.1,nan,3\n\
             -8.000000000e-3,0.30017626597510305,2.500000e-1,0\n"
        );
        assert_eq!(to_csv::<Row>(&[]), "z_in_m,t_in_s,u_in_m_per_s,samples\n");
    }

    #[test]
    fn columns_known_at_run_time() {
        let h = vec!["z_in_m".to_string(), "u_in_m_per_s_at_1.5_s".to_string()];
        assert_eq!(
            to_csv_columns(&h, &[vec![0.5, f64::INFINITY]]),
            "z_in_m,u_in_m_per_s_at_1.5_s\n5.000000000e-1,nan\n"
        );
    }
}
