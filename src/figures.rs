//! How numbers are written in messages: as written where that is short, in scientific
//! notation where plain digits would run to hundreds (`1e-300`, not `0.000...1`).

/// `x` as a message shows it: as written where that is short (0.0001 up to ten million),
/// otherwise in scientific notation, never in hundreds of digits (`1e-300`, not
/// `0.000...1`).
pub fn compact(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `x` with `decimals` decimals where that is short (from one unit of the last decimal up to
/// ten thousand), otherwise in scientific notation with as many: for tables and ratios.
pub fn fixed(x: f64, decimals: usize) -> String {
    let unit = 10f64.powi(-(decimals as i32));
    if x == 0.0 || !x.is_finite() || (unit..1e4).contains(&x.abs()) {
        format!("{x:.decimals$}")
    } else {
        format!("{x:.decimals$e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extreme_numbers_print_in_scientific_notation() {
        assert_eq!(compact(1e-300), "1e-300");
        assert_eq!(compact(2.5e299), "2.5e299");
        assert_eq!(compact(229.5), "229.5");
        assert_eq!(compact(0.05), "0.05");
        assert_eq!(compact(f64::NAN), "NaN");
        assert_eq!(fixed(1.8e299, 2), "1.80e299");
        assert_eq!(fixed(1.046, 2), "1.05");
        assert_eq!(fixed(0.0042, 3), "0.004");
        assert_eq!(fixed(0.0004, 3), "4.000e-4");
        assert_eq!(fixed(0.0, 2), "0.00");
    }
}
