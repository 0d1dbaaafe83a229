//! Reading back JSON that holds NaN. serde_json writes a non-finite `f64`
//! as `null` (JSON has no NaN); fields that may be NaN (an empty bin, a
//! metric with nothing to measure) read `null` back as NaN with these
//! `deserialize_with` helpers. The plan files of the studies store SPH
//! outputs this way (docs/usage.md §3.2); a finite number is read back
//! bit-exactly (serde_json's `float_roundtrip`, enabled by `verify`).
//! A binary format (not human-readable, as the SPH checkpoints) stores the
//! bits of every `f64`, NaN included, and reads a plain `f64` back.

use serde::{Deserialize, Deserializer};

/// An `f64` that may be `null` (read as NaN).
pub fn nan_f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    if !d.is_human_readable() {
        return f64::deserialize(d);
    }
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A `Vec<f64>` whose entries may be `null` (read as NaN).
pub fn nan_vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    if !d.is_human_readable() {
        return Vec::<f64>::deserialize(d);
    }
    Ok(Vec::<Option<f64>>::deserialize(d)?
        .into_iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect())
}

#[cfg(test)]
mod tests {
    #[derive(serde::Deserialize)]
    struct T {
        #[serde(deserialize_with = "super::nan_f64")]
        a: f64,
        #[serde(deserialize_with = "super::nan_vec")]
        b: Vec<f64>,
    }

    #[test]
    fn null_reads_as_nan() {
        let t: T = serde_json::from_str(r#"{"a": 1.5, "b": [2.0, null]}"#).unwrap();
        assert_eq!(t.a, 1.5);
        assert_eq!(t.b[0], 2.0);
        assert!(t.b[1].is_nan());
        let t: T = serde_json::from_str(r#"{"a": null, "b": []}"#).unwrap();
        assert!(t.a.is_nan());
    }
}
