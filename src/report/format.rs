//! Number formats shared by the report and the command tables.

/// `v` with `places` decimals, without the sign of a value that rounds to zero (no
/// `-0.000000`).
pub fn fixed(v: f64, places: usize) -> String {
    let text = format!("{v:.places$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => text,
    }
}

/// `v` in scientific notation with three decimals, "–" when not finite.
pub fn e3(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3e}")
    } else {
        "–".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_zero_loses_its_sign_and_others_keep_it() {
        assert_eq!(fixed(-0.0000001, 6), "0.000000");
        assert_eq!(fixed(-0.0, 2), "0.00");
        assert_eq!(fixed(-0.0000015, 6), "-0.000002");
        assert_eq!(fixed(9.80655, 3), "9.807");
        assert_eq!(e3(f64::NAN), "–");
        assert_eq!(e3(0.0123456), "1.235e-2");
    }
}
