//! Small numeric helpers that several crates need, defined once: the
//! least-squares line (discharge trends, observed orders of convergence,
//! momentum-budget rates) and the FNV-1a hash (case hashes and checkpoint
//! checksums, docs/sph.md §7).

/// Least-squares line y ≈ intercept + slope·x through the points (x_i, y_i):
/// `(slope, intercept)`, or `None` when the x values do not spread
/// (Σ(x − x̄)² is 0 or not finite) or there are no points.
///
/// The sums are taken about the means (x̄, ȳ), in input order, so that the
/// result is reproducible to the bit.
pub fn fit_line(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for (xi, yi) in x.iter().zip(y) {
        sxx += (xi - mx) * (xi - mx);
        sxy += (xi - mx) * (yi - my);
    }
    if sxx <= 0.0 || !sxx.is_finite() {
        return None;
    }
    let slope = sxy / sxx;
    Some((slope, my - slope * mx))
}

/// 64-bit FNV-1a hash of `bytes` (stable across builds and machines).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_through_exact_points() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y: Vec<f64> = x.iter().map(|x| 2.0 - 0.5 * x).collect();
        let (slope, intercept) = fit_line(&x, &y).unwrap();
        assert_eq!(slope, -0.5);
        assert_eq!(intercept, 2.0);
        assert_eq!(fit_line(&[1.0, 1.0], &[0.0, 1.0]), None);
        assert_eq!(fit_line(&[], &[]), None);
    }

    #[test]
    fn fnv1a_known_values() {
        // reference values of the 64-bit FNV-1a test suite
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
