//! Axis ranges and tick labels.

use crate::*;

/// Axis range of the data with a relative margin; a zero-width range is
/// widened so that the axis is still drawable.
pub(crate) fn axis_range(
    values: impl Iterator<Item = f64>,
    margin: f64,
    what: impl Fn() -> String,
) -> Result<(f64, f64), PlotError> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        // Only reachable with no values, which validation excludes.
        return Err(PlotError::EmptyInput { what: what() });
    }
    let span = hi - lo;
    let mag = lo.abs().max(hi.abs());
    let (lo, hi) = if span <= mag * 1e-9 || span < 1e-280 {
        // Constant (or numerically constant) data.
        let pad = if mag > 1e-280 { mag * 0.05 } else { 1.0 };
        let mid = lo + span / 2.0;
        (mid - pad, mid + pad)
    } else {
        (lo - span * margin, hi + span * margin)
    };
    if lo.is_finite() && hi.is_finite() && (hi - lo).is_finite() && hi > lo {
        Ok((lo, hi))
    } else {
        Err(PlotError::RangeTooLarge { what: what() })
    }
}

/// Formats an axis tick value for an axis spanning `lo..hi`: plain decimals
/// with trailing zeros trimmed, or scientific notation for very large or very
/// small magnitudes.
pub(crate) fn format_tick(v: f64, lo: f64, hi: f64) -> String {
    let span = hi - lo;
    let mag = lo.abs().max(hi.abs());
    if v.abs() <= span * 1e-9 {
        return "0".to_string();
    }
    if !(1e-3..1e6).contains(&mag) {
        let s = format!("{v:.3e}");
        return match s.split_once('e') {
            Some((mantissa, exp)) => format!("{}e{exp}", trim_zeros(mantissa)),
            None => s,
        };
    }
    let decimals = (4.0 - span.log10().floor()).clamp(0.0, 12.0) as usize;
    let s = trim_zeros(&format!("{v:.decimals$}")).to_string();
    if s == "-0" {
        "0".to_string()
    } else {
        s
    }
}

pub(crate) fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}
