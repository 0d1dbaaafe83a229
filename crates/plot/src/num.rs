//! The compact number format of tick labels, legend entries, figure titles
//! and report tables: up to 4 significant digits, trailing zeros dropped,
//! scientific notation outside [1e-3, 1e4).

/// `v` in the compact format: `0.3` for 0.30000000000000004, `1234` for
/// 1234.5, `1.5e-5`, `2e5`; a non-finite value as Rust prints it (`NaN`,
/// `inf`).
pub fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{v:.digits$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" {
            "0".into()
        } else {
            s
        }
    } else {
        let s = format!("{v:.2e}");
        // 1.50e-5 -> 1.5e-5
        match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmt_num_cases() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(0.30000000000000004), "0.3");
        assert_eq!(fmt_num(-0.008), "-0.008");
        assert_eq!(fmt_num(0.05), "0.05");
        assert_eq!(fmt_num(1234.5), "1234");
        assert_eq!(fmt_num(1.5e-5), "1.5e-5");
        assert_eq!(fmt_num(2e5), "2e5");
        assert_eq!(fmt_num(f64::NAN), "NaN");
    }
}
