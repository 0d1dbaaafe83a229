//! The axes of a chart: the data span padded into an axis range, ranges
//! made safe for plotters, the 1-2-5 ticks of a log axis and the tick
//! labels.

use std::ops::Range;

use crate::num::fmt_num;

/// Min and max of the finite (and, on a log axis, positive) values.
pub(crate) fn span(v: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    v.filter(|x| x.is_finite() && (!log || *x > 0.0))
        .fold(None, |acc, x| match acc {
            None => Some((x, x)),
            Some((lo, hi)) => Some((lo.min(x), hi.max(x))),
        })
}

/// Pad a data span into an axis range; degenerate spans get a width.
pub(super) fn pad(span: Option<(f64, f64)>, log: bool) -> Range<f64> {
    match (span, log) {
        (None, false) => 0.0..1.0,
        (None, true) => 1e-3..1.0,
        (Some((lo, hi)), false) => {
            let (lo, hi) = (lo.min(hi), lo.max(hi));
            let w = hi - lo;
            if w > 0.0 && w.is_finite() {
                (lo - 0.05 * w)..(hi + 0.05 * w)
            } else {
                let d = if lo != 0.0 { 0.1 * lo.abs() } else { 1.0 };
                (lo - d)..(hi + d)
            }
        }
        (Some((lo, hi)), true) => {
            let (lo, hi) = (lo.min(hi), lo.max(hi));
            if hi > lo {
                let r = (hi / lo).powf(0.05);
                (lo / r)..(hi * r)
            } else {
                (lo / 2.0)..(hi * 2.0)
            }
        }
    }
}

/// The axis range: `fixed` if it is a proper finite range, else the padded
/// data span; then made safe for plotters.
pub(super) fn axis_range(
    fixed: Option<(f64, f64)>,
    data: Option<(f64, f64)>,
    log: bool,
) -> Range<f64> {
    let r = match fixed {
        Some((a, b)) if a.is_finite() && b.is_finite() && a != b => a.min(b)..a.max(b),
        _ => pad(data, log),
    };
    valid_range(r, log)
}

/// Make a range safe for plotters: finite, increasing, positive on a log axis.
fn valid_range(r: Range<f64>, log: bool) -> Range<f64> {
    let (mut a, mut b) = (r.start, r.end);
    if !a.is_finite() || !b.is_finite() {
        return if log { 1e-3..1.0 } else { 0.0..1.0 };
    }
    if a > b {
        std::mem::swap(&mut a, &mut b);
    }
    if log {
        if b <= 0.0 {
            return 1e-3..1.0;
        }
        if a <= 0.0 {
            a = b * 1e-3;
        }
    }
    if a == b {
        return pad(Some((a, b)), log);
    }
    a..b
}

/// Tick values of a log axis over `r` (positive): labelled ticks at
/// 1, 2, 5 × 10^k (only 10^k beyond three decades, all of 1…9 × 10^k within
/// one decade), grid lines at 1…9 × 10^k.
pub(super) fn log_ticks(r: &Range<f64>) -> (Vec<f64>, Vec<f64>) {
    let (lo, hi) = (r.start, r.end);
    let decades = (hi / lo).log10();
    let mantissas: &[f64] = if decades > 3.0 {
        &[1.0]
    } else if decades > 1.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    };
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let mut bold = Vec::new();
    let mut light = Vec::new();
    for k in k0..=k1 {
        let p = 10f64.powi(k);
        for m in 1..10 {
            let v = m as f64 * p;
            if v >= lo && v <= hi {
                light.push(v);
                if mantissas.contains(&(m as f64)) {
                    bold.push(v);
                }
            }
        }
    }
    (bold, light)
}

/// Tick label: [`fmt_num`], with round-off noise near zero (relative to the
/// axis range) shown as 0.
pub(super) fn fmt_tick(v: f64, range: &Range<f64>) -> String {
    let scale = range.start.abs().max(range.end.abs());
    if v.abs() <= 1e-9 * scale {
        "0".into()
    } else {
        fmt_num(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_and_ranges() {
        assert_eq!(fmt_tick(-2.22e-16, &(-1.5..0.1)), "0");
        assert_eq!(fmt_tick(1e-4, &(0.0..1e-3)), "1e-4");
        let (bold, light) = log_ticks(&(1.5e-4..0.06));
        assert_eq!(bold.len(), 8); // 2e-4 5e-4 1e-3 2e-3 5e-3 0.01 0.02 0.05
        assert_eq!(light.len(), 8 + 9 + 6);
        // a fixed range wins over the data, reversed ends are sorted
        assert_eq!(
            axis_range(Some((2.0, 1.0)), Some((0.0, 5.0)), false),
            1.0..2.0
        );
        // an empty fixed range falls back to the padded data
        assert_eq!(
            axis_range(Some((1.0, 1.0)), Some((0.0, 10.0)), false),
            -0.5..10.5
        );
        // a log axis is kept positive
        assert_eq!(axis_range(Some((-1.0, 1.0)), None, true), 1e-3..1.0);
        assert_eq!(axis_range(None, None, false), 0.0..1.0);
    }
}
