//! How hpea prints numbers that a person reads: in bad-input messages and in reports.
//!
//! * [`short`]: the shortest text that parses back to the same `f64` (Rust's `{}`), switched
//!   to scientific notation (`{:e}`) for magnitudes below [`SCIENTIFIC_BELOW`] or from
//!   [`SCIENTIFIC_FROM`] on: `--speed 1e308` is printed `1e308`, not as 309 digits.
//! * [`rounded`]: [`short`] after rounding to [`MEANINGFUL_DIGITS`] significant digits, for
//!   values computed in floating point (a sweep axis `0.1 + 0.2` is printed `0.3`, not
//!   `0.30000000000000004`).
//! * [`Shown`]: the value of an "invalid value for `FIELD`: VALUE (allowed: RANGE)" message,
//!   numbers through [`short`]; every crate's `invalid` constructor takes it.
//! * [`InvalidParameter`]: the one bad-parameter error of the workspace (field, value, allowed
//!   range), with the range checks [`positive`], [`non_negative`] and [`within`]. Every crate's
//!   error type wraps it (`#[error(transparent)] InvalidParameter(#[from] InvalidParameter)`),
//!   so the message reads the same wherever the check is made.

#![warn(missing_docs)]

/// A parameter outside its allowed range: "invalid value for `FIELD`: VALUE (allowed: RANGE)".
///
/// The one bad-input error of the workspace; each crate's error type wraps it transparently.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("invalid value for `{field}`: {value} (allowed: {allowed})")]
pub struct InvalidParameter {
    /// The field as spelled in scenario files or the CLI option (`simulation.dt_s`,
    /// `links[0].length_m`, `--speeds`, ...).
    pub field: String,
    /// The offending value as given, numbers through [`short`].
    pub value: String,
    /// The allowed range, in words.
    pub allowed: String,
}

impl InvalidParameter {
    /// `field` had `value`; `allowed` says what would have been accepted.
    pub fn new(field: impl Into<String>, value: impl Shown, allowed: impl Into<String>) -> Self {
        InvalidParameter {
            field: field.into(),
            value: value.shown(),
            allowed: allowed.into(),
        }
    }
}

/// `value` if it is finite and strictly positive.
///
/// The field is written out only for the error: a name built per call
/// (`format_args!("{prefix}.dt_s")`) costs nothing when the value is good, which matters
/// where parameters are checked once per simulated impact (sweeps of 10^5 points); the test
/// itself is inlined, the error built out of line (a cold function).
#[inline]
pub fn positive(field: impl std::fmt::Display, value: f64) -> Result<f64, InvalidParameter> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(rejected(&field, value, &"a finite number > 0"))
    }
}

/// `value` if it is finite and not negative (`-0.0` is returned as `0.0`, so that reports
/// never show "-0"); the field is written out only for the error, as in [`positive`].
#[inline]
pub fn non_negative(field: impl std::fmt::Display, value: f64) -> Result<f64, InvalidParameter> {
    if value.is_finite() && value >= 0.0 {
        Ok(value + 0.0)
    } else {
        Err(rejected(&field, value, &"a finite number >= 0"))
    }
}

/// `value` if it is finite and within `[lo, hi]`; the field is written out only for the
/// error, as in [`positive`].
#[inline]
pub fn within(
    field: impl std::fmt::Display,
    value: f64,
    lo: f64,
    hi: f64,
) -> Result<f64, InvalidParameter> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(rejected(
            &field,
            value,
            &format_args!("a finite number in {}", range(lo, hi)),
        ))
    }
}

/// The error of [`positive`], [`non_negative`] and [`within`], out of line.
#[cold]
#[inline(never)]
fn rejected(
    field: &dyn std::fmt::Display,
    value: f64,
    allowed: &dyn std::fmt::Display,
) -> InvalidParameter {
    InvalidParameter::new(field.to_string(), value, allowed.to_string())
}

/// Magnitudes below this (except zero) are printed in scientific notation by [`short`].
pub const SCIENTIFIC_BELOW: f64 = 1e-5;
/// Magnitudes from this on are printed in scientific notation by [`short`].
pub const SCIENTIFIC_FROM: f64 = 1e16;
/// Significant digits kept by [`rounded`]: 12, well above any input's precision and well
/// below the 15-17 digits at which floating-point sums leave their noise.
pub const MEANINGFUL_DIGITS: usize = 12;

/// The shortest round-trip text of `x`; scientific for tiny and huge magnitudes.
/// `NaN`, `inf` and `-inf` for the non-finite values.
pub fn short(x: f64) -> String {
    let m = x.abs();
    if x.is_finite() && m != 0.0 && !(SCIENTIFIC_BELOW..SCIENTIFIC_FROM).contains(&m) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `x` rounded to [`MEANINGFUL_DIGITS`] significant digits, printed by [`short`].
pub fn rounded(x: f64) -> String {
    if !x.is_finite() {
        return short(x);
    }
    let r: f64 = format!("{x:.*e}", MEANINGFUL_DIGITS - 1)
        .parse()
        .unwrap_or(x);
    // `+ 0.0` prints -0.0 as 0.
    short(r + 0.0)
}

/// A value as an error message shows it.
pub trait Shown {
    /// The text: numbers through [`short`], text as it is.
    fn shown(&self) -> String;
}

impl Shown for f64 {
    fn shown(&self) -> String {
        short(*self)
    }
}

impl Shown for f32 {
    fn shown(&self) -> String {
        short(f64::from(*self))
    }
}

impl Shown for str {
    fn shown(&self) -> String {
        self.to_string()
    }
}

impl Shown for String {
    fn shown(&self) -> String {
        self.clone()
    }
}

impl<T: Shown + ?Sized> Shown for &T {
    fn shown(&self) -> String {
        (**self).shown()
    }
}

impl Shown for std::path::Display<'_> {
    fn shown(&self) -> String {
        self.to_string()
    }
}

macro_rules! shown_by_display {
    ($($t:ty),*) => {$(
        impl Shown for $t {
            fn shown(&self) -> String {
                self.to_string()
            }
        }
    )*};
}
shown_by_display!(u8, u16, u32, u64, usize, i8, i16, i32, i64, isize, bool);

/// `[lo, hi]` with both ends through [`short`], for "allowed" ranges.
pub fn range(lo: f64, hi: f64) -> String {
    format!("[{}, {}]", short(lo), short(hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordinary_numbers_print_as_rust_does() {
        for (x, s) in [
            (0.0, "0"),
            (-1.0, "-1"),
            (0.25, "0.25"),
            (10.0, "10"),
            (1e-3, "0.001"),
            (130.5, "130.5"),
            (0.30000000000000004, "0.30000000000000004"),
            (1e15, "1000000000000000"),
        ] {
            assert_eq!(short(x), s, "{x:?}");
        }
    }

    #[test]
    fn huge_and_tiny_numbers_are_scientific_and_short() {
        assert_eq!(short(1e308), "1e308");
        assert_eq!(short(-1.5e300), "-1.5e300");
        assert_eq!(short(1e16), "1e16");
        assert_eq!(short(1e-300), "1e-300");
        assert_eq!(short(f64::MIN_POSITIVE / 2.0), "1.1125369292536007e-308");
        assert_eq!(short(f64::NAN), "NaN");
        assert_eq!(short(f64::NEG_INFINITY), "-inf");
        for x in [1e308, 1e-300, 0.1, 123456.789, -7e-9] {
            assert_eq!(short(x).parse::<f64>().unwrap(), x, "round trip of {x:e}");
        }
    }

    #[test]
    fn rounded_drops_floating_point_noise_only() {
        assert_eq!(rounded(0.1 + 0.2), "0.3");
        assert_eq!(rounded(0.1 * 3.0), "0.3");
        assert_eq!(rounded(0.7 - 0.1 * 4.0), "0.3");
        assert_eq!(rounded(1.0 / 3.0), "0.333333333333");
        assert_eq!(rounded(0.123456789012), "0.123456789012");
        assert_eq!(rounded(-0.0), "0");
        assert_eq!(rounded(1e308), "1e308");
        assert_eq!(rounded(f64::INFINITY), "inf");
    }

    #[test]
    fn shown_values() {
        assert_eq!(1e308_f64.shown(), "1e308");
        assert_eq!("unset".shown(), "unset");
        assert_eq!(3_usize.shown(), "3");
        assert_eq!(range(0.0, 10.0), "[0, 10]");
        assert_eq!(range(1e-6, 1e300), "[1e-6, 1e300]");
    }

    #[test]
    fn range_checks_name_field_value_and_range() {
        assert_eq!(positive("a_m", 2.0), Ok(2.0));
        assert_eq!(
            positive("a_m", 0.0).unwrap_err().to_string(),
            "invalid value for `a_m`: 0 (allowed: a finite number > 0)"
        );
        assert!(positive("a_m", f64::INFINITY).is_err());
        assert_eq!(
            non_negative("b_s", -0.0).map(f64::to_bits),
            Ok(0.0_f64.to_bits())
        );
        assert_eq!(
            non_negative("b_s", f64::NAN).unwrap_err().to_string(),
            "invalid value for `b_s`: NaN (allowed: a finite number >= 0)"
        );
        assert_eq!(within("c", 1.0, 1.0, 2.0), Ok(1.0));
        assert_eq!(
            within("c", 2.5, 1.0, 2.0).unwrap_err().to_string(),
            "invalid value for `c`: 2.5 (allowed: a finite number in [1, 2])"
        );
    }
}
